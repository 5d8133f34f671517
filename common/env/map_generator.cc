#include "common/env/map_generator.h"

#include <algorithm>
#include <charconv>
#include <cmath>
#include <cstdlib>
#include <vector>

#include "absl/strings/str_cat.h"
#include "absl/strings/str_split.h"
#include "common/util/random.h"
#include "glog/logging.h"

namespace mndq {
namespace {

// The generator's stream: Rng(spec.seed, kMapGeneratorOwner, Stream::kEnvironment). The owner
// is one no actor (small ids) and not the learner (kLearnerOwner) uses, so a map seed never
// replays the episodes' stream of the same seed.
constexpr uint32_t kMapGeneratorOwner = 0xFFFFFFFEu;

constexpr int kDx[] = {0, 0, 1, -1};
constexpr int kDy[] = {-1, 1, 0, 0};

// Block tries per cell of the map before the rest of the obstacles are single cells.
constexpr int kBlockTriesPerCell = 8;
constexpr int kMaxBlockSide = 3;
// A room is at least this many cells across; a wall across kSecondDoorSpan cells or more has
// two doors.
constexpr int kMinRoomSide = 2;
constexpr int kSecondDoorSpan = 10;
// Random cells drawn per target, the one farthest from everything placed kept (Mitchell's
// best-candidate sampling: spread out, still random).
constexpr int kTargetCandidates = 12;

// Cells x0..x0+w-1 by y0..y0+h-1.
struct Rect {
  int x0 = 0, y0 = 0, w = 0, h = 0;
  int Area() const { return w * h; }
};

int ObstacleGoal(const MapSpec& spec) {
  return static_cast<int>(std::lround(spec.density * spec.width * spec.height));
}

int NeededFreeCells(const MapSpec& spec) { return 2 + spec.patrolmen + spec.targets; }

// The shortest text that reads back as `value` (0.2 is "0.2", not "0.20000000000000001"): the
// header's command then makes the same map again.
std::string ShortestDouble(double value) {
  char buf[32];
  const std::to_chars_result r = std::to_chars(buf, buf + sizeof buf, value);
  return std::string(buf, r.ptr);
}

int Manhattan(Cell a, Cell b) { return std::abs(a.x - b.x) + std::abs(a.y - b.y); }

// The obstacle layer while it is built. Invariant: the free cells form one 4-connected
// component; TryPlace and TryPlaceCells keep it.
class ObstacleGrid {
 public:
  ObstacleGrid(int width, int height)
      : width_(width),
        height_(height),
        obstacle_(width * height, 0),
        stamp_(width * height, 0),
        goal_(width * height, 0) {}

  int width() const { return width_; }
  int height() const { return height_; }
  int obstacles() const { return obstacles_; }
  const std::vector<uint8_t>& obstacle() const { return obstacle_; }
  bool Free(int x, int y) const {
    return x >= 0 && y >= 0 && x < width_ && y < height_ && !obstacle_[y * width_ + x];
  }
  bool AllFree(const Rect& r) const {
    for (int y = r.y0; y < r.y0 + r.h; ++y) {
      for (int x = r.x0; x < r.x0 + r.w; ++x) {
        if (!Free(x, y)) return false;
      }
    }
    return true;
  }

  // Makes the free rectangle `r` obstacles unless that would split the free cells.
  bool TryPlace(const Rect& r) {
    DCHECK(AllFree(r));
    if (!KeepsFreeCellsConnected(r)) return false;
    for (int y = r.y0; y < r.y0 + r.h; ++y) {
      for (int x = r.x0; x < r.x0 + r.w; ++x) obstacle_[y * width_ + x] = 1;
    }
    obstacles_ += r.Area();
    return true;
  }

  // Makes the free `cells` obstacles unless that would split the free cells (a wall).
  bool TryPlaceCells(const std::vector<int>& cells) {
    for (int i : cells) obstacle_[i] = 1;
    if (FreeCellsConnected()) {
      obstacles_ += static_cast<int>(cells.size());
      return true;
    }
    for (int i : cells) obstacle_[i] = 0;
    return false;
  }

 private:
  // The free cells stay connected after `r` is filled iff the free cells next to `r` stay
  // connected to each other (every other free cell reached `r` through one of them). Cheap
  // case first: walking the ring of cells around `r` (consecutive ones share an edge), those
  // neighbours all lie in one run of free ring cells. Otherwise a search, stopped as soon as it
  // has met them all.
  bool KeepsFreeCellsConnected(const Rect& r) {
    ring_.clear();
    const int left = r.x0 - 1, right = r.x0 + r.w, top = r.y0 - 1, bottom = r.y0 + r.h;
    for (int x = left; x <= right; ++x) ring_.push_back({x, top});
    for (int y = r.y0; y < bottom; ++y) ring_.push_back({right, y});
    for (int x = right; x >= left; --x) ring_.push_back({x, bottom});
    for (int y = bottom - 1; y >= r.y0; --y) ring_.push_back({left, y});
    const int n = static_cast<int>(ring_.size());
    auto is_corner = [&](int i) {
      return i == 0 || i == r.w + 1 || i == r.w + r.h + 2 || i == 2 * r.w + r.h + 3;
    };
    int start = -1;
    for (int i = 0; i < n && start < 0; ++i) {
      if (!Free(ring_[i].x, ring_[i].y)) start = i;
    }
    if (start < 0) return true;  // the whole ring is free: one run
    int runs_with_neighbours = 0, neighbours = 0;
    bool in_run = false, run_has_neighbour = false;
    for (int k = 1; k <= n; ++k) {
      const int i = (start + k) % n;
      const bool free = Free(ring_[i].x, ring_[i].y);
      if (free) {
        in_run = true;
        if (!is_corner(i)) {
          run_has_neighbour = true;
          ++neighbours;
        }
      } else if (in_run) {
        runs_with_neighbours += run_has_neighbour ? 1 : 0;
        in_run = run_has_neighbour = false;
      }
    }
    if (runs_with_neighbours <= 1) return true;

    // Search from one neighbour around the filled rectangle.
    NextEpoch();
    for (int y = r.y0; y < r.y0 + r.h; ++y) {
      for (int x = r.x0; x < r.x0 + r.w; ++x) stamp_[y * width_ + x] = epoch_;  // as if filled
    }
    int first = -1;
    for (int i = 0; i < n; ++i) {
      if (is_corner(i) || !Free(ring_[i].x, ring_[i].y)) continue;
      const int index = ring_[i].y * width_ + ring_[i].x;
      goal_[index] = epoch_;
      if (first < 0) first = index;
    }
    return Search(first, neighbours) == neighbours;
  }

  bool FreeCellsConnected() {
    int free = 0, first = -1;
    NextEpoch();
    for (int i = 0; i < width_ * height_; ++i) {
      if (obstacle_[i]) continue;
      ++free;
      goal_[i] = epoch_;
      if (first < 0) first = i;
    }
    return free == 0 || Search(first, free) == free;
  }

  // Visits the free cells reachable from `from` that the current epoch has not stamped; counts
  // the goal cells met and stops at `goals` of them.
  int Search(int from, int goals) {
    queue_.assign(1, from);
    stamp_[from] = epoch_;
    int met = goal_[from] == epoch_ ? 1 : 0;
    for (size_t head = 0; head < queue_.size() && met < goals; ++head) {
      const Cell c{queue_[head] % width_, queue_[head] / width_};
      for (int d = 0; d < 4; ++d) {
        const int x = c.x + kDx[d], y = c.y + kDy[d];
        if (!Free(x, y)) continue;
        const int index = y * width_ + x;
        if (stamp_[index] == epoch_) continue;
        stamp_[index] = epoch_;
        if (goal_[index] == epoch_) ++met;
        queue_.push_back(index);
      }
    }
    return met;
  }

  void NextEpoch() {
    if (++epoch_ == 0) {  // wrapped: old stamps would match again
      std::fill(stamp_.begin(), stamp_.end(), 0);
      std::fill(goal_.begin(), goal_.end(), 0);
      epoch_ = 1;
    }
  }

  int width_, height_;
  std::vector<uint8_t> obstacle_;
  int obstacles_ = 0;
  // Scratch of the searches: a cell is seen (stamp_) or wanted (goal_) when it holds epoch_.
  std::vector<uint32_t> stamp_, goal_;
  uint32_t epoch_ = 0;
  std::vector<Cell> ring_;
  std::vector<int> queue_;
};

// Single cells, in random order, until `goal` obstacles. Each pass over the free cells places
// at least one (a leaf of a spanning tree of the free cells never splits them), so this ends.
void PlaceSingles(ObstacleGrid& grid, int goal, Rng& rng) {
  std::vector<int> order(grid.width() * grid.height());
  while (grid.obstacles() < goal) {
    for (int i = 0; i < static_cast<int>(order.size()); ++i) order[i] = i;
    for (int i = static_cast<int>(order.size()) - 1; i > 0; --i) {
      std::swap(order[i], order[rng.UniformInt(i + 1)]);
    }
    const int before = grid.obstacles();
    for (int i : order) {
      if (grid.obstacles() >= goal) break;
      const Rect cell{.x0 = i % grid.width(), .y0 = i / grid.width(), .w = 1, .h = 1};
      if (grid.AllFree(cell)) grid.TryPlace(cell);
    }
    CHECK_GT(grid.obstacles(), before) << "a pass over the free cells placed none";
  }
}

// Random rectangles 1..kMaxBlockSide a side on free cells, shrunk to what the goal leaves.
void PlaceBlocks(ObstacleGrid& grid, int goal, Rng& rng) {
  const int tries = kBlockTriesPerCell * grid.width() * grid.height();
  for (int t = 0; t < tries && grid.obstacles() < goal; ++t) {
    Rect r{.w = 1 + static_cast<int>(rng.UniformInt(kMaxBlockSide)),
           .h = 1 + static_cast<int>(rng.UniformInt(kMaxBlockSide))};
    const int left = goal - grid.obstacles();
    if (r.Area() > left) {
      r.w = std::min(r.w, left);
      r.h = std::max(1, left / r.w);
    }
    r.w = std::min(r.w, grid.width());
    r.h = std::min(r.h, grid.height());
    r.x0 = static_cast<int>(rng.UniformInt(grid.width() - r.w + 1));
    r.y0 = static_cast<int>(rng.UniformInt(grid.height() - r.h + 1));
    if (grid.AllFree(r)) grid.TryPlace(r);
  }
}

// One wall across `room`, splitting it in two rooms at least kMinRoomSide across, with one or
// two doors, and never against a door of the walls around it. False when there is no room for
// one, or the wall would split the free cells. The wall is cut short where the goal ends.
bool SplitRoom(ObstacleGrid& grid, const Rect& room, int goal, Rng& rng, std::vector<Rect>* rooms) {
  const int min_across = 2 * kMinRoomSide + 1;
  bool vertical_first = room.w > room.h || (room.w == room.h && rng.Bernoulli(0.5));
  for (int attempt = 0; attempt < 2; ++attempt) {
    const bool vertical = attempt == 0 ? vertical_first : !vertical_first;
    const int across = vertical ? room.w : room.h;
    const int span = vertical ? room.h : room.w;
    if (across < min_across) continue;
    // Wall positions whose two ends meet a wall (or the edge), not a door.
    std::vector<int> at;
    for (int k = kMinRoomSide; k <= across - kMinRoomSide - 1; ++k) {
      const bool closed =
          vertical
              ? !grid.Free(room.x0 + k, room.y0 - 1) && !grid.Free(room.x0 + k, room.y0 + room.h)
              : !grid.Free(room.x0 - 1, room.y0 + k) && !grid.Free(room.x0 + room.w, room.y0 + k);
      if (closed) at.push_back(k);
    }
    if (at.empty()) continue;
    const int k = at[rng.UniformInt(static_cast<uint32_t>(at.size()))];
    std::vector<uint8_t> door(span, 0);
    const int doors = span >= kSecondDoorSpan ? 2 : 1;
    for (int placed = 0; placed < doors;) {
      const int d = static_cast<int>(rng.UniformInt(span));
      if (!door[d]) door[d] = 1, ++placed;
    }
    // From one end, chosen at random, so a short wall leans on either side.
    const bool from_start = rng.Bernoulli(0.5);
    std::vector<int> cells;
    const int left = goal - grid.obstacles();
    for (int s = 0; s < span && static_cast<int>(cells.size()) < left; ++s) {
      const int along = from_start ? s : span - 1 - s;
      if (door[along]) continue;
      const int x = vertical ? room.x0 + k : room.x0 + along;
      const int y = vertical ? room.y0 + along : room.y0 + k;
      cells.push_back(y * grid.width() + x);
    }
    if (!grid.TryPlaceCells(cells)) return false;
    if (vertical) {
      rooms->push_back({.x0 = room.x0, .y0 = room.y0, .w = k, .h = room.h});
      rooms->push_back({.x0 = room.x0 + k + 1, .y0 = room.y0, .w = room.w - k - 1, .h = room.h});
    } else {
      rooms->push_back({.x0 = room.x0, .y0 = room.y0, .w = room.w, .h = k});
      rooms->push_back({.x0 = room.x0, .y0 = room.y0 + k + 1, .w = room.w, .h = room.h - k - 1});
    }
    return true;
  }
  return false;
}

// Recursive division, the largest room first, until the goal or no room can be split.
void PlaceWalls(ObstacleGrid& grid, int goal, Rng& rng) {
  std::vector<Rect> rooms{{.x0 = 0, .y0 = 0, .w = grid.width(), .h = grid.height()}};
  while (grid.obstacles() < goal && !rooms.empty()) {
    size_t largest = 0;
    for (size_t i = 1; i < rooms.size(); ++i) {
      if (rooms[i].Area() > rooms[largest].Area()) largest = i;
    }
    const Rect room = rooms[largest];
    rooms.erase(rooms.begin() + largest);
    SplitRoom(grid, room, goal, rng, &rooms);
  }
}

// Steps from `from` to every free cell (-1: an obstacle).
std::vector<int> Distances(const GridMap& map, Cell from) {
  std::vector<int> dist(map.NumCells(), -1);
  std::vector<Cell> queue{from};
  dist[map.Index(from)] = 0;
  for (size_t head = 0; head < queue.size(); ++head) {
    const Cell c = queue[head];
    for (int d = 0; d < 4; ++d) {
      const Cell n{c.x + kDx[d], c.y + kDy[d]};
      if (!map.IsFree(n) || dist[map.Index(n)] >= 0) continue;
      dist[map.Index(n)] = dist[map.Index(c)] + 1;
      queue.push_back(n);
    }
  }
  return dist;
}

// R near a random corner, E among the free cells farthest from R (at least 3/4 of the
// longest path from it), P at least half of it away, then the targets spread out.
void PlaceCells(const MapSpec& spec, GridMap& map, Rng& rng) {
  std::vector<int> free_cells;
  for (int i = 0; i < map.NumCells(); ++i) {
    if (!map.obstacle[i]) free_cells.push_back(i);
  }
  auto pick = [&](const std::vector<int>& from) {
    return map.CellAt(from[rng.UniformInt(static_cast<uint32_t>(from.size()))]);
  };
  const int corner = static_cast<int>(rng.UniformInt(4));
  const Cell corner_cell{(corner & 1) ? map.width - 1 : 0, (corner & 2) ? map.height - 1 : 0};
  const int reach_x = std::max(1, map.width / 3), reach_y = std::max(1, map.height / 3);
  std::vector<int> near;
  for (int i : free_cells) {
    const Cell c = map.CellAt(i);
    if (std::abs(c.x - corner_cell.x) < reach_x && std::abs(c.y - corner_cell.y) < reach_y) {
      near.push_back(i);
    }
  }
  if (near.empty()) {  // the corner is all obstacles: the free cells nearest to it
    int best = map.width + map.height;
    for (int i : free_cells) best = std::min(best, Manhattan(map.CellAt(i), corner_cell));
    for (int i : free_cells) {
      if (Manhattan(map.CellAt(i), corner_cell) == best) near.push_back(i);
    }
  }
  map.robot_start = pick(near);

  const std::vector<int> dist = Distances(map, map.robot_start);
  const int longest = *std::max_element(dist.begin(), dist.end());
  std::vector<int> used{map.Index(map.robot_start)};
  auto unused_at_least = [&](int min_dist) {
    std::vector<int> cells;
    for (int i : free_cells) {
      if (dist[i] >= min_dist && std::find(used.begin(), used.end(), i) == used.end()) {
        cells.push_back(i);
      }
    }
    return cells;
  };
  map.exit = pick(unused_at_least(std::max(1, (3 * longest + 3) / 4)));
  used.push_back(map.Index(map.exit));
  map.patrol_starts = {map.exit};
  if (spec.patrolmen > 0) map.patrol_starts.clear();
  for (int i = 0; i < spec.patrolmen; ++i) {
    std::vector<int> far = unused_at_least(std::max(1, (longest + 1) / 2));
    if (far.empty()) far = unused_at_least(1);
    map.patrol_starts.push_back(pick(far));
    used.push_back(map.Index(map.patrol_starts.back()));
  }

  std::vector<int> unused = unused_at_least(0);
  for (int t = 0; t < spec.targets; ++t) {
    size_t best = 0;
    int best_score = -1;
    for (int k = 0; k < kTargetCandidates; ++k) {
      const size_t j = rng.UniformInt(static_cast<uint32_t>(unused.size()));
      int score = map.width + map.height;
      for (int u : used) score = std::min(score, Manhattan(map.CellAt(unused[j]), map.CellAt(u)));
      if (score > best_score) best = j, best_score = score;
    }
    map.targets.push_back(map.CellAt(unused[best]));
    map.target_letters.push_back(static_cast<char>('a' + t));
    used.push_back(unused[best]);
    unused[best] = unused.back();
    unused.pop_back();
  }
}

}  // namespace

absl::Status ValidateSpec(const MapSpec& spec) {
  auto bad = [](auto... what) { return absl::InvalidArgumentError(absl::StrCat(what...)); };
  for (auto [name, side] : {std::pair{"width", spec.width}, std::pair{"height", spec.height}}) {
    if (side < kMinMapSide || side > kMaxMapSide) {
      return bad(name, "=", side, ": must be ", kMinMapSide, "..", kMaxMapSide);
    }
  }
  const int cells = spec.width * spec.height;
  if (cells > kMaxMapCells) {
    return bad("width*height=", spec.width, "x", spec.height, ": ", cells, " cells, more than the ",
               kMaxMapCells, " a map may have (kMaxMapCells, common/env/map.h)");
  }
  if (!(spec.density >= 0 && spec.density <= kMaxMapDensity)) {  // NaN too
    return bad("density=", ShortestDouble(spec.density), ": must be in [0, ", kMaxMapDensity, "]");
  }
  if (spec.shape != "blocks" && spec.shape != "scatter" && spec.shape != "rooms") {
    return bad("shape=", spec.shape, ": must be blocks, scatter or rooms");
  }
  if (spec.targets < 1 || spec.targets > kMaxMapTargets) {
    return bad("targets=", spec.targets, ": must be 1..", kMaxMapTargets);
  }
  if (spec.patrolmen < 0 || spec.patrolmen > kMaxPatrolmen) {
    return bad("patrolmen=", spec.patrolmen, ": must be 0..", kMaxPatrolmen);
  }
  const int free = cells - ObstacleGoal(spec);
  if (free < NeededFreeCells(spec)) {
    return bad("targets=", spec.targets, ": R, E, ", spec.patrolmen, " P and ", spec.targets,
               " targets need ", NeededFreeCells(spec), " free cells, but a ", spec.width, "x",
               spec.height, " map at density=", ShortestDouble(spec.density), " has ", free,
               " (lower the density or the targets)");
  }
  return absl::OkStatus();
}

absl::StatusOr<GridMap> GenerateMap(const MapSpec& spec) {
  if (absl::Status s = ValidateSpec(spec); !s.ok()) return s;
  Rng rng(spec.seed, kMapGeneratorOwner, Stream::kEnvironment);
  ObstacleGrid grid(spec.width, spec.height);
  const int goal = ObstacleGoal(spec);
  if (spec.shape == "rooms") {
    PlaceWalls(grid, goal, rng);
    PlaceBlocks(grid, goal, rng);  // furniture, where the walls stop short of the density
  } else if (spec.shape == "blocks") {
    PlaceBlocks(grid, goal, rng);
  }
  PlaceSingles(grid, goal, rng);
  CHECK_EQ(grid.obstacles(), goal);

  GridMap map;
  map.width = spec.width;
  map.height = spec.height;
  map.obstacle = grid.obstacle();
  PlaceCells(spec, map, rng);
  // Through the parser, so what is returned is exactly what the text says.
  absl::StatusOr<GridMap> parsed = ParseMap(MapText(map), GeneratedMapFileName(spec));
  if (!parsed.ok()) {
    return absl::InternalError(absl::StrCat(DescribeSpec(spec), ": the generated map does not ",
                                            "parse: ", parsed.status().message()));
  }
  return parsed;
}

std::string MapText(const GridMap& map, absl::string_view header) {
  CHECK_EQ(static_cast<int>(map.obstacle.size()), map.NumCells());
  CHECK_EQ(map.targets.size(), map.target_letters.size());
  std::string out;
  if (!header.empty()) {
    for (absl::string_view line : absl::StrSplit(header, '\n')) {
      absl::StrAppend(&out, line.empty() ? ";" : absl::StrCat("; ", line), "\n");
    }
  }
  std::vector<char> cells(map.NumCells());
  for (int i = 0; i < map.NumCells(); ++i) cells[i] = map.obstacle[i] ? '#' : '.';
  for (int t = 0; t < map.NumTargets(); ++t) {
    cells[map.Index(map.targets[t])] = map.target_letters[t];
  }
  cells[map.Index(map.exit)] = 'E';
  // The one patrolman of a map without a `P` starts at the exit.
  const bool implicit = map.patrol_starts.size() == 1 && map.patrol_starts[0] == map.exit;
  if (!implicit) {
    for (const Cell& p : map.patrol_starts) cells[map.Index(p)] = 'P';
  }
  cells[map.Index(map.robot_start)] = 'R';
  for (int y = 0; y < map.height; ++y) {
    out.append(cells.begin() + y * map.width, cells.begin() + (y + 1) * map.width);
    out.push_back('\n');
  }
  return out;
}

std::string DescribeSpec(const MapSpec& spec) {
  return absl::StrCat("mndq_mapgen --width=", spec.width, " --height=", spec.height,
                      " --density=", ShortestDouble(spec.density), " --shape=", spec.shape,
                      " --targets=", spec.targets, " --patrolmen=", spec.patrolmen,
                      " --seed=", spec.seed);
}

std::string GeneratedMapFileName(const MapSpec& spec) {
  return absl::StrCat("gen_", spec.width, "x", spec.height, "_s", spec.seed, ".txt");
}

}  // namespace mndq
