// The agent's value tables and how states index them (DESIGN.md §2–3).
// Layered variants: k = targets + 1 tables Q_i(S, A) over the robot cell S (eq. 5), the last
// one for the exit. Flat variants: one table over (S, collected-target mask). Risk variants
// add Q_e(S_e, A) over the risk states (eq. 10) and Q_e^j conditioned on the patrolman's
// observed behaviour. Every layout holds the learned patrolman's table Q_p.
#ifndef MNDQ_COMMON_AGENT_AGENT_TABLES_H_
#define MNDQ_COMMON_AGENT_AGENT_TABLES_H_

#include <cstdint>

#include "absl/status/statusor.h"
#include "common/agent/q_table.h"
#include "common/agent/risk_state.h"
#include "common/agent/variant.h"
#include "common/env/events.h"
#include "common/env/map.h"
#include "common/env/params.h"
#include "common/env/patrolman.h"

namespace mndq {

// Largest main table, in values, that a layout may ask for (flat tables grow as 2^targets).
inline constexpr int64_t kMaxTableValues = int64_t{1} << 26;

struct TableLayout {
  bool layered = true;
  bool risk = true;
  int num_cells = 0;
  int num_targets = 0;
  int num_actions = kNumActions;
  int num_risk_states = 1;    // 1 when the variant has no risk table
  int num_patrol_states = 1;  // the learned patrolman's states (common/env/patrolman.h)

  int NumTables() const { return layered ? num_targets + 1 : 1; }
  int NumStates() const { return layered ? num_cells : num_cells << num_targets; }
  int ExitLayer() const { return layered ? num_targets : 0; }
  int State(int cell, uint32_t mask) const {
    return layered ? cell : (cell << num_targets) | static_cast<int>(mask);
  }
  // Inverse of State; the mask is 0 for layered layouts (their states do not hold it).
  void Decode(int state, int* cell, uint32_t* mask) const {
    *cell = layered ? state : state >> num_targets;
    *mask = layered ? 0u : static_cast<uint32_t>(state & ((1 << num_targets) - 1));
  }
};

absl::StatusOr<TableLayout> MakeLayout(const Variant& variant, const GridMap& map,
                                       const Params& resolved, const RiskStates& risk_states);

struct AgentTables {
  explicit AgentTables(const TableLayout& l)
      : layout(l),
        main(l.NumStates(), l.NumTables(), l.num_actions),
        risk(l.num_risk_states, 1, l.num_actions),
        risk_by_behaviour(l.num_risk_states, kNumPatrolBehaviours, l.num_actions),
        patrol(l.num_patrol_states, 1, kNumPatrolBehaviours) {}

  // Every table's values exchanged with `other`'s (of the same layout): an actor swaps in a
  // snapshot this way.
  void SwapValues(AgentTables& other) {
    main.values().swap(other.main.values());
    risk.values().swap(other.risk.values());
    risk_by_behaviour.values().swap(other.risk_by_behaviour.values());
    patrol.values().swap(other.patrol.values());
  }

  TableLayout layout;
  QTable main;  // Q_1 … Q_k (or the flat table)
  QTable risk;  // Q_e
  // Q_e^j, j = the patrolman's behaviour as the robot observed it after the step (patrol,
  // track: StepEvents::approached); the MNE game's payoff (DESIGN.md §4). Rows of S_e = 0 unused.
  QTable risk_by_behaviour;
  // The learned patrolman's Q_p(s_p, b): not the robot's, but the learner holds and broadcasts
  // it with the robot's tables, and every environment acts with it (common/env/patrolman.h).
  QTable patrol;
};

}  // namespace mndq

#endif  // MNDQ_COMMON_AGENT_AGENT_TABLES_H_
