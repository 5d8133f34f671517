// The one place rewards come from (DESIGN.md §3, §5). From a step's events:
// - task reward: what the environment pays; the flat tables (exp3, qlearning, dynaq) learn it.
// - layer i (eq. 5): R_i = target_reward (exit_reward for the exit layer) on entering subtask
//   i's cell, which is terminal for layer i; bump_reward on a bump; step_reward otherwise.
// - risk table Q_e (eq. 10): collision_reward when caught, else 0.
#ifndef MNDQ_COMMON_AGENT_REWARDS_H_
#define MNDQ_COMMON_AGENT_REWARDS_H_

#include "common/env/events.h"
#include "common/env/params.h"

namespace mndq {

struct StepRewards {
  double task = 0;
  double risk = 0;
  double layer_other = 0;  // reward of every layer whose goal was not entered
  int goal_layer = -1;     // layer whose cell was entered (target index, num_targets = exit)
  double goal_reward = 0;

  double Layer(int layer) const { return layer == goal_layer ? goal_reward : layer_other; }
  bool LayerTerminal(int layer) const { return layer == goal_layer; }
};

StepRewards RewardsFor(const StepEvents& events, const Params& params, int num_targets);

}  // namespace mndq

#endif  // MNDQ_COMMON_AGENT_REWARDS_H_
