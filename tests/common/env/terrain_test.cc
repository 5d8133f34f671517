// Terrain: shortest-path distances, the patrolman's step along them, and line of sight.
#include "common/env/terrain.h"

#include <cstdlib>
#include <string>

#include "absl/status/statusor.h"
#include "gtest/gtest.h"

namespace mndq {
namespace {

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

TEST(TerrainTest, DistanceAroundAWall) {
  const GridMap map = Parse(kWallMap);
  const Terrain t(map, 2);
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

TEST(TerrainTest, UnreachableCellsAndObstacles) {
  // Column 4 is free but cut off from the rest by the wall in column 3.
  const GridMap map = Parse(
      "R..#.\n"
      "...#.\n"
      "..E#.\n");
  const Terrain t(map, 2);
  auto at = [&](int x, int y) { return map.Index({x, y}); };
  EXPECT_EQ(t.Distance(at(0, 0), at(4, 0)), Terrain::kUnreachable);
  EXPECT_EQ(t.Distance(at(4, 2), at(0, 0)), Terrain::kUnreachable);
  EXPECT_EQ(t.Distance(at(4, 0), at(4, 2)), 2) << "the cut-off region is connected in itself";
  EXPECT_EQ(t.Distance(at(0, 0), at(3, 0)), Terrain::kUnreachable) << "obstacle as goal";
  EXPECT_EQ(t.Distance(at(3, 1), at(0, 0)), Terrain::kUnreachable) << "obstacle as start";
  // No step toward an unreachable cell.
  EXPECT_EQ(t.StepToward(at(0, 0), at(4, 0)), at(0, 0));
  EXPECT_EQ(t.StepToward(at(2, 1), at(3, 1)), at(2, 1));
}

TEST(TerrainTest, StepTowardAroundAWallBreaksEastWestTieTowardEast) {
  const GridMap map = Parse(kWallMap);
  const Terrain t(map, 2);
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

TEST(TerrainTest, StepTowardTieOrderIsNorthSouthEastWest) {
  const GridMap open = Parse(
      "R..\n"
      "...\n"
      "..E\n");
  const Terrain t(open, 2);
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
  const Terrain tp(pillar, 2);
  EXPECT_EQ(tp.StepToward(pillar.Index({0, 1}), pillar.Index({2, 1})), pillar.Index({0, 0}));
  EXPECT_EQ(tp.StepToward(pillar.Index({1, 0}), pillar.Index({1, 2})), pillar.Index({2, 0}));
}

TEST(TerrainTest, StepTowardFollowsAShortestPathEverywhere) {
  const GridMap map = Load("scene2_20x20.txt");
  ASSERT_GT(map.NumCells(), 0);
  const Terrain t(map, 5);
  const int w = map.width;
  for (int from = 0; from < map.NumCells(); ++from) {
    for (int to = 0; to < map.NumCells(); ++to) {
      const int d = t.Distance(from, to);
      const int step = t.StepToward(from, to);
      if (d == 0 || d == Terrain::kUnreachable) {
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

TEST(TerrainTest, DistanceIsSymmetricAndObeysTheTriangleInequality) {
  const GridMap map = Load("scene2_10x10.txt");
  ASSERT_GT(map.NumCells(), 0);
  const Terrain t(map, 5);
  const int n = map.NumCells();
  for (int a = 0; a < n; ++a) {
    for (int b = 0; b < n; ++b) {
      ASSERT_EQ(t.Distance(a, b), t.Distance(b, a));
      if (map.obstacle[a] || map.obstacle[b]) {
        ASSERT_EQ(t.Distance(a, b), Terrain::kUnreachable);
        continue;
      }
      const Cell ca = map.CellAt(a), cb = map.CellAt(b);
      ASSERT_GE(t.Distance(a, b), std::abs(ca.x - cb.x) + std::abs(ca.y - cb.y));
    }
  }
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

}  // namespace
}  // namespace mndq
