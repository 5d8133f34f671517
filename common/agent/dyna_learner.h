// The learner side of MNDQ (Algorithm 2): the direct update of every table from a real
// transition (lines 8–11), the model insert (line 12) and n_p planning steps (lines 13–25),
// whose search control is the MNE policy when the stored S_e is within r_o and ε-greedy on
// the stored layer otherwise (DESIGN.md §5). The same class serves mndq_train's direct mode and
// the distributed learner.
#ifndef MNDQ_COMMON_AGENT_DYNA_LEARNER_H_
#define MNDQ_COMMON_AGENT_DYNA_LEARNER_H_

#include <cstdint>

#include "common/agent/agent_tables.h"
#include "common/agent/model.h"
#include "common/agent/policy.h"
#include "common/agent/risk_state.h"
#include "common/agent/transition.h"
#include "common/agent/variant.h"
#include "common/env/params.h"
#include "common/util/random.h"

namespace mndq {

class DynaLearner {
 public:
  // `params` resolved. The risk states must outlive the learner.
  DynaLearner(const Variant& variant, const Params& params, const RiskStates& risk_states,
              const TableLayout& layout, Rng planning_rng);

  // Direct update (with the patrolman's Q_p), then (with planning) model insert and n_p
  // planning steps.
  void Learn(const Transition& real);
  // Learn of a transition the model holds already (a standby inserted it on arrival): the
  // direct update and n_p planning steps.
  void LearnInserted(const Transition& real);
  // The model insert alone (what a standby does on arrival; learner/standby.cc).
  void Remember(const Transition& real) {
    if (planning_steps_ > 0) model_.Insert(real);
  }
  // One Q-learning update of all k tables, Q_e (eq. 5, eq. 10) and Q_e^j.
  void Update(const Transition& t);
  // One simulated transition from the model, applied with Update. The model must not be empty.
  void PlanStep();

  const AgentTables& tables() const { return tables_; }
  AgentTables& mutable_tables() { return tables_; }
  const Model& model() const { return model_; }
  Model& mutable_model() { return model_; }
  Rng& planning_rng() { return rng_; }
  const Rng& planning_rng() const { return rng_; }
  void set_planning_updates(uint64_t n) { planning_updates_ = n; }
  int planning_steps() const { return planning_steps_; }
  uint64_t planning_updates() const { return planning_updates_; }

 private:
  Variant variant_;
  Params params_;
  const RiskStates& risk_states_;
  Policy policy_;
  int planning_steps_;
  AgentTables tables_;
  Model model_;
  Rng rng_;
  uint64_t planning_updates_ = 0;
};

}  // namespace mndq

#endif  // MNDQ_COMMON_AGENT_DYNA_LEARNER_H_
