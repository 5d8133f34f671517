// One seeded training run in one process, whatever the algorithm: MNDQ and its tabular
// variants (common/run/tabular_trainer.h) or the DDPG baseline (common/run/ddpg_trainer.h).
// mndq_train
// --actors=0 and mndq_experiment drive runs through this.
#ifndef MNDQ_COMMON_RUN_TRAINER_H_
#define MNDQ_COMMON_RUN_TRAINER_H_

#include <cstdint>
#include <memory>
#include <string>
#include <vector>

#include "absl/status/statusor.h"
#include "absl/strings/string_view.h"
#include "common/agent/agent_tables.h"
#include "common/agent/episode.h"
#include "common/env/map.h"
#include "common/env/params.h"
#include "common/run/run_setup.h"

namespace mndq {

class Trainer {
 public:
  virtual ~Trainer() = default;
  // One training episode: act with exploration, learn from every step.
  virtual EpisodeSummary TrainEpisode() = 0;
  // Greedy episodes with what was learned, no learning; the same result every call.
  // `trajectory`, if given, receives the first episode.
  virtual EvalResult Evaluate(int episodes, std::vector<TrajectoryStep>* trajectory) const = 0;
  virtual uint64_t env_steps() const = 0;
  // What the learner did besides acting: "1234 planning updates", "567 gradient steps".
  virtual std::string UpdatesSummary() const = 0;
  // The learned tables; null for an algorithm without tables (DDPG).
  virtual const AgentTables* tables() const = 0;
  virtual const RunSetup& setup() const = 0;
};

// Validates the parameters; errors name the flag or the map file.
absl::StatusOr<std::unique_ptr<Trainer>> MakeTrainer(const GridMap& map, const Params& params,
                                                     absl::string_view algo, uint64_t seed);

}  // namespace mndq

#endif  // MNDQ_COMMON_RUN_TRAINER_H_
