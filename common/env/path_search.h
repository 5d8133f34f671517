// A bounded breadth-first search for the tracking patrolman's next step (DESIGN.md §1): the
// neighbour of `from` one step along a shortest 4-connected path to `to`, searched only among
// paths of at most `limit` steps, so one search touches at most (2·limit + 1)² cells however
// large the map is. The patrolman only tracks a robot it sees (Euclidean distance <= r_o, line of
// sight), and GridWorld asks with limit = 4·ceil(r_o), twice the longest Manhattan distance it
// sees across: room for a detour round the obstacles beside a line of sight. A robot seen but
// reachable only by a longer detour is one the patrolman cannot step toward (it stays, as it
// does toward a cell it cannot reach at all).
//
// Within the limit the answer is the one a search over the whole map gives (ties: N, S, E, W
// order), so small maps behave as they did with all-pairs distances. Not thread-safe: each
// GridWorld owns one (the scratch space is reused between searches).
//
// Given the map's ObstacleSums, StepToward first asks whether the rectangle spanned by `from`
// and `to` holds no obstacle: then the Manhattan distance is the path length (a monotone path
// runs inside it, and none is shorter), and the first of N, S, E, W that shortens it is the
// step the search would choose — no search at all. In the open, where a tracking patrolman
// mostly is, that is most steps (the environment step's profile had the search at a third).
#ifndef MNDQ_COMMON_ENV_PATH_SEARCH_H_
#define MNDQ_COMMON_ENV_PATH_SEARCH_H_

#include <cstddef>
#include <cstdint>
#include <vector>

#include "common/env/map.h"

namespace mndq {

// Obstacles in any rectangle of a map in O(1): a summed-area table, (W + 1)·(H + 1) counts.
class ObstacleSums {
 public:
  explicit ObstacleSums(const GridMap& map);
  // The obstacles in the rectangle with corners a and b (inclusive, in any order).
  int Count(Cell a, Cell b) const;
  size_t MemoryBytes() const { return sums_.size() * sizeof(int32_t); }

 private:
  int stride_;                 // W + 1
  std::vector<int32_t> sums_;  // [(y + 1)·stride + x + 1]: the obstacles in [0, x] × [0, y]
};

class PathSearch {
 public:
  // `sums`, if given, is `map`'s and outlives the search (the terrain's, shared by the worlds).
  PathSearch(const GridMap& map, int limit, const ObstacleSums* sums = nullptr);

  int limit() const { return limit_; }
  // The first step from `from` toward `to`; `from` when already there, or when no path of at
  // most limit() steps exists.
  int StepToward(int from, int to);
  // The path length from `from` to `to`, or -1 when it is longer than limit() (or none).
  int Distance(int from, int to);

 private:
  // Breadth-first from `to` until `from` is labelled; its distance, or -1. Leaves the labels
  // of this search (stamp_ == search_) in dist_.
  int Search(int from, int to);
  int Slot(int cell) const;  // index into the window around the last search's `to`, or -1

  const GridMap* map_;
  const ObstacleSums* sums_;
  int limit_;
  int reach_x_, reach_y_;  // the window's half sides: the limit, or the map's extent
  int side_x_;
  int to_x_ = 0, to_y_ = 0;
  uint32_t search_ = 0;
  // The `to` of the last search whose labels stand, or -1. A query with the same `to` whose
  // `from` it labelled is answered from them: every cell nearer `to` than a labelled one is
  // labelled too (a patrolman tracking a robot that stays asks that again and again).
  int last_to_ = -1;
  std::vector<uint32_t> stamp_;  // [slot]: the search that labelled it
  std::vector<uint16_t> dist_;   // [slot]
  std::vector<int> queue_;
};

}  // namespace mndq

#endif  // MNDQ_COMMON_ENV_PATH_SEARCH_H_
