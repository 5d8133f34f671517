#include "common/agent/policy.h"

#include <cstdlib>

namespace mndq {

Observation Observer::Observe(const GridWorld& env) const {
  Observation o;
  o.cell = env.robot();
  o.at = env.robot_xy();
  o.mask = env.collected();
  if (!risk_enabled_) return o;
  int dx = 0, dy = 0;
  o.seen = env.SensePatrol(&dx, &dy);
  if (!o.seen) return o;
  o.offset = {dx, dy};
  o.risk = risk_states_.Encode(dx, dy);
  return o;
}

bool Observer::Approached(const Observation& before, const Observation& after) {
  if (!before.seen || !after.seen) return false;
  // The patrolman's new position relative to the robot's old cell.
  const int dx = after.at.x + after.offset.dx - before.at.x;
  const int dy = after.at.y + after.offset.dy - before.at.y;
  return std::abs(dx) + std::abs(dy) < std::abs(before.offset.dx) + std::abs(before.offset.dy);
}

Policy::Policy(const Variant& variant, const Params& params, const RiskStates& /*risk_states*/)
    : variant_(variant),
      params_(params),
      r_o_squared_(params.observation_radius * params.observation_radius) {}

int Policy::ChooseLayer(const AgentTables& tables, int cell, uint32_t mask, Rng& rng) const {
  const TableLayout& l = tables.layout;
  if (!l.layered) return 0;
  int best = l.ExitLayer();
  double best_value = 0;
  int ties = 0;
  const int state = l.State(cell, mask);
  for (int i = 0; i < l.num_targets; ++i) {
    if (mask >> i & 1u) continue;
    const double v = tables.main.Max(state, i);
    if (ties == 0 || v > best_value) {
      best = i;
      best_value = v;
      ties = 1;
    } else if (v == best_value && rng.UniformInt(++ties) == 0) {
      best = i;  // reservoir choice: uniform over the tied layers
    }
  }
  return best;
}

template <typename Access>
void Policy::AvoidValues(const AgentTables& tables, const Observation& obs, int layer,
                         double* out) const {
  const TableLayout& l = tables.layout;
  const double* q_m = tables.main.Row(l.State(obs.cell, obs.mask), layer);
  const double* q_e = tables.risk.Row(obs.risk, 0);
  for (int a = 0; a < l.num_actions; ++a) out[a] = Access::Load(q_m[a]) + Access::Load(q_e[a]);
}

bool Policy::ThreatActive(const Observation& obs) const {
  if (!variant_.risk || !obs.seen) return false;
  const int dx = obs.offset.dx, dy = obs.offset.dy;
  return dx * dx + dy * dy <= r_o_squared_;
}

template <typename Access>
RiskGame Policy::BuildGame(const AgentTables& tables, const Observation& obs, int layer, Rng& rng,
                           const double* avoid) const {
  const TableLayout& l = tables.layout;
  const int n = l.num_actions;
  const double* q_m = tables.main.Row(l.State(obs.cell, obs.mask), layer);
  RiskGame game;
  double own_avoid[kNumActions];
  if (avoid == nullptr) {
    AvoidValues<Access>(tables, obs, layer, own_avoid);
    avoid = own_avoid;
  }
  game.avoid_action = QTable::ArgMaxOf(avoid, n, rng);  // the caller's copy
  game.explore_action = QTable::ArgMaxOf<Access>(q_m, n, rng);
  const int actions[2] = {game.avoid_action, game.explore_action};
  for (int i = 0; i < 2; ++i) {
    for (int j = 0; j < kNumPatrolBehaviours; ++j) {
      game.payoff.r[i][j] = Access::Load(q_m[actions[i]]) +
                            Access::Load(tables.risk_by_behaviour.Row(obs.risk, j)[actions[i]]);
    }
  }
  return game;
}

template <typename Access>
int Policy::Act(const AgentTables& tables, const Observation& obs, int layer, double epsilon,
                Rng& rng, GameTally* tally) const {
  const TableLayout& l = tables.layout;
  const int n = l.num_actions;
  const double* q_m = tables.main.Row(l.State(obs.cell, obs.mask), layer);
  if (ThreatActive(obs)) {
    double avoid[kNumActions];
    AvoidValues<Access>(tables, obs, layer, avoid);
    if (variant_.mne) {
      const RiskGame game = BuildGame<Access>(tables, obs, layer, rng, avoid);
      // Avoid with probability p_1, else explore; each ε-greedy around the game's action. Two
      // rows of one action are one row: the saddle point is the first (avoid). A pure
      // equilibrium decides without a draw.
      const bool same_action = game.avoid_action == game.explore_action;
      bool avoid_row = true, mixed = false;
      if (!same_action) {
        const MixedEquilibrium eq = SolveZeroSum2x2(game.payoff);
        mixed = !eq.pure;
        avoid_row = eq.pure ? eq.p[0] == 1 : rng.Uniform() < eq.p[0];
      }
      const int greedy = avoid_row ? game.avoid_action : game.explore_action;
      if (tally != nullptr) {
        ++tally->games;
        tally->mixed += mixed;
        tally->same_action += same_action;
        tally->avoid += avoid_row;
      }
      if (epsilon > 0 && rng.Uniform() < epsilon) return static_cast<int>(rng.UniformInt(n));
      return greedy;
    }
    return EpsilonGreedy(avoid, n, epsilon, rng);  // the copy
  }
  return EpsilonGreedy<Access>(q_m, n, epsilon, rng);
}

template int Policy::Act<PlainAccess>(const AgentTables&, const Observation&, int, double, Rng&,
                                      GameTally*) const;
template int Policy::Act<SharedAccess>(const AgentTables&, const Observation&, int, double, Rng&,
                                       GameTally*) const;
template void Policy::AvoidValues<PlainAccess>(const AgentTables&, const Observation&, int,
                                               double*) const;
template RiskGame Policy::BuildGame<PlainAccess>(const AgentTables&, const Observation&, int, Rng&,
                                                 const double*) const;

}  // namespace mndq
