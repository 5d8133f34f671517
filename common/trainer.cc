#include "common/trainer.h"

namespace mndq {

absl::StatusOr<std::unique_ptr<Trainer>> Trainer::Create(const GridMap& map, const Params& params,
                                                         absl::string_view algo, uint64_t seed) {
  absl::StatusOr<Variant> variant = VariantByName(algo);
  if (!variant.ok()) return variant.status();
  if (absl::Status s = ValidateParams(params); !s.ok()) return s;
  const Params resolved = ResolveParams(params, map);
  const RiskStates risk_states(resolved.sensing_range, resolved.theta_bins);
  absl::StatusOr<TableLayout> layout = MakeLayout(*variant, map, resolved, risk_states);
  if (!layout.ok()) return layout.status();
  return std::unique_ptr<Trainer>(new Trainer(map, resolved, *variant, *layout, seed));
}

Trainer::Trainer(const GridMap& map, const Params& params, const Variant& variant,
                 const TableLayout& layout, uint64_t seed)
    : map_(map),
      params_(params),
      variant_(variant),
      seed_(seed),
      risk_states_(params.sensing_range, params.theta_bins),
      terrain_(MakeTerrain(map_, params_)),
      policy_(variant_, params_, risk_states_),
      env_(terrain_, params_, Rng(seed, 0, Stream::kEnvironment)),
      observer_(variant_.risk, risk_states_, map_.width),
      policy_rng_(seed, 0, Stream::kPolicy),
      learner_(variant_, params_, risk_states_, layout,
               Rng(seed, Rng::kLearnerOwner, Stream::kPlanning)) {}

EpisodeSummary Trainer::TrainEpisode() {
  EpisodeSummary s = RunEpisode(env_, observer_, policy_, learner_.tables(), params_.epsilon,
                                policy_rng_, [this](const Transition& t, const GridWorld&) {
                                  learner_.Learn(t);
                                });
  env_steps_ += s.steps;
  return s;
}

EvalResult Trainer::Evaluate(int episodes, std::vector<TrajectoryStep>* trajectory) const {
  GridWorld env(terrain_, params_, Rng(seed_, 0, Stream::kEvaluationEnvironment));
  Observer observer(variant_.risk, risk_states_, map_.width);
  Rng rng(seed_, 0, Stream::kEvaluationPolicy);
  // (-1, -1) on maps without a patrolman.
  auto PatrolCell = [this](int cell) {
    return map_.has_patrolman ? map_.CellAt(cell) : Cell{-1, -1};
  };
  EvalResult result;
  result.episodes = episodes;
  for (int e = 0; e < episodes; ++e) {
    const bool record = trajectory != nullptr && e == 0;
    if (record) {
      trajectory->clear();
      trajectory->push_back({0, map_.robot_start, PatrolCell(env.patrol()), -1, {}});
    }
    const EpisodeSummary s = RunEpisode(
        env, observer, policy_, learner_.tables(), /*epsilon=*/0, rng,
        [&](const Transition& t, const GridWorld& w) {
          if (!record) return;
          trajectory->push_back({w.steps(), map_.CellAt(w.robot()), PatrolCell(w.patrol()),
                                 t.action, t.events});
        });
    result.success_rate += s.success;
    result.mean_collisions += s.collisions;
    result.mean_steps += s.steps;
    result.mean_reward += s.reward;
  }
  if (episodes > 0) {
    result.success_rate /= episodes;
    result.mean_collisions /= episodes;
    result.mean_steps /= episodes;
    result.mean_reward /= episodes;
  }
  return result;
}

}  // namespace mndq
