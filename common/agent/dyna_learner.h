// The learner side of MNDQ (Algorithm 2): the direct update of every table from a real
// transition (lines 8–11), the model insert (line 12) and n_p planning steps (lines 13–25),
// whose search control is the MNE policy when the stored S_e is within r_o and ε-greedy on
// the stored layer otherwise (DESIGN.md §5). The same class serves mndq_train's direct mode and
// the distributed learner.
//
// Threads (--learner_threads, LearnBatch): the model is written by one thread only, before
// the workers start; the workers then share the tables, each value read and written as a
// relaxed atomic (q_table.h), and each worker draws from its own random stream.
#ifndef MNDQ_COMMON_AGENT_DYNA_LEARNER_H_
#define MNDQ_COMMON_AGENT_DYNA_LEARNER_H_

#include <cstdint>
#include <span>
#include <vector>

#include "common/agent/agent_tables.h"
#include "common/agent/dirty_states.h"
#include "common/agent/model.h"
#include "common/agent/policy.h"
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
  // batch first (this thread, in order), then the N workers at once, each the direct updates
  // of its share of the batch and n_p planning steps for each of them.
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
  // One simulated transition from the model, applied with Update. The model must not be empty.
  void PlanStep() {
    PlanWith<PlainAccess>(rng_);
    ++planning_updates_;
  }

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
  template <typename Access>
  void PlanWith(Rng& rng);

  Variant variant_;
  Params params_;
  const RiskStates& risk_states_;
  Policy policy_;
  int planning_steps_;
  AgentTables tables_;
  DirtyStates dirty_;
  Model model_;
  Rng rng_;
  std::vector<Rng> worker_rngs_;  // workers 1, 2, …; worker 0 draws from rng_
  uint64_t planning_updates_ = 0;
};

}  // namespace mndq

#endif  // MNDQ_COMMON_AGENT_DYNA_LEARNER_H_
