// The search-and-rescue grid world (paper §4, DESIGN.md §1), in the shape of EnvPool's Env:
// Reset(), Step(action), Done().
//
// A step: robot and patrolmen move at once. The robot moves (into an obstacle or off the map:
// a bump, it stays). Each patrolman, if it saw the robot at the start of the step (Euclidean
// distance <= r_o, line of sight), chooses to track it (one step along a shortest path to the
// robot's cell, common/env/path_search.h) or to patrol: one step along a shortest path to its
// current target, the targets taken in alphabetical order, over and over; patrolman i of n
// starts at target floor(i·T/n), so they patrol on their own phases. Learned (the default):
// greedy on the one table Q_p they share, as given to SetPatrolValues before the episode
// (common/env/patrolman.h); scripted: track with probability p_track. The patrolmen decide and
// draw in their map order.
// Caught: on one cell with a patrolman after the step, or swapped cells with one.
// Entering an uncollected target collects it; entering the exit with all collected is success.
#ifndef MNDQ_COMMON_ENV_GRID_WORLD_H_
#define MNDQ_COMMON_ENV_GRID_WORLD_H_

#include <cstdint>
#include <memory>
#include <vector>

#include "common/env/events.h"
#include "common/env/params.h"
#include "common/env/path_search.h"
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
  // What the patrolman chose in the last step (state 0: none saw the robot). With several,
  // the decision of the one nearest the robot's old cell among those that saw it (ties: map
  // order): the one the transition carries for Q_p (DESIGN.md §1).
  const PatrolDecision& patrol_decision() const { return patrol_decision_; }
  const PatrolStates& patrol_states() const { return patrol_states_; }
  bool Done() const { return done_; }

  const GridMap& map() const { return terrain_->map(); }
  int robot() const { return robot_; }         // cell index y·W + x
  Cell robot_xy() const { return robot_xy_; }  // the same as coordinates
  // The patrolmen's cells, in map order (empty when the map has none).
  const std::vector<int>& patrols() const { return patrols_; }
  uint32_t collected() const { return collected_; }
  uint32_t all_targets() const { return all_targets_; }
  int steps() const { return steps_; }

  // The robot's sensor: true and the offset patrol − robot of the nearest patrolman (Manhattan;
  // ties: map order) within Manhattan distance d_max with line of sight.
  bool SensePatrol(int* dx, int* dy) const;

 private:
  // Whether a patrolman at cell `patrol` sees a robot at cell `robot`, (dx, dy) = robot −
  // patrol. (The step keeps every position as a cell and as coordinates: no division.)
  bool PatrolSeesRobot(int patrol, int robot, int dx, int dy) const;
  // A patrolman's decision when it sees the robot at offset (dx, dy) = robot − patrolman.
  PatrolDecision Decide(int dx, int dy);

  std::shared_ptr<const Terrain> terrain_;
  Params params_;
  Rng rng_;
  double r_o_squared_;
  std::vector<int> target_cells_;
  PathSearch track_search_;
  int exit_cell_;
  uint32_t all_targets_;

  PatrolStates patrol_states_;
  std::vector<double> patrol_values_;
  PatrolDecision patrol_decision_;

  int robot_ = 0;
  Cell robot_xy_;
  std::vector<int> patrols_;
  std::vector<Cell> patrol_xy_;      // patrols_ as coordinates
  std::vector<int> patrol_targets_;  // each patrolman's current target, index into target_cells_
  uint32_t collected_ = 0;
  int steps_ = 0;
  bool done_ = false;
};

// The terrain a world with these (resolved) parameters needs.
std::shared_ptr<const Terrain> MakeTerrain(const GridMap& map, const Params& params);

}  // namespace mndq

#endif  // MNDQ_COMMON_ENV_GRID_WORLD_H_
