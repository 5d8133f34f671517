// What the environment (never the robot) knows about a map's geometry, precomputed once:
// shortest-path distances between all pairs of cells (the patrolman patrols and tracks along
// shortest paths, DESIGN.md §1) and line of sight between cells up to a radius apart.
//
// Line of sight between cell centres a and b is clear when both Bresenham lines, a→b and b→a,
// cross only free cells; taking both directions makes it symmetric.
#ifndef MNDQ_COMMON_ENV_TERRAIN_H_
#define MNDQ_COMMON_ENV_TERRAIN_H_

#include <cstdint>
#include <vector>

#include "common/env/map.h"

namespace mndq {

class Terrain {
 public:
  static constexpr uint16_t kUnreachable = 0xFFFF;

  // `sight_radius`: the largest Chebyshev offset line of sight is ever asked for.
  Terrain(const GridMap& map, int sight_radius);

  const GridMap& map() const { return map_; }
  int sight_radius() const { return radius_; }

  // Length of a shortest 4-connected path over free cells, or kUnreachable.
  int Distance(int from, int to) const { return dist_[static_cast<size_t>(to) * cells_ + from]; }
  // The neighbour of `from` one step along a shortest path to `to` (ties: N, S, E, W order);
  // `from` itself when already there or when `to` is unreachable.
  int StepToward(int from, int to) const;
  // Clear line of sight. False for cells further apart than sight_radius() on either axis.
  bool LineOfSight(int a, int b) const;

 private:
  GridMap map_;
  int cells_;
  int radius_;
  int window_;                   // 2 * radius + 1
  int words_per_cell_;           // 64-bit words of the sight bitmap per cell
  std::vector<uint16_t> dist_;   // [to][from]
  std::vector<uint64_t> sight_;  // [cell][offset bit]
};

}  // namespace mndq

#endif  // MNDQ_COMMON_ENV_TERRAIN_H_
