#include "common/params.h"

#include <cmath>
#include "absl/strings/string_view.h"

#include "absl/strings/str_cat.h"

namespace mndq {
namespace {

absl::Status Bad(absl::string_view flag, double value, absl::string_view rule) {
  return absl::InvalidArgumentError(absl::StrCat("--", flag, "=", value, ": ", rule));
}

}  // namespace

absl::Status ValidateParams(const Params& p) {
  if (!(p.alpha > 0 && p.alpha <= 1)) return Bad("alpha", p.alpha, "must be in (0, 1]");
  if (!(p.gamma >= 0 && p.gamma <= 1)) return Bad("gamma", p.gamma, "must be in [0, 1]");
  if (!(p.epsilon >= 0 && p.epsilon <= 1)) return Bad("epsilon", p.epsilon, "must be in [0, 1]");
  // Bounded: a configuration from the wire or a checkpoint with 10^9 would stall the learner.
  if (p.planning_steps < 0 || p.planning_steps > 1000) {
    return Bad("planning_steps", p.planning_steps, "must be in [0, 1000]");
  }
  if (!(p.observation_radius >= 0 && p.observation_radius <= kMaxSenseRadius)) {
    return Bad("observation_radius", p.observation_radius,
               absl::StrCat("must be a number in [0, ", kMaxSenseRadius, "]"));
  }
  if (p.sensing_range < -1 || p.sensing_range > kMaxSenseRadius) {
    return Bad("sensing_range", p.sensing_range,
               absl::StrCat("must be in [0, ", kMaxSenseRadius,
                            "] (or -1: the observation radius)"));
  }
  if (p.theta_bins < 1 || p.theta_bins > 360) {
    return Bad("theta_bins", p.theta_bins, "must be in [1, 360]");
  }
  if (!(p.p_track >= 0 && p.p_track <= 1)) return Bad("p_track", p.p_track, "must be in [0, 1]");
  const std::pair<absl::string_view, double> rewards[] = {
      {"bump_reward", p.bump_reward},     {"collision_reward", p.collision_reward},
      {"target_reward", p.target_reward}, {"exit_reward", p.exit_reward},
      {"step_reward", p.step_reward}};
  for (const auto& [flag, value] : rewards) {
    if (!std::isfinite(value)) return Bad(flag, value, "must be finite");
  }
  if (p.max_steps < 0) return Bad("max_steps", p.max_steps, "must be >= 0 (0: 4·W·H)");
  return ValidateDdpgParams(p.ddpg);
}

absl::Status ValidateDdpgParams(const DdpgParams& d) {
  if (d.hidden < 1 || d.hidden > 4096) return Bad("ddpg_hidden", d.hidden, "must be in [1, 4096]");
  if (!(d.actor_lr > 0 && d.actor_lr <= 1)) return Bad("ddpg_actor_lr", d.actor_lr, "must be in (0, 1]");
  if (!(d.critic_lr > 0 && d.critic_lr <= 1)) {
    return Bad("ddpg_critic_lr", d.critic_lr, "must be in (0, 1]");
  }
  if (!(d.tau > 0 && d.tau <= 1)) return Bad("ddpg_tau", d.tau, "must be in (0, 1]");
  if (d.batch < 1 || d.batch > 65536) return Bad("ddpg_batch", d.batch, "must be in [1, 65536]");
  if (d.buffer < d.batch || d.buffer > 100000000) {
    return Bad("ddpg_buffer", d.buffer, "must be in [--ddpg_batch, 1e8]");
  }
  if (!(d.noise >= 0 && d.noise <= 10)) return Bad("ddpg_noise", d.noise, "must be in [0, 10]");
  if (d.warmup < 0) return Bad("ddpg_warmup", d.warmup, "must be >= 0");
  if (d.train_every < 1) return Bad("ddpg_train_every", d.train_every, "must be >= 1");
  if (!(d.reward_scale > 0 && std::isfinite(d.reward_scale))) {
    return Bad("ddpg_reward_scale", d.reward_scale, "must be a finite number > 0");
  }
  return absl::OkStatus();
}

Params ResolveParams(Params params, const GridMap& map) {
  if (params.sensing_range < 0) {
    params.sensing_range = static_cast<int>(std::floor(params.observation_radius));
  }
  if (params.max_steps == 0) params.max_steps = 4 * map.width * map.height;
  return params;
}

}  // namespace mndq
