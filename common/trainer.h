// MNDQ and its variants in one process with no transport: Algorithm 2 run directly
// (mndq_train --actors=0). Random streams: the environment and the acting policy of actor 0,
// the learner's planning, and separate ones for evaluation (DESIGN.md §8).
#ifndef MNDQ_COMMON_TRAINER_H_
#define MNDQ_COMMON_TRAINER_H_

#include <cstdint>
#include <memory>
#include "absl/strings/string_view.h"
#include <vector>

#include "absl/status/statusor.h"
#include "common/dyna_learner.h"
#include "common/episode.h"
#include "common/grid_world.h"
#include "common/map.h"
#include "common/params.h"
#include "common/policy.h"
#include "common/risk_state.h"
#include "common/variant.h"

namespace mndq {

struct EvalResult {
  int episodes = 0;
  double success_rate = 0;
  double mean_collisions = 0;
  double mean_steps = 0;
  double mean_reward = 0;
};

// One row of a recorded episode: positions after the step (step 0: the start).
struct TrajectoryStep {
  int step = 0;
  Cell robot;
  Cell patrol;
  int action = -1;  // -1 at step 0
  StepEvents events;
};

class Trainer {
 public:
  // Validates the parameters and sizes the tables; errors name the flag or the map file.
  static absl::StatusOr<std::unique_ptr<Trainer>> Create(const GridMap& map, const Params& params,
                                                         absl::string_view algo, uint64_t seed);

  // One training episode: act ε-greedily / MNE, learn from every step.
  EpisodeSummary TrainEpisode();
  // Greedy episodes (ε = 0) with the current tables, no learning; the same result every call.
  // `trajectory`, if given, receives the first episode.
  EvalResult Evaluate(int episodes, std::vector<TrajectoryStep>* trajectory) const;

  const GridMap& map() const { return map_; }
  const Params& params() const { return params_; }
  const Variant& variant() const { return variant_; }
  const DynaLearner& learner() const { return learner_; }
  uint64_t env_steps() const { return env_steps_; }

 private:
  Trainer(const GridMap& map, const Params& params, const Variant& variant,
          const TableLayout& layout, uint64_t seed);

  GridMap map_;
  Params params_;
  Variant variant_;
  uint64_t seed_;
  RiskStates risk_states_;
  std::shared_ptr<const Terrain> terrain_;
  Policy policy_;
  GridWorld env_;
  Observer observer_;
  Rng policy_rng_;
  DynaLearner learner_;
  uint64_t env_steps_ = 0;
};

}  // namespace mndq

#endif  // MNDQ_COMMON_TRAINER_H_
