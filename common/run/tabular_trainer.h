// MNDQ and its variants in one process with no transport: Algorithm 2 run directly
// (mndq_train --actors=0). Random streams: the environment and the acting policy of actor 0,
// the learner's planning, and separate ones for evaluation (DESIGN.md §8).
#ifndef MNDQ_COMMON_RUN_TABULAR_TRAINER_H_
#define MNDQ_COMMON_RUN_TABULAR_TRAINER_H_

#include <cstdint>
#include <memory>
#include <vector>

#include "absl/status/statusor.h"
#include "absl/strings/string_view.h"
#include "common/agent/dyna_learner.h"
#include "common/agent/episode.h"
#include "common/agent/policy.h"
#include "common/agent/risk_state.h"
#include "common/agent/variant.h"
#include "common/env/grid_world.h"
#include "common/env/map.h"
#include "common/env/params.h"
#include "common/run/run_setup.h"
#include "common/run/trainer.h"

namespace mndq {

class TabularTrainer : public Trainer {
 public:
  // Validates the parameters and sizes the tables; errors name the flag or the map file.
  static absl::StatusOr<std::unique_ptr<TabularTrainer>> Create(const GridMap& map,
                                                                const Params& params,
                                                                absl::string_view algo,
                                                                uint64_t seed);

  // One training episode: act ε-greedily / MNE, learn from every step.
  EpisodeSummary TrainEpisode() override;
  // Greedy episodes (ε = 0) with the current tables, no learning; the same result every call.
  // `trajectory`, if given, receives the first episode.
  EvalResult Evaluate(int episodes, std::vector<TrajectoryStep>* trajectory) const override {
    return setup_->Evaluate(learner_.tables(), seed_, episodes, trajectory);
  }

  const RunSetup& setup() const override { return *setup_; }
  std::string UpdatesSummary() const override;
  const AgentTables* tables() const override { return &learner_.tables(); }
  const GridMap& map() const { return setup_->map(); }
  const Params& params() const { return setup_->params(); }
  const Variant& variant() const { return setup_->variant(); }
  const DynaLearner& learner() const { return learner_; }
  uint64_t env_steps() const override { return env_steps_; }

 private:
  TabularTrainer(std::unique_ptr<RunSetup> setup, uint64_t seed);

  std::unique_ptr<RunSetup> setup_;
  uint64_t seed_;
  GridWorld env_;
  Observer observer_;
  Rng policy_rng_;
  DynaLearner learner_;
  uint64_t env_steps_ = 0;
};

}  // namespace mndq

#endif  // MNDQ_COMMON_RUN_TABULAR_TRAINER_H_
