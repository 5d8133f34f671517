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
      words_per_cell_((window_ * window_ + 63) / 64),
      sums_(map_) {
  for (const Cell& t : map_.targets) targets_.emplace_back(map_, std::vector<int>{map_.Index(t)});
  std::vector<int> starts;
  for (const Cell& p : map_.patrol_starts) starts.push_back(map_.Index(p));
  starts_ = DistanceField(map_, starts);
  // Sight bitmap over the (2r+1)^2 window around each cell, when it fits.
  const size_t words = static_cast<size_t>(cells_) * words_per_cell_;
  if (words * sizeof(uint64_t) > kMaxSightBitmapBytes) return;
  sight_.assign(words, 0);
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

bool Terrain::TraceSight(int a, int b) const {
  const Cell ca = map_.CellAt(a), cb = map_.CellAt(b);
  return BresenhamClear(map_, ca, cb) && BresenhamClear(map_, cb, ca);
}

bool Terrain::LineOfSight(int a, int b, int dx, int dy) const {
  if (std::abs(dx) > radius_ || std::abs(dy) > radius_) return false;
  if (sight_.empty()) return TraceSight(a, b);
  const int bit = (dy + radius_) * window_ + (dx + radius_);
  return sight_[static_cast<size_t>(a) * words_per_cell_ + bit / 64] >> (bit % 64) & 1u;
}

size_t Terrain::MemoryBytes() const {
  return (targets_.size() + 1) * static_cast<size_t>(cells_) * (sizeof(uint16_t) + 1) +
         sight_.size() * sizeof(uint64_t) + sums_.MemoryBytes();
}

}  // namespace mndq
