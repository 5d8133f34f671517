// Shortest 4-connected path lengths over a map's free cells from a set of source cells to every
// cell: one breadth-first search, W·H 16-bit values. The patrolman patrols along the field of its
// current target, and the transition audit bounds where a patrolman can be from the field of
// their starts (DESIGN.md §1). A map holds one field per target, never one per pair of cells.
#ifndef MNDQ_COMMON_ENV_DISTANCE_FIELD_H_
#define MNDQ_COMMON_ENV_DISTANCE_FIELD_H_

#include <cstdint>
#include <vector>

#include "common/env/map.h"

namespace mndq {

class DistanceField {
 public:
  static constexpr uint16_t kUnreachable = 0xFFFF;

  DistanceField() = default;
  // From every free cell of `sources` (obstacles among them are ignored).
  DistanceField(const GridMap& map, const std::vector<int>& sources);

  // Path length from the nearest source, or kUnreachable (an obstacle, or cut off).
  int at(int cell) const { return dist_[cell]; }
  // The neighbour of `from` one step nearer the sources (ties: N, S, E, W order); `from`
  // itself when it is a source or cannot reach one.
  // Precomputed (one byte a cell): the patrolmen take this step every environment step.
  int StepToward(int from) const { return from + offset_[step_[from]]; }

 private:
  // The step of StepToward from the distances: 0..3 for N, S, E, W, 4 to stay.
  int ChooseStep(int from) const;

  int width_ = 0;
  std::vector<uint16_t> dist_;
  int offset_[5] = {0, 0, 0, 0, 0};  // cell index change of N, S, E, W, stay
  std::vector<uint8_t> step_;        // [cell]: ChooseStep
};

}  // namespace mndq

#endif  // MNDQ_COMMON_ENV_DISTANCE_FIELD_H_
