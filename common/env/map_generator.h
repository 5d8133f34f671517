// Random search-and-rescue maps (the format of common/env/map.h, DESIGN.md §1) for training on
// many layouts instead of the bundled scenes: obstacles of a chosen shape and share, then the
// robot start, the exit, the patrolmen and the targets on free cells: R at random near a random
// corner, E among the cells farthest from R (at least 3/4 of the longest path from it), each P at
// least half of that path from R, the targets spread out (of 12 random free cells, the one
// farthest from everything placed before).
//
// Every generated map is valid: ParseMap accepts its MapText and gives the same map back, and
// its free cells form one 4-connected component, so every target, the exit and the patrolman
// can be reached from the robot start. A 256×256 map at density 0.2 takes 0.1 s (blocks) to
// 1 s (rooms); at 0.6, 7–18 s (the connectivity searches grow with the obstacles). Connectivity
// holds by construction, not by repair: an obstacle (a cell, a block, a wall) is only placed where
// it leaves the free cells connected, so the obstacle share is the one asked for. The map is a
// function of the spec alone: the same MapSpec gives the same map, and MapText the same bytes, on
// every platform (common/util/random.h).
#ifndef MNDQ_COMMON_ENV_MAP_GENERATOR_H_
#define MNDQ_COMMON_ENV_MAP_GENERATOR_H_

#include <cstdint>
#include <string>

#include "absl/status/status.h"
#include "absl/status/statusor.h"
#include "absl/strings/string_view.h"
#include "common/env/map.h"

namespace mndq {

// Each side of a generated map is kMinMapSide..kMaxMapSide cells, and the map at most
// kMaxMapCells cells (common/env/map.h).
inline constexpr int kMinMapSide = 4;
inline constexpr int kMaxMapSide = 256;
inline constexpr double kMaxMapDensity = 0.6;
inline constexpr int kMaxMapTargets = 26;  // the letters a-z

struct MapSpec {
  int width = 20, height = 20;
  // Share of the cells that are obstacles, [0, kMaxMapDensity]: round(density * cells) of them.
  double density = 0.2;
  // "blocks": random rectangles 1..3 cells a side; "scatter": single cells; "rooms": walls
  // across the map with one door (two in a wall of 10 cells or more), the largest room split
  // first until rooms are 2 cells across (recursive division), then blocks in the rooms where
  // the walls alone do not reach the density. Any shape ends with single cells when nothing
  // larger fits.
  std::string shape = "blocks";
  int targets = 3;  // 1..kMaxMapTargets, named a, b, c, ...
  // `P`s to place, 0..kMaxPatrolmen; 0: none, the one patrolman starts at the exit.
  int patrolmen = 1;
  uint64_t seed = 1;
};

// Ok, or InvalidArgument "<field>=<value>: <allowed range>" (the field names are mndq_mapgen's
// flags): a side outside 4..256, more than kMaxMapCells cells, a density outside [0, 0.6], an
// unknown shape, targets outside 1..26, patrolmen outside 0..16, or too few free cells for R, E,
// the Ps and the targets.
absl::Status ValidateSpec(const MapSpec& spec);

// The map of `spec` (ValidateSpec's error when it is not valid). Its `source` is
// GeneratedMapFileName(spec).
absl::StatusOr<GridMap> GenerateMap(const MapSpec& spec);

// The map file text of `map`: one line per row, `P` only where the patrolman does not start at
// the exit. `header`, when not empty, comes first as `;` comment lines (one per line of it).
// ParseMap(MapText(map, h)) gives `map` again.
std::string MapText(const GridMap& map, absl::string_view header = "");

// The mndq_mapgen command that makes the map of `spec`, for MapText's header:
// "mndq_mapgen --width=20 --height=20 --density=0.2 --shape=blocks --targets=3
// --patrolmen=1 --seed=1".
std::string DescribeSpec(const MapSpec& spec);

// "gen_<width>x<height>_s<seed>.txt", the name mndq_mapgen --count gives the map's file.
std::string GeneratedMapFileName(const MapSpec& spec);

}  // namespace mndq

#endif  // MNDQ_COMMON_ENV_MAP_GENERATOR_H_
