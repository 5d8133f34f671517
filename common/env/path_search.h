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
#ifndef MNDQ_COMMON_ENV_PATH_SEARCH_H_
#define MNDQ_COMMON_ENV_PATH_SEARCH_H_

#include <cstdint>
#include <vector>

#include "common/env/map.h"

namespace mndq {

class PathSearch {
 public:
  PathSearch(const GridMap& map, int limit);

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
  int limit_;
  int reach_x_, reach_y_;  // the window's half sides: the limit, or the map's extent
  int side_x_;
  int to_x_ = 0, to_y_ = 0;
  uint32_t search_ = 0;
  std::vector<uint32_t> stamp_;  // [slot]: the search that labelled it
  std::vector<uint16_t> dist_;   // [slot]
  std::vector<int> queue_;
};

}  // namespace mndq

#endif  // MNDQ_COMMON_ENV_PATH_SEARCH_H_
