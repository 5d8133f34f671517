#include "common/env/distance_field.h"

#include <algorithm>

namespace mndq {

DistanceField::DistanceField(const GridMap& map, const std::vector<int>& sources)
    : width_(map.width), dist_(map.NumCells(), kUnreachable) {
  std::vector<int> queue;
  queue.reserve(map.NumCells());
  for (int s : sources) {
    if (map.obstacle[s] || dist_[s] == 0) continue;
    dist_[s] = 0;
    queue.push_back(s);
  }
  for (size_t head = 0; head < queue.size(); ++head) {
    const int c = queue[head];
    const Cell cc = map.CellAt(c);
    const Cell next[4] = {{cc.x, cc.y - 1}, {cc.x, cc.y + 1}, {cc.x + 1, cc.y}, {cc.x - 1, cc.y}};
    for (const Cell& n : next) {
      if (!map.IsFree(n)) continue;
      const int ni = map.Index(n);
      if (dist_[ni] != kUnreachable) continue;
      dist_[ni] = static_cast<uint16_t>(dist_[c] + 1);
      queue.push_back(ni);
    }
  }
  const int offsets[5] = {-width_, width_, 1, -1, 0};
  std::copy(offsets, offsets + 5, offset_);
  step_.resize(dist_.size());
  for (int c = 0; c < static_cast<int>(dist_.size()); ++c) {
    step_[c] = static_cast<uint8_t>(ChooseStep(c));
  }
}

int DistanceField::ChooseStep(int from) const {
  int best = 4;
  int best_dist = dist_[from];
  if (best_dist == 0 || best_dist == kUnreachable) return best;
  const int cells = static_cast<int>(dist_.size());
  const int x = from % width_;
  const int candidates[4] = {from - width_, from + width_, x + 1 < width_ ? from + 1 : -1,
                             x > 0 ? from - 1 : -1};
  for (int i = 0; i < 4; ++i) {
    const int n = candidates[i];
    if (n < 0 || n >= cells) continue;
    if (dist_[n] < best_dist) {
      best_dist = dist_[n];
      best = i;
    }
  }
  return best;
}

}  // namespace mndq
