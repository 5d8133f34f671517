#include "common/agent/policy.h"

#include <cstdlib>

namespace mndq {
namespace {

int Sign(int v) { return (v > 0) - (v < 0); }

}  // namespace

Observation Observer::Observe(const GridWorld& env) {
  Observation o;
  o.cell = env.robot();
  o.mask = env.collected();
  if (!risk_enabled_) return o;
  int dx = 0, dy = 0;
  o.seen = env.SensePatrol(&dx, &dy);
  if (!o.seen) {
    prev_seen_ = false;
    return o;
  }
  o.offset = {dx, dy};
  o.risk = risk_states_.Encode(dx, dy);
  const int px = o.cell % width_ + dx, py = o.cell / width_ + dy;
  if (prev_seen_) {
    o.has_motion = true;
    o.motion = {px - prev_patrol_x_, py - prev_patrol_y_};
  }
  prev_seen_ = true;
  prev_patrol_x_ = px;
  prev_patrol_y_ = py;
  return o;
}

Policy::Policy(const Variant& variant, const Params& params, const RiskStates& risk_states)
    : variant_(variant),
      params_(params),
      risk_states_(risk_states),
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

void Policy::AvoidValues(const AgentTables& tables, const Observation& obs, int layer,
                         double* out) const {
  const TableLayout& l = tables.layout;
  const double* q_m = tables.main.Row(l.State(obs.cell, obs.mask), layer);
  const double* q_e = tables.risk.Row(obs.risk, 0);
  for (int a = 0; a < l.num_actions; ++a) out[a] = q_m[a] + q_e[a];
}

bool Policy::ThreatActive(const Observation& obs) const {
  if (!variant_.risk || !obs.seen) return false;
  const int dx = obs.offset.dx, dy = obs.offset.dy;
  return dx * dx + dy * dy <= r_o_squared_;
}

RiskGame Policy::BuildGame(const AgentTables& tables, const Observation& obs, int layer, Rng& rng,
                           const double* avoid) const {
  const TableLayout& l = tables.layout;
  const int n = l.num_actions;
  const double* q_m = tables.main.Row(l.State(obs.cell, obs.mask), layer);
  RiskGame game;
  double own_avoid[kNumActions];
  if (avoid == nullptr) {
    AvoidValues(tables, obs, layer, own_avoid);
    avoid = own_avoid;
  }
  game.avoid_action = QTable::ArgMaxOf(avoid, n, rng);
  game.explore_action = QTable::ArgMaxOf(q_m, n, rng);
  const Offset delta = obs.offset;
  const int actions[2] = {game.avoid_action, game.explore_action};
  for (int i = 0; i < 2; ++i) {
    const Offset robot{kActionDx[actions[i]], kActionDy[actions[i]]};
    for (int j = 0; j < 2; ++j) {
      Offset patrol;  // the patrolman's predicted displacement
      if (j == 0) {   // patrol: repeats its last observed displacement
        if (obs.has_motion) patrol = obs.motion;
      } else {  // track: the step that most reduces the distance to the robot's new cell
        const int vx = robot.dx - delta.dx, vy = robot.dy - delta.dy;
        if (std::abs(vx) >= std::abs(vy)) {
          patrol = {Sign(vx), 0};
        } else {
          patrol = {0, Sign(vy)};
        }
      }
      const Offset next{delta.dx + patrol.dx - robot.dx, delta.dy + patrol.dy - robot.dy};
      const bool swapped = robot == delta && delta.dx + patrol.dx == 0 && delta.dy + patrol.dy == 0;
      const bool caught = (next.dx == 0 && next.dy == 0) || swapped;
      const int next_risk = risk_states_.Encode(next.dx, next.dy);
      game.payoff.r[i][j] = q_m[actions[i]] + (caught ? params_.collision_reward : 0) +
                            params_.gamma * tables.risk.Max(next_risk, 0);
    }
  }
  return game;
}

int Policy::Act(const AgentTables& tables, const Observation& obs, int layer, double epsilon,
                Rng& rng) const {
  const TableLayout& l = tables.layout;
  const int n = l.num_actions;
  const double* q_m = tables.main.Row(l.State(obs.cell, obs.mask), layer);
  if (ThreatActive(obs)) {
    double avoid[kNumActions];
    AvoidValues(tables, obs, layer, avoid);
    if (variant_.mne) {
      const RiskGame game = BuildGame(tables, obs, layer, rng, avoid);
      const MixedEquilibrium eq = SolveZeroSum2x2(game.payoff);
      // Avoid with probability p_1, else explore; each ε-greedy around the game's action.
      const int greedy = rng.Uniform() < eq.p[0] ? game.avoid_action : game.explore_action;
      if (epsilon > 0 && rng.Uniform() < epsilon) return static_cast<int>(rng.UniformInt(n));
      return greedy;
    }
    return EpsilonGreedy(avoid, n, epsilon, rng);
  }
  return EpsilonGreedy(q_m, n, epsilon, rng);
}

}  // namespace mndq
