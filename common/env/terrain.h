// What the environment (never the robot) knows about a map's geometry, precomputed once and
// shared read-only by every world on the map: a distance field per target (the patrolmen patrol
// along shortest paths, DESIGN.md §1), one from the patrolmen's starts (how soon a patrolman can
// be somewhere: the transition audit), and line of sight between cells up to a radius apart.
// Memory grows with the cells times the targets (and the sight window), never with the square
// of the cells: tracking a seen robot is a bounded local search (common/env/path_search.h).
//
// Line of sight between cell centres a and b is clear when both Bresenham lines, a→b and b→a,
// cross only free cells; taking both directions makes it symmetric. Kept as a bitmap over the
// (2·radius + 1)² window of every cell when that fits kMaxSightBitmapBytes, else traced per
// query (the same answers).
#ifndef MNDQ_COMMON_ENV_TERRAIN_H_
#define MNDQ_COMMON_ENV_TERRAIN_H_

#include <cstddef>
#include <cstdint>
#include <vector>

#include "common/env/distance_field.h"
#include "common/env/map.h"
#include "common/env/path_search.h"

namespace mndq {

inline constexpr size_t kMaxSightBitmapBytes = size_t{64} << 20;

class Terrain {
 public:
  static constexpr uint16_t kUnreachable = DistanceField::kUnreachable;

  // `sight_radius`: the largest Chebyshev offset line of sight is ever asked for.
  Terrain(const GridMap& map, int sight_radius);

  const GridMap& map() const { return map_; }
  int sight_radius() const { return radius_; }

  // Path length from `cell` to target t (map order), or kUnreachable.
  int TargetDistance(int t, int cell) const { return targets_[t].at(cell); }
  // One step from `from` along a shortest path to target t (DistanceField::StepToward).
  int StepTowardTarget(int from, int t) const { return targets_[t].StepToward(from); }
  // Path length from the nearest patrolman start to `cell` (kUnreachable on a map without one).
  int StartDistance(int cell) const { return starts_.at(cell); }
  // Clear line of sight. False for cells further apart than sight_radius() on either axis.
  bool LineOfSight(int a, int b) const {
    return LineOfSight(a, b, b % map_.width - a % map_.width, b / map_.width - a / map_.width);
  }
  // The same, given the offset (dx, dy) of b from a (no division: the environment step knows
  // its cells' coordinates).
  bool LineOfSight(int a, int b, int dx, int dy) const;
  // The obstacle counts of every rectangle: the tracking search's shortcut (path_search.h).
  const ObstacleSums& obstacle_sums() const { return sums_; }
  // Bytes of what the terrain precomputed (the fields and the sight bitmap).
  size_t MemoryBytes() const;

 private:
  bool TraceSight(int a, int b) const;

  GridMap map_;
  int cells_;
  int radius_;
  int window_;          // 2 * radius + 1
  int words_per_cell_;  // 64-bit words of the sight bitmap per cell
  std::vector<DistanceField> targets_;
  DistanceField starts_;
  ObstacleSums sums_;
  std::vector<uint64_t> sight_;  // [cell][offset bit]; empty: traced per query
};

}  // namespace mndq

#endif  // MNDQ_COMMON_ENV_TERRAIN_H_
