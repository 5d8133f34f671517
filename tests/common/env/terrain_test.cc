// Terrain: distance fields, the bounded search of a tracking patrolman, and line of sight.
#include "common/env/terrain.h"

#include <cstdlib>
#include <string>
#include <vector>

#include "absl/status/statusor.h"
#include "common/env/distance_field.h"
#include "common/env/map_generator.h"
#include "common/env/path_search.h"
#include "gtest/gtest.h"

namespace mndq {
namespace {

constexpr int kNoPath = -1;

GridMap Parse(const std::string& text) {
  absl::StatusOr<GridMap> map = ParseMap(text, "terrain_test");
  if (!map.ok()) {
    ADD_FAILURE() << map.status();
    return GridMap{};
  }
  return *map;
}

GridMap Load(const std::string& name) {
  absl::StatusOr<GridMap> map = LoadMapFile(std::string(MNDQ_SOURCE_DIR "/deploy/maps/") + name);
  EXPECT_TRUE(map.ok()) << map.status();
  return map.ok() ? *map : GridMap{};
}

// A 5x3 map with a wall across the middle row: the way from top to bottom goes around it.
//   (0,0) . . . . (4,0)
//         . # # # .
//   (0,2) . . . . (4,2)
constexpr char kWallMap[] =
    "R....\n"
    ".###.\n"
    "....E\n";

TEST(PathSearchTest, DistanceAroundAWall) {
  const GridMap map = Parse(kWallMap);
  PathSearch t(map, 1000);
  auto at = [&](int x, int y) { return map.Index({x, y}); };
  EXPECT_EQ(t.Distance(at(0, 0), at(0, 0)), 0);
  EXPECT_EQ(t.Distance(at(0, 0), at(4, 0)), 4);
  EXPECT_EQ(t.Distance(at(0, 0), at(0, 2)), 2);
  // Straight down is 2 cells, but the wall makes it 6 either way round.
  EXPECT_EQ(t.Distance(at(2, 0), at(2, 2)), 6);
  EXPECT_EQ(t.Distance(at(2, 2), at(2, 0)), 6);
  EXPECT_EQ(t.Distance(at(1, 0), at(3, 2)), 6);
  EXPECT_EQ(t.Distance(at(0, 0), at(4, 2)), 6);
}

TEST(PathSearchTest, UnreachableCellsAndObstacles) {
  // Column 4 is free but cut off from the rest by the wall in column 3.
  const GridMap map = Parse(
      "R..#.\n"
      "...#.\n"
      "..E#.\n");
  PathSearch t(map, 1000);
  auto at = [&](int x, int y) { return map.Index({x, y}); };
  EXPECT_EQ(t.Distance(at(0, 0), at(4, 0)), kNoPath);
  EXPECT_EQ(t.Distance(at(4, 2), at(0, 0)), kNoPath);
  EXPECT_EQ(t.Distance(at(4, 0), at(4, 2)), 2) << "the cut-off region is connected in itself";
  EXPECT_EQ(t.Distance(at(0, 0), at(3, 0)), kNoPath) << "obstacle as goal";
  EXPECT_EQ(t.Distance(at(3, 1), at(0, 0)), kNoPath) << "obstacle as start";
  // No step toward an unreachable cell.
  EXPECT_EQ(t.StepToward(at(0, 0), at(4, 0)), at(0, 0));
  EXPECT_EQ(t.StepToward(at(2, 1), at(3, 1)), at(2, 1));
}

TEST(PathSearchTest, StepTowardAroundAWallBreaksEastWestTieTowardEast) {
  const GridMap map = Parse(kWallMap);
  PathSearch t(map, 1000);
  auto at = [&](int x, int y) { return map.Index({x, y}); };
  // From (2,0) to (2,2): west and east round the wall are both 6 long; E comes before W.
  EXPECT_EQ(t.StepToward(at(2, 0), at(2, 2)), at(3, 0));
  // The whole path, round the east end of the wall.
  int c = at(2, 0);
  const int expected[] = {at(3, 0), at(4, 0), at(4, 1), at(4, 2), at(3, 2), at(2, 2)};
  for (int want : expected) {
    c = t.StepToward(c, at(2, 2));
    EXPECT_EQ(c, want);
  }
  EXPECT_EQ(t.StepToward(at(2, 2), at(2, 2)), at(2, 2)) << "already there";
}

TEST(PathSearchTest, StepTowardTieOrderIsNorthSouthEastWest) {
  const GridMap open = Parse(
      "R..\n"
      "...\n"
      "..E\n");
  PathSearch t(open, 1000);
  auto at = [&](int x, int y) { return open.Index({x, y}); };
  const int centre = at(1, 1);
  // Each corner is reached by two first steps; the earlier one in N, S, E, W wins.
  EXPECT_EQ(t.StepToward(centre, at(0, 0)), at(1, 0));  // N before W
  EXPECT_EQ(t.StepToward(centre, at(2, 0)), at(1, 0));  // N before E
  EXPECT_EQ(t.StepToward(centre, at(0, 2)), at(1, 2));  // S before W
  EXPECT_EQ(t.StepToward(centre, at(2, 2)), at(1, 2));  // S before E
  // Only one way: straight.
  EXPECT_EQ(t.StepToward(centre, at(0, 1)), at(0, 1));
  EXPECT_EQ(t.StepToward(centre, at(2, 1)), at(2, 1));

  // N before S: around a pillar in the centre.
  const GridMap pillar = Parse(
      "R..\n"
      ".#.\n"
      "..E\n");
  PathSearch tp(pillar, 1000);
  EXPECT_EQ(tp.StepToward(pillar.Index({0, 1}), pillar.Index({2, 1})), pillar.Index({0, 0}));
  EXPECT_EQ(tp.StepToward(pillar.Index({1, 0}), pillar.Index({1, 2})), pillar.Index({2, 0}));
}

TEST(PathSearchTest, StepTowardFollowsAShortestPathEverywhere) {
  const GridMap map = Load("scene2_20x20.txt");
  ASSERT_GT(map.NumCells(), 0);
  PathSearch t(map, 1000);
  const int w = map.width;
  for (int from = 0; from < map.NumCells(); ++from) {
    for (int to = 0; to < map.NumCells(); ++to) {
      const int d = t.Distance(from, to);
      const int step = t.StepToward(from, to);
      if (d <= 0) {
        ASSERT_EQ(step, from) << from << " -> " << to;
        continue;
      }
      ASSERT_FALSE(map.obstacle[step]);
      ASSERT_EQ(std::abs(step % w - from % w) + std::abs(step / w - from / w), 1)
          << from << " -> " << to << " stepped to " << step;
      ASSERT_EQ(t.Distance(step, to), d - 1) << from << " -> " << to;
      // The first of N, S, E, W that is on a shortest path.
      const Cell c = map.CellAt(from);
      const Cell order[4] = {{c.x, c.y - 1}, {c.x, c.y + 1}, {c.x + 1, c.y}, {c.x - 1, c.y}};
      for (const Cell& n : order) {
        if (map.IsFree(n) && t.Distance(map.Index(n), to) == d - 1) {
          ASSERT_EQ(step, map.Index(n)) << from << " -> " << to;
          break;
        }
      }
    }
  }
}

// The obstacle-free-rectangle shortcut gives the search's step for every pair of cells
// (obstacles, walls, cut-off regions, the limit) on the bundled maps and generated ones.
TEST(PathSearchTest, TheRectangleShortcutStepsAsTheSearchDoes) {
  std::vector<GridMap> maps = {Load("scene2_10x10.txt"), Load("scene2_20x20.txt"), Parse(kWallMap)};
  for (uint64_t seed : {1, 2, 3}) {
    MapSpec spec;
    spec.width = 24;
    spec.height = 18;
    spec.density = 0.1 * static_cast<double>(seed);
    spec.shape = seed == 3 ? "rooms" : "blocks";
    spec.targets = 3;
    spec.seed = seed;
    absl::StatusOr<GridMap> m = GenerateMap(spec);
    ASSERT_TRUE(m.ok()) << m.status();
    maps.push_back(*m);
  }
  for (const GridMap& map : maps) {
    const ObstacleSums sums(map);
    for (int limit : {3, 8, 1000}) {
      PathSearch plain(map, limit), fast(map, limit, &sums);
      int shortcuts = 0;
      for (int from = 0; from < map.NumCells(); ++from) {
        for (int to = 0; to < map.NumCells(); ++to) {
          const int want = plain.StepToward(from, to);
          ASSERT_EQ(fast.StepToward(from, to), want)
              << map.source << " limit " << limit << ": " << from << " -> " << to;
          const Cell f = map.CellAt(from), t = map.CellAt(to);
          shortcuts += sums.Count(f, t) == 0;
        }
      }
      EXPECT_GT(shortcuts, 0) << map.source;
      // Queried `to` by `to`, a search answers most queries from the labels of the one before
      // (PathSearch's reuse): still the same steps.
      PathSearch reusing(map, limit, &sums);
      for (int to = 0; to < map.NumCells(); ++to) {
        for (int from = map.NumCells() - 1; from >= 0; --from) {
          ASSERT_EQ(reusing.StepToward(from, to), plain.StepToward(from, to))
              << map.source << " limit " << limit << ": " << from << " -> " << to;
        }
      }
    }
  }
}

TEST(PathSearchTest, DistanceIsSymmetricAndObeysTheTriangleInequality) {
  const GridMap map = Load("scene2_10x10.txt");
  ASSERT_GT(map.NumCells(), 0);
  PathSearch t(map, 1000);
  const int n = map.NumCells();
  for (int a = 0; a < n; ++a) {
    for (int b = 0; b < n; ++b) {
      ASSERT_EQ(t.Distance(a, b), t.Distance(b, a));
      if (map.obstacle[a] || map.obstacle[b]) {
        ASSERT_EQ(t.Distance(a, b), kNoPath);
        continue;
      }
      const Cell ca = map.CellAt(a), cb = map.CellAt(b);
      ASSERT_GE(t.Distance(a, b), std::abs(ca.x - cb.x) + std::abs(ca.y - cb.y));
    }
  }
}

// The bounded search gives a full search's answers within its limit, and nothing past it.
TEST(PathSearchTest, WithinTheLimitItAgreesWithAFullSearch) {
  const GridMap map = Load("scene2_20x20.txt");
  ASSERT_GT(map.NumCells(), 0);
  for (int limit : {1, 3, 8}) {
    PathSearch bounded(map, limit);
    PathSearch full(map, 1000);
    for (int from = 0; from < map.NumCells(); ++from) {
      for (int to = 0; to < map.NumCells(); ++to) {
        const int d = full.Distance(from, to);
        const int step = full.StepToward(from, to);
        if (d >= 0 && d <= limit) {
          ASSERT_EQ(bounded.Distance(from, to), d) << from << " -> " << to;
          ASSERT_EQ(bounded.StepToward(from, to), step) << from << " -> " << to;
        } else {
          ASSERT_EQ(bounded.Distance(from, to), kNoPath) << from << " -> " << to;
          ASSERT_EQ(bounded.StepToward(from, to), from) << "past the limit: stays";
        }
      }
    }
  }
}

// A distance field is a full search from its sources: the terrain's per-target fields and the
// field of the patrolmen's starts.
TEST(DistanceFieldTest, TerrainFieldsAgreeWithAFullSearch) {
  for (const char* name : {"scene2_20x20.txt", "gen_64x64_t8_p2.txt"}) {
    const GridMap map = Load(name);
    ASSERT_GT(map.NumCells(), 0);
    const Terrain terrain(map, 5);
    PathSearch full(map, 1000);
    for (int t = 0; t < map.NumTargets(); ++t) {
      const int target = map.Index(map.targets[t]);
      for (int c = 0; c < map.NumCells(); c += 7) {
        const int d = full.Distance(c, target);
        ASSERT_EQ(terrain.TargetDistance(t, c), d < 0 ? Terrain::kUnreachable : d) << name;
        ASSERT_EQ(terrain.StepTowardTarget(c, t), full.StepToward(c, target)) << name;
      }
    }
    for (int c = 0; c < map.NumCells(); c += 7) {
      int nearest = Terrain::kUnreachable;
      for (const Cell& p : map.patrol_starts) {
        const int d = full.Distance(c, map.Index(p));
        if (d >= 0 && d < nearest) nearest = d;
      }
      ASSERT_EQ(terrain.StartDistance(c), nearest) << name << " cell " << c;
    }
  }
}

TEST(DistanceFieldTest, SeveralSourcesAndObstacles) {
  const GridMap map = Parse(kWallMap);
  const DistanceField field(map, {map.Index({0, 0}), map.Index({4, 2}), map.Index({1, 1})});
  EXPECT_EQ(field.at(map.Index({0, 0})), 0);
  EXPECT_EQ(field.at(map.Index({4, 2})), 0);
  EXPECT_EQ(field.at(map.Index({1, 1})), DistanceField::kUnreachable) << "an obstacle source";
  EXPECT_EQ(field.at(map.Index({2, 0})), 2);
  EXPECT_EQ(field.at(map.Index({2, 2})), 2);
  EXPECT_EQ(field.StepToward(map.Index({2, 2})), map.Index({3, 2})) << "E before W at a tie";
}

TEST(TerrainTest, LineOfSightIsSymmetric) {
  for (const char* name : {"scene2_10x10.txt", "scene2_20x20.txt"}) {
    const GridMap map = Load(name);
    ASSERT_GT(map.NumCells(), 0);
    const Terrain t(map, 6);
    int clear = 0, blocked_in_range = 0;
    for (int a = 0; a < map.NumCells(); ++a) {
      for (int b = 0; b < map.NumCells(); ++b) {
        ASSERT_EQ(t.LineOfSight(a, b), t.LineOfSight(b, a)) << name << ": " << a << ", " << b;
        const Cell ca = map.CellAt(a), cb = map.CellAt(b);
        const bool in_range = std::abs(ca.x - cb.x) <= 6 && std::abs(ca.y - cb.y) <= 6;
        if (t.LineOfSight(a, b)) {
          ++clear;
          ASSERT_TRUE(in_range);
          ASSERT_TRUE(map.IsFree(ca) && map.IsFree(cb)) << "sight to or from an obstacle";
        } else if (in_range && map.IsFree(ca) && map.IsFree(cb)) {
          ++blocked_in_range;
        }
      }
    }
    // The obstacles do block some lines, and most lines are clear.
    EXPECT_GT(blocked_in_range, 0) << name;
    EXPECT_GT(clear, blocked_in_range) << name;
  }
}

TEST(TerrainTest, LineOfSightBlockedByAWall) {
  const GridMap map = Parse(
      "R....\n"
      "..#..\n"
      "....E\n");
  const Terrain t(map, 4);
  auto at = [&](int x, int y) { return map.Index({x, y}); };
  EXPECT_FALSE(t.LineOfSight(at(0, 1), at(4, 1))) << "straight through the wall";
  EXPECT_FALSE(t.LineOfSight(at(4, 1), at(0, 1)));
  EXPECT_FALSE(t.LineOfSight(at(2, 0), at(2, 2)));
  EXPECT_TRUE(t.LineOfSight(at(0, 0), at(4, 0))) << "along the top row";
  EXPECT_TRUE(t.LineOfSight(at(0, 1), at(1, 1)));
  EXPECT_TRUE(t.LineOfSight(at(1, 1), at(1, 1)));
  EXPECT_FALSE(t.LineOfSight(at(1, 1), at(2, 1))) << "the wall cell itself";
  EXPECT_FALSE(t.LineOfSight(at(2, 1), at(2, 1)));
}

TEST(TerrainTest, LineOfSightClearInOpenSpaceWithinTheRadius) {
  const GridMap map = Load("scene1_10x10.txt");  // no obstacles
  ASSERT_GT(map.NumCells(), 0);
  const int radius = 3;
  const Terrain t(map, radius);
  EXPECT_EQ(t.sight_radius(), radius);
  for (int a = 0; a < map.NumCells(); ++a) {
    for (int b = 0; b < map.NumCells(); ++b) {
      const Cell ca = map.CellAt(a), cb = map.CellAt(b);
      const bool in_range = std::abs(ca.x - cb.x) <= radius && std::abs(ca.y - cb.y) <= radius;
      ASSERT_EQ(t.LineOfSight(a, b), in_range) << a << ", " << b;
    }
  }
}

TEST(TerrainTest, LineOfSightFalseBeyondTheSightRadius) {
  const GridMap map = Load("scene1_10x10.txt");
  ASSERT_GT(map.NumCells(), 0);
  const Terrain t(map, 2);
  auto at = [&](int x, int y) { return map.Index({x, y}); };
  EXPECT_TRUE(t.LineOfSight(at(4, 4), at(6, 6)));
  EXPECT_TRUE(t.LineOfSight(at(4, 4), at(2, 6)));
  EXPECT_FALSE(t.LineOfSight(at(4, 4), at(7, 4))) << "3 columns apart";
  EXPECT_FALSE(t.LineOfSight(at(4, 4), at(4, 1))) << "3 rows apart";
  EXPECT_FALSE(t.LineOfSight(at(4, 4), at(7, 5)));
  EXPECT_FALSE(t.LineOfSight(at(0, 0), at(9, 9)));
}

TEST(TerrainTest, SightRadiusIsClampedToTheMap) {
  const GridMap map = Parse("R.E\n");
  const Terrain t(map, 1000);
  EXPECT_LE(t.sight_radius(), 3);
  EXPECT_TRUE(t.LineOfSight(map.Index({0, 0}), map.Index({2, 0})));
}

// Past kMaxSightBitmapBytes the terrain traces lines per query: the same answers.
TEST(TerrainTest, TracedLineOfSightAgreesWithTheBitmap) {
  const MapSpec spec{.width = 256, .height = 256, .density = 0.3, .targets = 4, .seed = 9};
  absl::StatusOr<GridMap> map = GenerateMap(spec);
  ASSERT_TRUE(map.ok()) << map.status();
  const Terrain bitmap(*map, 6);
  const Terrain traced(*map, 128);  // 65536 cells x 257^2 bits: more than the bitmap may take
  EXPECT_LT(traced.MemoryBytes(), 2 * bitmap.MemoryBytes()) << "no bitmap kept";
  int clear = 0;
  for (int a = 0; a < map->NumCells(); a += 13) {
    const Cell ca = map->CellAt(a);
    for (int dy = -6; dy <= 6; ++dy) {
      for (int dx = -6; dx <= 6; ++dx) {
        const Cell cb{ca.x + dx, ca.y + dy};
        if (!map->InBounds(cb)) continue;
        const int b = map->Index(cb);
        ASSERT_EQ(traced.LineOfSight(a, b), bitmap.LineOfSight(a, b)) << a << ", " << b;
        clear += bitmap.LineOfSight(a, b);
      }
    }
  }
  EXPECT_GT(clear, 1000);
}

}  // namespace
}  // namespace mndq
