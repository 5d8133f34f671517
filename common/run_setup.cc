#include "common/run_setup.h"

#include "absl/strings/str_cat.h"

namespace mndq {

absl::StatusOr<std::unique_ptr<RunSetup>> RunSetup::Create(const GridMap& map,
                                                           const Params& params,
                                                           absl::string_view algo) {
  absl::StatusOr<Variant> variant = VariantByName(algo);
  if (!variant.ok()) return variant.status();
  if (absl::Status s = ValidateParams(params); !s.ok()) return s;
  const Params resolved = ResolveParams(params, map);
  const RiskStates risk_states(resolved.sensing_range, resolved.theta_bins);
  absl::StatusOr<TableLayout> layout = MakeLayout(*variant, map, resolved, risk_states);
  if (!layout.ok()) return layout.status();
  return std::unique_ptr<RunSetup>(new RunSetup(map, resolved, *variant, *layout));
}

absl::StatusOr<std::unique_ptr<RunSetup>> RunSetup::FromConfig(const proto::RunConfig& config) {
  absl::StatusOr<GridMap> map = ParseMap(config.map_text(), config.map_path());
  if (!map.ok()) return map.status();
  return Create(*map, FromProto(config.params()), config.algo());
}

RunSetup::RunSetup(const GridMap& map, const Params& params, const Variant& variant,
                   const TableLayout& layout)
    : map_(map),
      params_(params),
      variant_(variant),
      risk_states_(params.sensing_range, params.theta_bins),
      layout_(layout),
      policy_(variant_, params_, risk_states_),
      terrain_(MakeTerrain(map_, params_)) {}

EvalResult RunSetup::Evaluate(const AgentTables& tables, uint64_t seed, int episodes,
                              std::vector<TrajectoryStep>* trajectory) const {
  Observer observer(variant_.risk, risk_states_, map_.width);
  return EvaluateWith(seed, episodes, trajectory, [&](GridWorld& env, Rng& rng, StepRecord record) {
    return RunEpisode(env, observer, policy_, tables, /*epsilon=*/0, rng,
                      [&](const Transition& t, const GridWorld&) {
                        record(t.action, t.events);
                        return true;
                      });
  });
}

EvalResult RunSetup::EvaluateWith(uint64_t seed, int episodes,
                                  std::vector<TrajectoryStep>* trajectory,
                                  EpisodeFn episode) const {
  GridWorld env(terrain_, params_, Rng(seed, 0, Stream::kEvaluationEnvironment));
  Rng rng(seed, 0, Stream::kEvaluationPolicy);
  auto patrol_cell = [this](int cell) {
    return map_.has_patrolman ? map_.CellAt(cell) : Cell{-1, -1};
  };
  std::vector<EpisodeSummary> summaries;
  summaries.reserve(episodes);
  for (int e = 0; e < episodes; ++e) {
    const bool record = trajectory != nullptr && e == 0;
    if (record) {
      trajectory->clear();
      trajectory->push_back({0, map_.robot_start, patrol_cell(env.patrol()), -1, {}});
    }
    summaries.push_back(episode(env, rng, [&](int action, const StepEvents& events) {
      if (record) {
        trajectory->push_back(
            {env.steps(), map_.CellAt(env.robot()), patrol_cell(env.patrol()), action, events});
      }
    }));
  }
  const EpisodeMeans m = Average(summaries);
  return {episodes, m.success_rate, m.collisions, m.steps, m.reward};
}

proto::Params ToProto(const Params& p) {
  proto::Params q;
  q.set_alpha(p.alpha);
  q.set_gamma(p.gamma);
  q.set_epsilon(p.epsilon);
  q.set_planning_steps(p.planning_steps);
  q.set_observation_radius(p.observation_radius);
  q.set_sensing_range(p.sensing_range);
  q.set_theta_bins(p.theta_bins);
  q.set_p_track(p.p_track);
  q.set_bump_reward(p.bump_reward);
  q.set_collision_reward(p.collision_reward);
  q.set_target_reward(p.target_reward);
  q.set_exit_reward(p.exit_reward);
  q.set_step_reward(p.step_reward);
  q.set_max_steps(p.max_steps);
  q.set_stay_action(p.stay_action);
  proto::DdpgParams* d = q.mutable_ddpg();
  d->set_hidden(p.ddpg.hidden);
  d->set_actor_lr(p.ddpg.actor_lr);
  d->set_critic_lr(p.ddpg.critic_lr);
  d->set_tau(p.ddpg.tau);
  d->set_batch(p.ddpg.batch);
  d->set_buffer(p.ddpg.buffer);
  d->set_noise(p.ddpg.noise);
  d->set_warmup(p.ddpg.warmup);
  d->set_train_every(p.ddpg.train_every);
  d->set_reward_scale(p.ddpg.reward_scale);
  return q;
}

Params FromProto(const proto::Params& q) {
  Params p;
  p.alpha = q.alpha();
  p.gamma = q.gamma();
  p.epsilon = q.epsilon();
  p.planning_steps = q.planning_steps();
  p.observation_radius = q.observation_radius();
  p.sensing_range = q.sensing_range();
  p.theta_bins = q.theta_bins();
  p.p_track = q.p_track();
  p.bump_reward = q.bump_reward();
  p.collision_reward = q.collision_reward();
  p.target_reward = q.target_reward();
  p.exit_reward = q.exit_reward();
  p.step_reward = q.step_reward();
  p.max_steps = q.max_steps();
  p.stay_action = q.stay_action();
  if (q.has_ddpg()) {  // configurations written before DDPG existed keep the defaults
    const proto::DdpgParams& d = q.ddpg();
    p.ddpg.hidden = d.hidden();
    p.ddpg.actor_lr = d.actor_lr();
    p.ddpg.critic_lr = d.critic_lr();
    p.ddpg.tau = d.tau();
    p.ddpg.batch = d.batch();
    p.ddpg.buffer = d.buffer();
    p.ddpg.noise = d.noise();
    p.ddpg.warmup = d.warmup();
    p.ddpg.train_every = d.train_every();
    p.ddpg.reward_scale = d.reward_scale();
  }
  return p;
}

}  // namespace mndq
