// The learner side of MNDQ (Algorithm 2): the direct update of every table from a real
// transition (lines 8–11), the model insert (line 12) and n_p planning steps (lines 13–25),
// whose search control is the MNE policy when the stored S_e is within r_o and ε-greedy on
// the stored layer otherwise (DESIGN.md §5). The same class serves mndq_train's direct mode and
// the distributed learner.
//
// Threads (--learner_threads, LearnBatch): the model is written by one thread only, before
// the workers start. The workers then own the states (Model::Owner: contiguous ranges holding
// about as many model entries each): each applies the direct updates of its states'
// transitions and plans from its states' model entries, so it writes only its own rows of the
// main tables (read across owners as relaxed atomics, q_table.h). The risk tables Q_e and
// Q_e^j, a few rows every update writes, are shared: read and written as relaxed atomics, where
// two updates of one value at once may lose one (as in Hogwild!). (Keeping their updates and
// applying them after the workers learned worse: learner_test's two-thread run fell below one
// thread's success in 7 of 24 runs against 1 of 16.) Each worker draws from its own random
// stream.
#ifndef MNDQ_COMMON_AGENT_DYNA_LEARNER_H_
#define MNDQ_COMMON_AGENT_DYNA_LEARNER_H_

#include <cstdint>
#include <span>
#include <vector>

#include "common/agent/agent_tables.h"
#include "common/agent/dirty_states.h"
#include "common/agent/model.h"
#include "common/agent/policy.h"
#include "common/agent/rewards.h"
#include "common/agent/risk_state.h"
#include "common/agent/transition.h"
#include "common/agent/variant.h"
#include "common/env/params.h"
#include "common/util/random.h"
#include "common/util/worker_pool.h"

namespace mndq {

class DynaLearner {
 public:
  // `params` resolved. The risk states must outlive the learner.
  DynaLearner(const Variant& variant, const Params& params, const RiskStates& risk_states,
              const TableLayout& layout, Rng planning_rng);

  // Direct update (with the patrolman's Q_p), then (with planning) model insert and n_p
  // planning steps.
  void Learn(const Transition& real);
  // Learn of each transition of a batch. Without a pool, or with a pool of one, exactly Learn
  // of each in turn. With a pool of N: the patrolman's Q_p and the model inserts of the whole
  // batch first (this thread, in order); then the N workers at once, each the direct updates
  // of the batch's transitions from its states and its part of the batch's n_p · size planning
  // steps (in proportion to the model entries it owns, so that the sampling stays uniform over
  // the model).
  void LearnBatch(std::span<const Transition> batch, WorkerPool* pool);
  // Learn of a transition the model holds already (a standby inserted it on arrival): the
  // direct update and n_p planning steps.
  void LearnInserted(const Transition& real);
  // The model insert alone (what a standby does on arrival; learner/standby.cc).
  void Remember(const Transition& real) {
    if (planning_steps_ > 0) model_.Insert(real);
  }
  // One Q-learning update of all k tables, Q_e (eq. 5, eq. 10) and Q_e^j.
  void Update(const Transition& t) { UpdateWith<PlainAccess>(t); }
  // `steps` simulated transitions from the model, each applied with Update. The model must not
  // be empty.
  void Plan(int steps);

  const AgentTables& tables() const { return tables_; }
  // For a change of the tables outside Update (a checkpoint, a standby taking state): every
  // state counts as changed for the next delta.
  AgentTables& mutable_tables() {
    dirty_.MarkAll();
    return tables_;
  }
  // The states whose main-table rows Update wrote since the marks were last drained.
  DirtyStates& dirty() { return dirty_; }
  const Model& model() const { return model_; }
  Model& mutable_model() { return model_; }
  Rng& planning_rng() { return rng_; }
  const Rng& planning_rng() const { return rng_; }
  void set_planning_updates(uint64_t n) { planning_updates_ = n; }
  int planning_steps() const { return planning_steps_; }
  uint64_t planning_updates() const { return planning_updates_; }

 private:
  // `Access`: how the tables are read and written (q_table.h): SharedAccess while workers run.
  template <typename Access>
  void UpdateWith(const Transition& t);
  // A planning step's simulated transition from a model entry (the search control's choice).
  template <typename Access>
  Transition Simulated(const Model::Entry& entry, Rng& rng) const;

  // A risk-table update of one transition (UpdateWith's second half).
  struct RiskStep {
    double reward;
    int32_t risk;
    int32_t next_risk;
    int8_t action;
    bool approached;
    bool success;
  };
  static RiskStep RiskStepOf(const Transition& t, double reward) {
    return {.reward = reward,
            .risk = t.risk,
            .next_risk = t.next_risk,
            .action = static_cast<int8_t>(t.action),
            .approached = t.events.approached,
            .success = t.events.success};
  }
  // The main tables' update (eq. 5 or the flat table) and the marking of the state.
  template <typename Access>
  void UpdateMain(const Transition& t, const StepRewards& r);
  // Q_e and, where the patrolman was seen, Q_e^j.
  template <typename Access>
  void UpdateRisk(const RiskStep& step);
  // A worker's share of LearnBatch (see there).
  void LearnOwned(std::span<const Transition> batch, int worker, uint64_t plan_steps, Rng& rng);

  Variant variant_;
  Params params_;
  const RiskStates& risk_states_;
  Policy policy_;
  int planning_steps_;
  AgentTables tables_;
  DirtyStates dirty_;
  Model model_;
  Rng rng_;
  // What a worker of LearnBatch writes, a cache line of its own: workers 1, 2, … draw from
  // their own stream, worker 0 from a copy of rng_ (put back after the batch).
  struct alignas(64) WorkerSlot {
    Rng rng;
  };
  std::vector<WorkerSlot> workers_;
  uint64_t planning_updates_ = 0;
};

}  // namespace mndq

#endif  // MNDQ_COMMON_AGENT_DYNA_LEARNER_H_
