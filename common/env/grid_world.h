// The search-and-rescue grid world (paper §4, DESIGN.md §1), in the shape of EnvPool's Env:
// Reset(), Step(action), Done().
//
// A step: robot and patrolman move at once. The robot moves (into an obstacle or off the map:
// a bump, it stays). The patrolman, if it saw the robot at the start of the step (Euclidean
// distance <= r_o, line of sight), chooses to track it (one step along a shortest path to the
// robot's cell) or to patrol: one step along a shortest path to its current target, the targets
// taken in alphabetical order, over and over. Learned (the default): greedy on its table Q_p as
// given to SetPatrolValues before the episode (common/env/patrolman.h); scripted: track with
// probability p_track.
// Caught: on one cell after the step, or swapped cells.
// Entering an uncollected target collects it; entering the exit with all collected is success.
#ifndef MNDQ_COMMON_ENV_GRID_WORLD_H_
#define MNDQ_COMMON_ENV_GRID_WORLD_H_

#include <cstdint>
#include <memory>
#include <vector>

#include "common/env/events.h"
#include "common/env/params.h"
#include "common/env/patrolman.h"
#include "common/env/terrain.h"
#include "common/util/random.h"

namespace mndq {

class GridWorld {
 public:
  // `params` must be resolved (ResolveParams). The terrain is shared, read-only, and must
  // have a sight radius of at least max(ceil(r_o), d_max) (MakeTerrain does that).
  GridWorld(std::shared_ptr<const Terrain> terrain, const Params& params, Rng rng);

  void Reset();
  StepEvents Step(int action);
  // The learned patrolman's table Q_p ([s_p][b], patrol_states().count() · 2 values), copied:
  // the patrolman acts on it until the next call ("the behavior with the highest rewards for
  // every episode": callers give it before each episode's Reset). Zeros until then.
  void SetPatrolValues(const std::vector<double>& q);
  // What the patrolman chose in the last step (state 0: it did not see the robot).
  const PatrolDecision& patrol_decision() const { return patrol_decision_; }
  const PatrolStates& patrol_states() const { return patrol_states_; }
  bool Done() const { return done_; }

  const GridMap& map() const { return terrain_->map(); }
  int robot() const { return robot_; }    // cell index y·W + x
  int patrol() const { return patrol_; }  // meaningless when the map has no patrolman
  uint32_t collected() const { return collected_; }
  uint32_t all_targets() const { return all_targets_; }
  int steps() const { return steps_; }

  // The robot's sensor: true and the offset patrol − robot when the patrolman is within
  // Manhattan distance d_max with line of sight.
  bool SensePatrol(int* dx, int* dy) const;

 private:
  // Whether the patrolman sees a robot at `robot`.
  bool PatrolSeesRobot(int robot) const;

  std::shared_ptr<const Terrain> terrain_;
  Params params_;
  Rng rng_;
  double r_o_squared_;
  std::vector<int> target_cells_;
  int exit_cell_;
  uint32_t all_targets_;

  PatrolStates patrol_states_;
  std::vector<double> patrol_values_;
  PatrolDecision patrol_decision_;

  int robot_ = 0;
  int patrol_ = 0;
  int patrol_target_ = 0;  // index into target_cells_
  uint32_t collected_ = 0;
  int steps_ = 0;
  bool done_ = false;
};

// The terrain a world with these (resolved) parameters needs.
std::shared_ptr<const Terrain> MakeTerrain(const GridMap& map, const Params& params);

}  // namespace mndq

#endif  // MNDQ_COMMON_ENV_GRID_WORLD_H_
