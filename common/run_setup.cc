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
  GridWorld env(terrain_, params_, Rng(seed, 0, Stream::kEvaluationEnvironment));
  Observer observer(variant_.risk, risk_states_, map_.width);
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
    summaries.push_back(RunEpisode(
        env, observer, policy_, tables, /*epsilon=*/0, rng,
        [&](const Transition& t, const GridWorld& w) {
          if (record) {
            trajectory->push_back({w.steps(), map_.CellAt(w.robot()), patrol_cell(w.patrol()),
                                   t.action, t.events});
          }
          return true;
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
  return p;
}

}  // namespace mndq
