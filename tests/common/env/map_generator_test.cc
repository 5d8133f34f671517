// The map generator (common/env/map_generator.h): for many seeds of every shape, size and
// density, ParseMap accepts the text and gives the same map, the counts are the spec's, every
// free cell is reachable, the special cells are distinct and the exit far from the robot; the
// same spec gives the same bytes (a golden pins them); bad specs are refused naming the field.
#include "common/env/map_generator.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <set>
#include <string>
#include <tuple>
#include <vector>

#include "absl/status/status.h"
#include "absl/strings/str_cat.h"
#include "gmock/gmock.h"
#include "gtest/gtest.h"

namespace mndq {
namespace {

using ::testing::HasSubstr;
using ::testing::StartsWith;

constexpr int kSeeds = 25;

void ExpectSameMap(const GridMap& a, const GridMap& b) {
  EXPECT_EQ(a.width, b.width);
  EXPECT_EQ(a.height, b.height);
  EXPECT_EQ(a.obstacle, b.obstacle);
  EXPECT_EQ(a.robot_start, b.robot_start);
  EXPECT_EQ(a.exit, b.exit);
  EXPECT_EQ(a.patrol_starts, b.patrol_starts);
  EXPECT_EQ(a.HasPatrolman(), b.HasPatrolman());
  EXPECT_EQ(a.targets, b.targets);
  EXPECT_EQ(a.target_letters, b.target_letters);
}

// Steps from `from` to every cell, -1 where it cannot be reached.
std::vector<int> Distances(const GridMap& map, Cell from) {
  std::vector<int> dist(map.NumCells(), -1);
  std::vector<Cell> queue{from};
  dist[map.Index(from)] = 0;
  for (size_t head = 0; head < queue.size(); ++head) {
    const Cell c = queue[head];
    for (Cell n :
         {Cell{c.x + 1, c.y}, Cell{c.x - 1, c.y}, Cell{c.x, c.y + 1}, Cell{c.x, c.y - 1}}) {
      if (map.IsFree(n) && dist[map.Index(n)] < 0) {
        dist[map.Index(n)] = dist[map.Index(c)] + 1;
        queue.push_back(n);
      }
    }
  }
  return dist;
}

int CountObstacles(const GridMap& map) {
  return static_cast<int>(std::count(map.obstacle.begin(), map.obstacle.end(), 1));
}

// Every property the header promises, for one spec.
void ExpectValid(const MapSpec& spec) {
  SCOPED_TRACE(DescribeSpec(spec));
  absl::StatusOr<GridMap> map = GenerateMap(spec);
  ASSERT_TRUE(map.ok()) << map.status();
  EXPECT_EQ(map->source, GeneratedMapFileName(spec));

  const std::string text = MapText(*map, DescribeSpec(spec));
  absl::StatusOr<GridMap> parsed = ParseMap(text, "round_trip.txt");
  ASSERT_TRUE(parsed.ok()) << parsed.status() << "\n" << text;
  ExpectSameMap(*parsed, *map);

  EXPECT_EQ(map->width, spec.width);
  EXPECT_EQ(map->height, spec.height);
  EXPECT_EQ(CountObstacles(*map), std::lround(spec.density * spec.width * spec.height));
  ASSERT_EQ(map->NumTargets(), spec.targets);
  for (int t = 0; t < spec.targets; ++t) EXPECT_EQ(map->target_letters[t], 'a' + t);
  EXPECT_TRUE(map->HasPatrolman());
  ASSERT_EQ(map->NumPatrolmen(), std::max(1, spec.patrolmen));
  EXPECT_EQ(map->patrol_starts[0] != map->exit, spec.patrolmen > 0);
  EXPECT_EQ(std::count(text.begin(), text.end(), 'P'), spec.patrolmen);

  // Distinct cells.
  std::set<int> used{map->Index(map->robot_start), map->Index(map->exit)};
  if (spec.patrolmen > 0) {
    for (Cell p : map->patrol_starts) used.insert(map->Index(p));
  }
  for (Cell t : map->targets) used.insert(map->Index(t));
  EXPECT_EQ(static_cast<int>(used.size()), 2 + spec.patrolmen + spec.targets);

  // One component: every free cell is reachable from R, not only the ones in use.
  const std::vector<int> dist = Distances(*map, map->robot_start);
  for (int i = 0; i < map->NumCells(); ++i) {
    EXPECT_EQ(dist[i] >= 0, !map->obstacle[i]) << "cell " << i << "\n" << text;
  }
  // E is among the cells farthest from R: at least 3/4 of the longest path from it.
  const int longest = *std::max_element(dist.begin(), dist.end());
  EXPECT_GE(4 * dist[map->Index(map->exit)], 3 * longest) << text;

  // Same spec, same bytes.
  absl::StatusOr<GridMap> again = GenerateMap(spec);
  ASSERT_TRUE(again.ok());
  EXPECT_EQ(MapText(*again, DescribeSpec(spec)), text);
}

// (shape, width, height, density)
class GenerateMapTest : public testing::TestWithParam<std::tuple<std::string, int, int, double>> {};

TEST_P(GenerateMapTest, ValidForManySeeds) {
  const auto& [shape, width, height, density] = GetParam();
  for (uint64_t seed = 1; seed <= kSeeds; ++seed) {
    for (int patrolmen : {1, 0, 3}) {
      // 1..5 targets, as many as the free cells leave room for on the smallest maps.
      const int cells = width * height;
      const int free = cells - static_cast<int>(std::lround(density * cells));
      const int targets = std::min(1 + static_cast<int>(seed % 5), free - 2 - patrolmen);
      if (targets < 1) continue;
      ExpectValid({.width = width,
                   .height = height,
                   .density = density,
                   .shape = shape,
                   .targets = targets,
                   .patrolmen = patrolmen,
                   .seed = seed});
    }
  }
}

INSTANTIATE_TEST_SUITE_P(ShapesSizesDensities, GenerateMapTest,
                         testing::Combine(testing::Values("blocks", "scatter", "rooms"),
                                          testing::Values(4, 13, 20), testing::Values(4, 10, 20),
                                          testing::Values(0.0, 0.2, 0.45, 0.6)),
                         [](const auto& info) {
                           return absl::StrCat(
                               std::get<0>(info.param), "_", std::get<1>(info.param), "x",
                               std::get<2>(info.param), "_d",
                               static_cast<int>(std::lround(100 * std::get<3>(info.param))));
                         });

TEST(GenerateMapTest, MapsAtTheHighestDensity) {
  for (const char* shape : {"blocks", "scatter", "rooms"}) {
    for (uint64_t seed = 1; seed <= 3; ++seed) {
      // 64 a side: at this density a 256x256 map takes 7-18 s (the connectivity searches);
      // LargestMapsWithSeveralPatrolmen makes those at 0.2.
      ExpectValid({.width = 64,
                   .height = 64,
                   .density = kMaxMapDensity,
                   .shape = shape,
                   .targets = kMaxMapTargets,
                   .seed = seed});
    }
  }
}

TEST(GenerateMapTest, AsManyTargetsAsTheFreeCellsAllow) {
  // 4x4 at 0.6: 10 obstacles, 6 free cells for R, E, P and 3 targets (4 without P).
  ExpectValid({.width = 4, .height = 4, .density = 0.6, .shape = "scatter", .targets = 3});
  ExpectValid({.width = 4, .height = 4, .density = 0.6, .targets = 4, .patrolmen = 0});
  ExpectValid({.width = 64, .height = 4, .density = 0.6, .shape = "rooms", .targets = 26});
}

// The bytes of one map, so a change of the generator (or of the platform's arithmetic) shows.
TEST(GenerateMapTest, Golden) {
  const MapSpec spec{.width = 12, .height = 8, .density = 0.25, .shape = "rooms", .seed = 3};
  absl::StatusOr<GridMap> map = GenerateMap(spec);
  ASSERT_TRUE(map.ok()) << map.status();
  EXPECT_EQ(MapText(*map, DescribeSpec(spec)),
            "; mndq_mapgen --width=12 --height=8 --density=0.25 --shape=rooms --targets=3 "
            "--patrolmen=1 --seed=3\n"
            "..#.a#..#...\n"
            "..#..#..#...\n"
            "..#.......b.\n"
            "c....#..#...\n"
            ".#########.#\n"
            ".....#..#...\n"
            ".....#......\n"
            "...R.#..#P.E\n");
}

TEST(GenerateMapTest, SeedsGiveDifferentMaps) {
  std::set<std::string> texts;
  for (const char* shape : {"blocks", "scatter", "rooms"}) {
    for (uint64_t seed = 1; seed <= 20; ++seed) {
      absl::StatusOr<GridMap> map = GenerateMap({.shape = shape, .seed = seed});
      ASSERT_TRUE(map.ok()) << map.status();
      texts.insert(MapText(*map));
    }
  }
  EXPECT_EQ(texts.size(), 60u);
}

// Longest straight run of obstacles in a row or a column.
int LongestObstacleRun(const GridMap& map) {
  int longest = 0;
  for (bool rows : {true, false}) {
    const int lines = rows ? map.height : map.width, along = rows ? map.width : map.height;
    for (int l = 0; l < lines; ++l) {
      int run = 0;
      for (int a = 0; a < along; ++a) {
        const Cell c = rows ? Cell{a, l} : Cell{l, a};
        run = map.obstacle[map.Index(c)] ? run + 1 : 0;
        longest = std::max(longest, run);
      }
    }
  }
  return longest;
}

TEST(GenerateMapTest, ShapesLookAsNamed) {
  for (uint64_t seed = 1; seed <= 10; ++seed) {
    SCOPED_TRACE(seed);
    // Rooms: walls across the map (a 20x20 room first splits with a wall of 18 or 19 cells).
    absl::StatusOr<GridMap> rooms = GenerateMap({.shape = "rooms", .seed = seed});
    ASSERT_TRUE(rooms.ok());
    EXPECT_GE(LongestObstacleRun(*rooms), 8) << MapText(*rooms);
    // Blocks: rectangles, so more obstacles touch another one than single cells at random do.
    auto touching = [](const GridMap& map) {
      int n = 0;
      for (int i = 0; i < map.NumCells(); ++i) {
        const Cell c = map.CellAt(i);
        if (!map.obstacle[i]) continue;
        for (Cell d : {Cell{c.x + 1, c.y}, Cell{c.x, c.y + 1}}) {
          if (map.InBounds(d) && map.obstacle[map.Index(d)]) ++n;
        }
      }
      return n;
    };
    absl::StatusOr<GridMap> blocks = GenerateMap({.shape = "blocks", .seed = seed});
    absl::StatusOr<GridMap> scatter = GenerateMap({.shape = "scatter", .seed = seed});
    ASSERT_TRUE(blocks.ok() && scatter.ok());
    EXPECT_GT(touching(*blocks), 2 * touching(*scatter));
  }
}

TEST(GenerateMapTest, TargetsAreSpreadOut) {
  // Mean over 50 seeds of the smallest Manhattan distance between two of 3 targets on 20x20 at
  // 0.2: 11.4 with best-candidate sampling; 3 uniformly random free cells of the same maps give
  // 7.7 (2000 draws). The bound sits between, nearer the measured value.
  double sum = 0;
  constexpr int kMaps = 50;
  for (uint64_t seed = 1; seed <= kMaps; ++seed) {
    absl::StatusOr<GridMap> map = GenerateMap({.seed = seed});
    ASSERT_TRUE(map.ok());
    int closest = std::numeric_limits<int>::max();
    for (int i = 0; i < 3; ++i) {
      for (int j = i + 1; j < 3; ++j) {
        const Cell a = map->targets[i], b = map->targets[j];
        closest = std::min(closest, std::abs(a.x - b.x) + std::abs(a.y - b.y));
      }
    }
    sum += closest;
  }
  EXPECT_GE(sum / kMaps, 10.0);
}

// The message of a spec that must be refused with InvalidArgument.
std::string SpecError(const MapSpec& spec) {
  const absl::Status s = ValidateSpec(spec);
  EXPECT_EQ(s.code(), absl::StatusCode::kInvalidArgument) << DescribeSpec(spec);
  absl::StatusOr<GridMap> map = GenerateMap(spec);
  EXPECT_EQ(map.status(), s) << "GenerateMap refuses what ValidateSpec does";
  return std::string(s.message());
}

TEST(ValidateSpecTest, DefaultsAreValid) { EXPECT_TRUE(ValidateSpec(MapSpec{}).ok()); }

TEST(ValidateSpecTest, BadFieldsAreNamedWithTheirRange) {
  EXPECT_EQ(SpecError({.width = 3}), "width=3: must be 4..256");
  EXPECT_EQ(SpecError({.width = 257}), "width=257: must be 4..256");
  EXPECT_EQ(SpecError({.height = 0}), "height=0: must be 4..256");
  EXPECT_EQ(SpecError({.density = -0.1}), "density=-0.1: must be in [0, 0.6]");
  EXPECT_EQ(SpecError({.density = 0.61}), "density=0.61: must be in [0, 0.6]");
  EXPECT_THAT(SpecError({.density = std::nan("")}), StartsWith("density=nan: must be in"));
  EXPECT_EQ(SpecError({.shape = "maze"}), "shape=maze: must be blocks, scatter or rooms");
  EXPECT_EQ(SpecError({.targets = 0}), "targets=0: must be 1..26");
  EXPECT_EQ(SpecError({.targets = 27}), "targets=27: must be 1..26");
  EXPECT_EQ(SpecError({.width = 4, .height = 4, .density = 0.6, .targets = 4}),
            "targets=4: R, E, 1 P and 4 targets need 7 free cells, but a 4x4 map at density=0.6 "
            "has 6 (lower the density or the targets)");
}

TEST(ValidateSpecTest, TheCellLimitIsTheMapFormatsOne) {
  // Every size the side limits allow fits kMaxMapCells today; ValidateSpec checks the product
  // against it as well, so a side limit raised past it is caught there.
  EXPECT_LE(kMaxMapSide * kMaxMapSide, kMaxMapCells);
  EXPECT_TRUE(ValidateSpec({.width = kMaxMapSide, .height = kMaxMapSide}).ok());
}

TEST(ValidateSpecTest, PatrolmenWithinTheMapFormatsLimit) {
  EXPECT_EQ(SpecError({.patrolmen = -1}), "patrolmen=-1: must be 0..16");
  EXPECT_EQ(SpecError({.patrolmen = kMaxPatrolmen + 1}), "patrolmen=17: must be 0..16");
  EXPECT_TRUE(ValidateSpec({.patrolmen = kMaxPatrolmen}).ok());
}

// The largest maps: valid, several patrolmen on distinct cells, and quick to make.
TEST(GenerateMapTest, LargestMapsWithSeveralPatrolmen) {
  for (const char* shape : {"blocks", "rooms", "scatter"}) {
    ExpectValid({.width = 256,
                 .height = 256,
                 .density = 0.2,
                 .shape = shape,
                 .targets = 12,
                 .patrolmen = 4,
                 .seed = 5});
  }
}

TEST(MapTextTest, RoundTripsTheBundledMapsWithAHeader) {
  for (const char* name : {"scene1_10x10.txt", "scene2_20x20.txt", "dyna_maze.txt"}) {
    absl::StatusOr<GridMap> map = LoadMapFile(absl::StrCat(MNDQ_SOURCE_DIR "/deploy/maps/", name));
    ASSERT_TRUE(map.ok()) << map.status();
    const std::string text = MapText(*map, "first line\n\nthird line");
    EXPECT_THAT(text, StartsWith("; first line\n;\n; third line\n"));
    absl::StatusOr<GridMap> parsed = ParseMap(text, name);
    ASSERT_TRUE(parsed.ok()) << parsed.status();
    ExpectSameMap(*parsed, *map);
  }
}

TEST(MapTextTest, WritesPOnlyWhereThePatrolmanIsNotAtTheExit) {
  absl::StatusOr<GridMap> with_p = ParseMap("R..\n.#P\na.E\n", "p.txt");
  absl::StatusOr<GridMap> without_p = ParseMap("R..\n.#.\na.E\n", "no_p.txt");
  ASSERT_TRUE(with_p.ok() && without_p.ok());
  EXPECT_EQ(MapText(*with_p), "R..\n.#P\na.E\n");
  EXPECT_EQ(MapText(*without_p), "R..\n.#.\na.E\n");
}

}  // namespace
}  // namespace mndq
