#include "common/env/path_search.h"

#include <algorithm>
#include <cstdlib>

namespace mndq {

ObstacleSums::ObstacleSums(const GridMap& map)
    : stride_(map.width + 1), sums_(static_cast<size_t>(stride_) * (map.height + 1), 0) {
  for (int y = 0; y < map.height; ++y) {
    for (int x = 0; x < map.width; ++x) {
      sums_[(y + 1) * stride_ + x + 1] = map.obstacle[y * map.width + x] +
                                         sums_[y * stride_ + x + 1] + sums_[(y + 1) * stride_ + x] -
                                         sums_[y * stride_ + x];
    }
  }
}

int ObstacleSums::Count(Cell a, Cell b) const {
  const int x0 = std::min(a.x, b.x), x1 = std::max(a.x, b.x) + 1;
  const int y0 = std::min(a.y, b.y), y1 = std::max(a.y, b.y) + 1;
  return sums_[y1 * stride_ + x1] - sums_[y0 * stride_ + x1] - sums_[y1 * stride_ + x0] +
         sums_[y0 * stride_ + x0];
}

PathSearch::PathSearch(const GridMap& map, int limit, const ObstacleSums* sums)
    : map_(&map),
      sums_(sums),
      limit_(std::clamp(limit, 0, map.NumCells())),
      reach_x_(std::min(limit_, map.width - 1)),
      reach_y_(std::min(limit_, map.height - 1)),
      side_x_(2 * reach_x_ + 1),
      stamp_(static_cast<size_t>(side_x_) * (2 * reach_y_ + 1), 0),
      dist_(stamp_.size(), 0) {
  queue_.reserve(stamp_.size());
}

int PathSearch::Slot(int cell) const {
  const int dx = cell % map_->width - to_x_, dy = cell / map_->width - to_y_;
  if (std::abs(dx) > reach_x_ || std::abs(dy) > reach_y_) return -1;
  return (dy + reach_y_) * side_x_ + dx + reach_x_;
}

int PathSearch::Search(int from, int to) {
  if (to == last_to_) {
    const int slot = Slot(from);
    if (slot >= 0 && stamp_[slot] == search_) return dist_[slot];
  }
  last_to_ = -1;
  if (++search_ == 0) {  // the stamps wrapped: forget every old label
    std::fill(stamp_.begin(), stamp_.end(), 0);
    search_ = 1;
  }
  const int w = map_->width, h = map_->height;
  to_x_ = to % w;
  to_y_ = to / w;
  const int goal = Slot(from);
  if (goal < 0 || map_->obstacle[from] || map_->obstacle[to]) return -1;
  const int start = Slot(to);
  stamp_[start] = search_;
  dist_[start] = 0;
  last_to_ = to;
  if (from == to) return 0;
  queue_.clear();
  queue_.push_back(start);
  // Window coordinates (wx, wy) are map coordinates (x0 + wx, y0 + wy); neighbours are found
  // by slot arithmetic, one division per cell taken from the queue.
  const int x0 = to_x_ - reach_x_, y0 = to_y_ - reach_y_;
  const int side_y = 2 * reach_y_ + 1;
  const uint8_t* obstacle = map_->obstacle.data();
  for (size_t head = 0; head < queue_.size(); ++head) {
    const int slot = queue_[head];
    const int d = dist_[slot];
    if (d == limit_) break;  // every later cell is at the limit too
    const int wx = slot % side_x_, wy = slot / side_x_;
    const int x = x0 + wx, y = y0 + wy;
    const int cell = y * w + x;
    const int next[4] = {
        wy > 0 && y > 0 && !obstacle[cell - w] ? slot - side_x_ : -1,
        wy + 1 < side_y && y + 1 < h && !obstacle[cell + w] ? slot + side_x_ : -1,
        wx + 1 < side_x_ && x + 1 < w && !obstacle[cell + 1] ? slot + 1 : -1,
        wx > 0 && x > 0 && !obstacle[cell - 1] ? slot - 1 : -1,
    };
    for (int n : next) {
      if (n < 0 || stamp_[n] == search_) continue;
      stamp_[n] = search_;
      dist_[n] = static_cast<uint16_t>(d + 1);
      // Every cell at distance d is labelled by now: `from`'s neighbours nearer `to` are known.
      if (n == goal) return d + 1;
      queue_.push_back(n);
    }
  }
  return -1;
}

int PathSearch::Distance(int from, int to) { return Search(from, to); }

int PathSearch::StepToward(int from, int to) {
  if (sums_ != nullptr) {
    const Cell f = map_->CellAt(from), t = map_->CellAt(to);
    const int manhattan = std::abs(t.x - f.x) + std::abs(t.y - f.y);
    // An obstacle-free rectangle: the search's answer without searching (see the header).
    if (manhattan <= limit_ && sums_->Count(f, t) == 0) {
      if (t.y != f.y) return t.y < f.y ? from - map_->width : from + map_->width;
      if (t.x != f.x) return t.x > f.x ? from + 1 : from - 1;
      return from;
    }
  }
  const int d = Search(from, to);
  if (d <= 0) return from;
  const int w = map_->width;
  const int x = from % w;
  const int cells = map_->NumCells();
  const int candidates[4] = {from - w, from + w, x + 1 < w ? from + 1 : -1, x > 0 ? from - 1 : -1};
  for (int n : candidates) {
    if (n < 0 || n >= cells) continue;
    const int slot = Slot(n);
    if (slot >= 0 && stamp_[slot] == search_ && dist_[slot] == d - 1) return n;
  }
  return from;  // unreachable: a labelled cell has a labelled neighbour one nearer
}

}  // namespace mndq
