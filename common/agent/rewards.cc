#include "common/agent/rewards.h"

namespace mndq {

StepRewards RewardsFor(const StepEvents& e, const Params& p, int num_targets) {
  StepRewards r;
  r.task = p.step_reward + (e.bump ? p.bump_reward : 0) + (e.caught ? p.collision_reward : 0) +
           (e.collected ? p.target_reward : 0) + (e.success ? p.exit_reward : 0);
  r.risk = e.caught ? p.collision_reward : 0;
  r.layer_other = e.bump ? p.bump_reward : p.step_reward;
  if (e.entered_target >= 0) {
    r.goal_layer = e.entered_target;
    r.goal_reward = p.target_reward;
  } else if (e.entered_exit) {
    r.goal_layer = num_targets;
    r.goal_reward = p.exit_reward;
  }
  return r;
}

}  // namespace mndq
