// The search-and-rescue map (paper §4, DESIGN.md §1): a W×H grid read from a text file, one
// character per cell. `#` obstacle, `.` free, `R` robot start, `E` exit, `P` patrolman start
// (optional: default the exit), `a`–`z` targets. Lines starting with `;` are comments; blank
// lines are skipped. Coordinates: x is the column, y the row (row 0 is the first map line).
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

// Largest map, in cells: the patrolman's all-pairs shortest paths are precomputed.
inline constexpr int kMaxMapCells = 4096;

struct GridMap {
  int width = 0;
  int height = 0;
  std::vector<uint8_t> obstacle;  // width * height, 1 = obstacle
  Cell robot_start;
  Cell exit;
  Cell patrol_start;
  // False when the map has no targets and no `P`: nothing to patrol, so no patrolman.
  bool has_patrolman = true;
  std::vector<Cell> targets;         // alphabetical order of their letters
  std::vector<char> target_letters;  // same order
  std::string source;                // file name used in messages

  int NumCells() const { return width * height; }
  int Index(Cell c) const { return c.y * width + c.x; }
  Cell CellAt(int index) const { return {index % width, index / width}; }
  bool InBounds(Cell c) const { return c.x >= 0 && c.y >= 0 && c.x < width && c.y < height; }
  bool IsFree(Cell c) const { return InBounds(c) && !obstacle[Index(c)]; }
  int NumTargets() const { return static_cast<int>(targets.size()); }
};

// Parses map text. `source` names the file in errors, which read `source:line:column: what`.
absl::StatusOr<GridMap> ParseMap(absl::string_view text, absl::string_view source);
// Reads and parses a map file.
absl::StatusOr<GridMap> LoadMapFile(const std::string& path);

// Text picture of a world state, one line per row: `#` obstacle, `.` free, letters for the
// targets not yet collected, `E` exit, `R` robot, `P` patrolman, `X` robot and patrolman on one
// cell. `collected` has bit i set when target i is collected.
std::string RenderMap(const GridMap& map, Cell robot, Cell patrol, uint32_t collected);

}  // namespace mndq

#endif  // MNDQ_COMMON_ENV_MAP_H_
