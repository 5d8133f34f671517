#include "common/env/terrain.h"

#include <algorithm>
#include <cstdlib>

namespace mndq {
namespace {

// Bresenham from a to b; true when every cell on the way is free.
bool BresenhamClear(const GridMap& map, Cell a, Cell b) {
  int x = a.x, y = a.y;
  const int dx = std::abs(b.x - a.x), dy = -std::abs(b.y - a.y);
  const int sx = a.x < b.x ? 1 : -1, sy = a.y < b.y ? 1 : -1;
  int err = dx + dy;
  while (true) {
    if (!map.IsFree({x, y})) return false;
    if (x == b.x && y == b.y) return true;
    const int e2 = 2 * err;
    if (e2 >= dy) {
      err += dy;
      x += sx;
    }
    if (e2 <= dx) {
      err += dx;
      y += sy;
    }
  }
}

}  // namespace

Terrain::Terrain(const GridMap& map, int sight_radius)
    : map_(map),
      cells_(map.NumCells()),
      radius_(std::clamp(sight_radius, 0, std::max(map.width, map.height))),
      window_(2 * radius_ + 1),
      words_per_cell_((window_ * window_ + 63) / 64) {
  // All-pairs BFS over free cells.
  dist_.assign(static_cast<size_t>(cells_) * cells_, kUnreachable);
  std::vector<int> queue(cells_);
  for (int to = 0; to < cells_; ++to) {
    if (map_.obstacle[to]) continue;
    uint16_t* row = &dist_[static_cast<size_t>(to) * cells_];
    int head = 0, tail = 0;
    row[to] = 0;
    queue[tail++] = to;
    while (head < tail) {
      const int c = queue[head++];
      const Cell cc = map_.CellAt(c);
      const Cell next[4] = {{cc.x, cc.y - 1}, {cc.x, cc.y + 1}, {cc.x + 1, cc.y}, {cc.x - 1, cc.y}};
      for (const Cell& n : next) {
        if (!map_.IsFree(n)) continue;
        const int ni = map_.Index(n);
        if (row[ni] != kUnreachable) continue;
        row[ni] = row[c] + 1;
        queue[tail++] = ni;
      }
    }
  }
  // Sight bitmap over the (2r+1)^2 window around each cell.
  sight_.assign(static_cast<size_t>(cells_) * words_per_cell_, 0);
  for (int a = 0; a < cells_; ++a) {
    const Cell ca = map_.CellAt(a);
    if (map_.obstacle[a]) continue;
    for (int dy = -radius_; dy <= radius_; ++dy) {
      for (int dx = -radius_; dx <= radius_; ++dx) {
        const Cell cb{ca.x + dx, ca.y + dy};
        if (!map_.IsFree(cb)) continue;
        if (!BresenhamClear(map_, ca, cb) || !BresenhamClear(map_, cb, ca)) continue;
        const int bit = (dy + radius_) * window_ + (dx + radius_);
        sight_[static_cast<size_t>(a) * words_per_cell_ + bit / 64] |= uint64_t{1} << (bit % 64);
      }
    }
  }
}

int Terrain::StepToward(int from, int to) const {
  const uint16_t* row = &dist_[static_cast<size_t>(to) * cells_];
  int best = from;
  int best_dist = row[from];
  if (best_dist == 0 || best_dist == kUnreachable) return from;
  const int w = map_.width;
  const int x = from % w;
  const int candidates[4] = {from - w, from + w, x + 1 < w ? from + 1 : -1, x > 0 ? from - 1 : -1};
  for (int n : candidates) {
    if (n < 0 || n >= cells_) continue;
    if (row[n] < best_dist) {
      best_dist = row[n];
      best = n;
    }
  }
  return best;
}

bool Terrain::LineOfSight(int a, int b) const {
  const int dx = b % map_.width - a % map_.width;
  const int dy = b / map_.width - a / map_.width;
  if (std::abs(dx) > radius_ || std::abs(dy) > radius_) return false;
  const int bit = (dy + radius_) * window_ + (dx + radius_);
  return sight_[static_cast<size_t>(a) * words_per_cell_ + bit / 64] >> (bit % 64) & 1u;
}

}  // namespace mndq
