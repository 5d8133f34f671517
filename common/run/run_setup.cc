#include "common/run/run_setup.h"

#include "absl/strings/str_cat.h"
#include "common/run/proto_convert.h"

namespace mndq {

absl::StatusOr<std::unique_ptr<RunSetup>> RunSetup::Create(const GridMap& map, const Params& params,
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
  const std::string& patrolman = config.params().patrolman();
  if (!patrolman.empty() && patrolman != "learned" && patrolman != "scripted") {
    return absl::InvalidArgumentError(
        absl::StrCat("patrolman \"", patrolman, "\": must be learned or scripted"));
  }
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
  Observer observer(variant_.risk, risk_states_);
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
  auto patrol_cells = [this](const std::vector<int>& cells) {
    std::vector<Cell> out;
    for (int c : cells) out.push_back(map_.CellAt(c));
    return out;
  };
  std::vector<EpisodeSummary> summaries;
  summaries.reserve(episodes);
  for (int e = 0; e < episodes; ++e) {
    const bool record = trajectory != nullptr && e == 0;
    if (record) {
      trajectory->clear();
      trajectory->push_back({.step = 0,
                             .robot = map_.robot_start,
                             .patrols = patrol_cells(env.patrols()),
                             .action = -1,
                             .events = {}});
    }
    summaries.push_back(episode(env, rng, [&](int action, const StepEvents& events) {
      if (record) {
        trajectory->push_back({.step = env.steps(),
                               .robot = map_.CellAt(env.robot()),
                               .patrols = patrol_cells(env.patrols()),
                               .action = action,
                               .events = events,
                               .patrol_behaviour = env.patrol_decision().behaviour});
      }
    }));
  }
  const EpisodeMeans m = Average(summaries);
  GameTally game;
  for (const EpisodeSummary& s : summaries) game += s.game;
  return {.episodes = episodes,
          .success_rate = m.success_rate,
          .mean_collisions = m.collisions,
          .mean_steps = m.steps,
          .mean_reward = m.reward,
          .game = game};
}

}  // namespace mndq
