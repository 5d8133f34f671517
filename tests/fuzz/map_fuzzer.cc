// libFuzzer target: the map parser (common/env/map.h) on any bytes. A map it accepts must hold
// what the rest of the program relies on: size within kMaxMapCells, robot, exit, patrolman
// and targets on free cells inside the grid, and a terrain (the patrolmen's distance fields)
// that can be built from it.
#include <cstddef>
#include <cstdint>

#include "absl/strings/string_view.h"
#include "common/env/grid_world.h"
#include "common/env/map.h"
#include "common/env/params.h"
#include "glog/logging.h"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  const absl::string_view text(reinterpret_cast<const char*>(data), size);
  absl::StatusOr<mndq::GridMap> map = mndq::ParseMap(text, "fuzz.txt");
  if (!map.ok()) return 0;
  CHECK_GT(map->width, 0);
  CHECK_GT(map->height, 0);
  CHECK_LE(map->NumCells(), mndq::kMaxMapCells);
  CHECK_EQ(map->obstacle.size(), static_cast<size_t>(map->NumCells()));
  CHECK(map->IsFree(map->robot_start));
  CHECK(map->IsFree(map->exit));
  CHECK_LE(map->NumPatrolmen(), mndq::kMaxPatrolmen);
  for (const mndq::Cell& p : map->patrol_starts) CHECK(map->IsFree(p));
  CHECK_EQ(map->targets.size(), map->target_letters.size());
  for (const mndq::Cell& t : map->targets) CHECK(map->IsFree(t));
  const mndq::Params params = mndq::ResolveParams(mndq::Params{}, *map);
  mndq::MakeTerrain(*map, params);
  mndq::RenderMap(*map, map->robot_start, map->patrol_starts, 0);
  mndq::DescribeMap(*map);
  return 0;
}
