// Everything a process needs to take part in a run, derived from the map, the parameters and
// the algorithm, or from a RunConfig received over the wire: the learner and every actor build
// theirs from the same RunConfig, so they cannot disagree on the map or the parameters.
#ifndef MNDQ_COMMON_RUN_RUN_SETUP_H_
#define MNDQ_COMMON_RUN_RUN_SETUP_H_

#include <cstdint>
#include <memory>
#include <vector>

#include "absl/functional/function_ref.h"
#include "absl/status/statusor.h"
#include "common/agent/agent_tables.h"
#include "common/agent/episode.h"
#include "common/agent/policy.h"
#include "common/agent/risk_state.h"
#include "common/agent/variant.h"
#include "common/env/grid_world.h"
#include "common/env/map.h"
#include "common/env/params.h"
#include "proto/mndq.pb.h"

namespace mndq {

struct EvalResult {
  int episodes = 0;
  double success_rate = 0;
  double mean_collisions = 0;
  double mean_steps = 0;
  double mean_reward = 0;
  GameTally game = {};  // summed over the episodes
};

// One row of a recorded episode: positions after the step (step 0: the start).
struct TrajectoryStep {
  int step = 0;
  Cell robot;
  std::vector<Cell> patrols;  // map order; empty on maps without a patrolman
  int action = -1;            // -1 at step 0
  StepEvents events;
  int patrol_behaviour = kNoBehaviour;  // the patrolman's choice in this step (PatrolBehaviour)
};

// Immovable: the policy refers to the risk states.
class RunSetup {
 public:
  // Validates the parameters and sizes the tables; errors name the flag or the map file.
  static absl::StatusOr<std::unique_ptr<RunSetup>> Create(const GridMap& map, const Params& params,
                                                          absl::string_view algo);
  // From a configuration received over the wire; errors say what in it is wrong.
  static absl::StatusOr<std::unique_ptr<RunSetup>> FromConfig(const proto::RunConfig& config);

  RunSetup(const RunSetup&) = delete;
  RunSetup& operator=(const RunSetup&) = delete;

  const GridMap& map() const { return map_; }
  const Params& params() const { return params_; }  // resolved
  const Variant& variant() const { return variant_; }
  const RiskStates& risk_states() const { return risk_states_; }
  const TableLayout& layout() const { return layout_; }
  const Policy& policy() const { return policy_; }
  const std::shared_ptr<const Terrain>& terrain() const { return terrain_; }

  // Greedy episodes (ε = 0) with `tables`, no learning, seeded from `seed`: the same result
  // for the same tables and seed. `trajectory`, if given, receives the first episode.
  EvalResult Evaluate(const AgentTables& tables, uint64_t seed, int episodes,
                      std::vector<TrajectoryStep>* trajectory) const;

  // The greedy-evaluation loop every algorithm shares (the same environment and policy
  // streams): `episode` runs one whole episode in `env` (it resets it) and calls `record`
  // after every step.
  using StepRecord = absl::FunctionRef<void(int action, const StepEvents& events)>;
  using EpisodeFn = absl::FunctionRef<EpisodeSummary(GridWorld& env, Rng& rng, StepRecord record)>;
  EvalResult EvaluateWith(uint64_t seed, int episodes, std::vector<TrajectoryStep>* trajectory,
                          EpisodeFn episode) const;

 private:
  RunSetup(const GridMap& map, const Params& params, const Variant& variant,
           const TableLayout& layout);

  GridMap map_;
  Params params_;
  Variant variant_;
  RiskStates risk_states_;
  TableLayout layout_;
  Policy policy_;
  std::shared_ptr<const Terrain> terrain_;
};

}  // namespace mndq

#endif  // MNDQ_COMMON_RUN_RUN_SETUP_H_
