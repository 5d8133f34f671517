#include "common/run/tabular_trainer.h"

#include "absl/strings/str_cat.h"

namespace mndq {

absl::StatusOr<std::unique_ptr<TabularTrainer>> TabularTrainer::Create(const GridMap& map,
                                                                       const Params& params,
                                                                       absl::string_view algo,
                                                                       uint64_t seed) {
  absl::StatusOr<std::unique_ptr<RunSetup>> setup = RunSetup::Create(map, params, algo);
  if (!setup.ok()) return setup.status();
  return std::unique_ptr<TabularTrainer>(new TabularTrainer(std::move(*setup), seed));
}

TabularTrainer::TabularTrainer(std::unique_ptr<RunSetup> setup, uint64_t seed)
    : setup_(std::move(setup)),
      seed_(seed),
      env_(setup_->terrain(), setup_->params(), Rng(seed, 0, Stream::kEnvironment)),
      observer_(setup_->variant().risk, setup_->risk_states()),
      policy_rng_(seed, 0, Stream::kPolicy),
      learner_(setup_->variant(), setup_->params(), setup_->risk_states(), setup_->layout(),
               Rng(seed, Rng::kLearnerOwner, Stream::kPlanning)) {}

EpisodeSummary TabularTrainer::TrainEpisode() {
  EpisodeSummary s =
      RunEpisode(env_, observer_, setup_->policy(), learner_.tables(), setup_->params().epsilon,
                 policy_rng_, [this](const Transition& t, const GridWorld&) {
                   learner_.Learn(t);
                   return true;
                 });
  env_steps_ += s.steps;
  return s;
}

}  // namespace mndq

namespace mndq {

std::string TabularTrainer::UpdatesSummary() const {
  return absl::StrCat(learner_.planning_updates(), " planning updates");
}

}  // namespace mndq
