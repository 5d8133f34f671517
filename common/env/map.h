// The search-and-rescue map (paper §4, DESIGN.md §1): a W×H grid read from a text file, one
// character per cell. `#` obstacle, `.` free, `R` robot start, `E` exit, `P` a patrolman's start
// (one `P` per patrolman, up to kMaxPatrolmen, numbered in reading order; none: one patrolman
// at the exit when the map has targets), `a`–`z` targets. Lines starting with `;` are comments;
// blank lines are skipped. Coordinates: x is the column, y the row (row 0 is the first line).
#ifndef MNDQ_COMMON_ENV_MAP_H_
#define MNDQ_COMMON_ENV_MAP_H_

#include <cstdint>
#include <string>
#include <vector>
#include "absl/strings/string_view.h"

#include "absl/status/statusor.h"

namespace mndq {

struct Cell {
  int x = 0;
  int y = 0;
  friend bool operator==(const Cell&, const Cell&) = default;
};

// Largest map, in cells (256 × 256): a cell index fits 16 bits (the Dyna model's outcomes).
// Nothing the environment precomputes grows faster than the cells times the targets.
inline constexpr int kMaxMapCells = 1 << 16;
// Most patrolmen on one map.
inline constexpr int kMaxPatrolmen = 16;

struct GridMap {
  int width = 0;
  int height = 0;
  std::vector<uint8_t> obstacle;  // width * height, 1 = obstacle
  Cell robot_start;
  Cell exit;
  // The patrolmen's starts, in reading order of their `P`s; the exit alone when the map has
  // targets but no `P`; empty when it has neither (nothing to patrol, so no patrolman).
  std::vector<Cell> patrol_starts;
  std::vector<Cell> targets;         // alphabetical order of their letters
  std::vector<char> target_letters;  // same order
  std::string source;                // file name used in messages

  int NumCells() const { return width * height; }
  int Index(Cell c) const { return c.y * width + c.x; }
  Cell CellAt(int index) const { return {index % width, index / width}; }
  bool InBounds(Cell c) const { return c.x >= 0 && c.y >= 0 && c.x < width && c.y < height; }
  bool IsFree(Cell c) const { return InBounds(c) && !obstacle[Index(c)]; }
  int NumTargets() const { return static_cast<int>(targets.size()); }
  int NumPatrolmen() const { return static_cast<int>(patrol_starts.size()); }
  bool HasPatrolman() const { return !patrol_starts.empty(); }
};

// Parses map text. `source` names the file in errors, which read `source:line:column: what`.
absl::StatusOr<GridMap> ParseMap(absl::string_view text, absl::string_view source);
// Reads and parses a map file.
absl::StatusOr<GridMap> LoadMapFile(const std::string& path);

// Text picture of a world state, one line per row: `#` obstacle, `.` free, letters for the
// targets not yet collected, `E` exit, `R` robot, `P` a patrolman, `X` robot and a patrolman on
// one cell. `patrols`: the patrolmen's cells (ignored on a map without one). `collected` has
// bit i set when target i is collected.
std::string RenderMap(const GridMap& map, Cell robot, const std::vector<Cell>& patrols,
                      uint32_t collected);

// One line of what a map holds, for the tools to print when they load it: "maps/x.txt: 20x20,
// 3 targets (a b c), 1 patrolman, 71 obstacles, R (0,0), E (19,19)".
std::string DescribeMap(const GridMap& map);

}  // namespace mndq

#endif  // MNDQ_COMMON_ENV_MAP_H_
