// Acting: layer choice (eq. 6), ε-greedy, and the MNE policy (Algorithm 1, DESIGN.md §4).
// The robot never reads the map: it acts on its cell, the targets it has collected, and the
// patrolman's relative position when its sensor sees it.
#ifndef MNDQ_COMMON_AGENT_POLICY_H_
#define MNDQ_COMMON_AGENT_POLICY_H_

#include <cstdint>

#include "common/agent/agent_tables.h"
#include "common/agent/mne.h"
#include "common/agent/risk_state.h"
#include "common/agent/variant.h"
#include "common/env/grid_world.h"
#include "common/env/params.h"
#include "common/util/random.h"

namespace mndq {

struct Observation {
  int cell = 0;
  Cell at;  // the cell's coordinates (set by Observer; Approached reads them)
  uint32_t mask = 0;
  int risk = 0;  // S_e; 0 when not seen or the variant has no risk monitoring
  bool seen = false;
  Offset offset;  // patrol − robot, when seen
};

// Builds observations from the robot's sensor.
class Observer {
 public:
  Observer(bool risk_enabled, const RiskStates& risk_states)
      : risk_enabled_(risk_enabled), risk_states_(risk_states) {}
  Observation Observe(const GridWorld& env) const;
  // The patrolman's behaviour as the robot sees it (StepEvents::approached): seen before and
  // after the step, it ended nearer the robot's cell before the step (which is where a tracking
  // patrolman heads: both move at once).
  static bool Approached(const Observation& before, const Observation& after);

 private:
  bool risk_enabled_;
  const RiskStates& risk_states_;
};

// How the MNE policy decided, counted over episodes (the eval output, docs/algorithm.md): the
// games played (patrolman within r_o), those whose equilibrium was mixed, those whose two rows
// were one action (the game decides nothing), and the row chosen.
struct GameTally {
  int64_t games = 0;
  int64_t mixed = 0;
  int64_t same_action = 0;
  int64_t avoid = 0;  // row a_1 chosen; explore = games − avoid
  GameTally& operator+=(const GameTally& o) {
    games += o.games;
    mixed += o.mixed;
    same_action += o.same_action;
    avoid += o.avoid;
    return *this;
  }
};

// The 2×2 game of one decision and the two pure strategies behind its rows.
struct RiskGame {
  Payoff2x2 payoff;
  int avoid_action;    // a_1 = argmax_a Q_m(S, a) + Q_e(S_e, a)
  int explore_action;  // a_2 = argmax_a Q_m(S, a)
};

class Policy {
 public:
  // `params` resolved. The risk states are not read any more (the payoff is learned values,
  // no prediction of the next risk state); the parameter stays for the callers.
  Policy(const Variant& variant, const Params& params, const RiskStates& risk_states);

  // Eq. (6): among the targets not collected, the layer with the largest max_a Q_i(S, a);
  // the exit layer once all are collected. Flat layouts have one layer, 0.
  int ChooseLayer(const AgentTables& tables, int cell, uint32_t mask, Rng& rng) const;
  // True when `layer` is completed by a step with these events (its cell was entered).
  static bool LayerCompleted(const TableLayout& layout, int layer, const StepEvents& events) {
    if (!layout.layered) return false;
    return layer == layout.ExitLayer() ? events.entered_exit : events.entered_target == layer;
  }

  // The action for one step with exploration rate `epsilon`; `tally`, if given, counts the
  // MNE game's decision. `Access`: how the tables are read (q_table.h; SharedAccess in the
  // learner's planning with several threads).
  template <typename Access = PlainAccess>
  int Act(const AgentTables& tables, const Observation& obs, int layer, double epsilon, Rng& rng,
          GameTally* tally = nullptr) const;
  // The patrolman is seen within r_o: the MNE policy (or exp1's sum) decides.
  bool ThreatActive(const Observation& obs) const;
  // Q_m(S, a) + Q_e(S_e, a) for every a: the avoid strategy's values. Q_e alone knows where
  // the patrolman is but not where the walls are; Q_m knows the walls (docs/algorithm.md, departure
  // 2).
  template <typename Access = PlainAccess>
  void AvoidValues(const AgentTables& tables, const Observation& obs, int layer, double* out) const;
  // Payoffs r_ij = Q_m(S, a_i) + Q_e^j(S_e, a_i), every entry learned: rows the avoid and
  // explore actions, columns the patrolman's patrol and track as the robot observed them
  // (DESIGN.md §4).
  // `avoid`: AvoidValues already computed by the caller, or null.
  template <typename Access = PlainAccess>
  RiskGame BuildGame(const AgentTables& tables, const Observation& obs, int layer, Rng& rng,
                     const double* avoid = nullptr) const;

  const Params& params() const { return params_; }

  template <typename Access = PlainAccess>
  static int EpsilonGreedy(const double* row, int n, double epsilon, Rng& rng) {
    if (epsilon > 0 && rng.Uniform() < epsilon) return static_cast<int>(rng.UniformInt(n));
    return QTable::ArgMaxOf<Access>(row, n, rng);
  }

 private:
  Variant variant_;
  Params params_;
  double r_o_squared_;
};

}  // namespace mndq

#endif  // MNDQ_COMMON_AGENT_POLICY_H_
