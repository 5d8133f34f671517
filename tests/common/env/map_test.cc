// Map parsing (DESIGN.md §1): the good cases, every error with its `file:line:column:` prefix,
// the bundled maps, and the text rendering.
#include "common/env/map.h"

#include <cstdio>
#include <fstream>
#include <string>
#include <vector>

#include "absl/status/status.h"
#include "gmock/gmock.h"
#include "gtest/gtest.h"

namespace mndq {
namespace {

using ::testing::ElementsAre;
using ::testing::HasSubstr;
using ::testing::StartsWith;

constexpr char kSource[] = "test.map";

std::string MapPath(const std::string& name) {
  return std::string(MNDQ_SOURCE_DIR "/deploy/maps/") + name;
}

// The message of a map that must be rejected with InvalidArgument.
std::string ParseError(const std::string& text) {
  absl::StatusOr<GridMap> map = ParseMap(text, kSource);
  EXPECT_FALSE(map.ok()) << "accepted:\n" << text;
  if (map.ok()) return "";
  EXPECT_EQ(map.status().code(), absl::StatusCode::kInvalidArgument) << map.status();
  return std::string(map.status().message());
}

// ---------------------------------------------------------------------------------------------
// Good maps.

TEST(ParseMapTest, ReadsSizeStartExitAndTargetsInAlphabeticalOrder) {
  // Targets appear in the file in the order c, b, a; they are stored alphabetically.
  absl::StatusOr<GridMap> map = ParseMap(
      "..c.\n"
      "R#b.\n"
      ".a.E\n",
      kSource);
  ASSERT_TRUE(map.ok()) << map.status();
  EXPECT_EQ(map->width, 4);
  EXPECT_EQ(map->height, 3);
  EXPECT_EQ(map->NumCells(), 12);
  EXPECT_EQ(map->robot_start, (Cell{0, 1}));
  EXPECT_EQ(map->exit, (Cell{3, 2}));
  EXPECT_THAT(map->targets, ElementsAre(Cell{1, 2}, Cell{2, 1}, Cell{2, 0}));
  EXPECT_THAT(map->target_letters, ElementsAre('a', 'b', 'c'));
  EXPECT_EQ(map->NumTargets(), 3);
  EXPECT_EQ(map->patrol_starts[0], map->exit) << "no P: the patrolman starts at the exit";
  EXPECT_TRUE(map->HasPatrolman());
  EXPECT_EQ(map->source, kSource);
  // Only the '#' is an obstacle; R, E and the targets are free cells.
  ASSERT_EQ(map->obstacle.size(), 12u);
  for (int i = 0; i < map->NumCells(); ++i) {
    EXPECT_EQ(map->obstacle[i], i == map->Index({1, 1}) ? 1 : 0) << "cell " << i;
  }
}

TEST(ParseMapTest, SparseTargetLettersKeepTheirLetters) {
  absl::StatusOr<GridMap> map = ParseMap("RzE.m\n", kSource);
  ASSERT_TRUE(map.ok()) << map.status();
  EXPECT_THAT(map->target_letters, ElementsAre('m', 'z'));
  EXPECT_THAT(map->targets, ElementsAre(Cell{4, 0}, Cell{1, 0}));
}

TEST(ParseMapTest, ExplicitPatrolmanStart) {
  absl::StatusOr<GridMap> map = ParseMap(
      "R.a\n"
      ".P.\n"
      "..E\n",
      kSource);
  ASSERT_TRUE(map.ok()) << map.status();
  EXPECT_EQ(map->patrol_starts[0], (Cell{1, 1}));
  EXPECT_TRUE(map->HasPatrolman());
}

TEST(ParseMapTest, SeveralPatrolmenInReadingOrder) {
  absl::StatusOr<GridMap> map = ParseMap(
      "R.P.a\n"
      "P...b\n"
      "..P.E\n",
      kSource);
  ASSERT_TRUE(map.ok()) << map.status();
  EXPECT_THAT(map->patrol_starts, ElementsAre(Cell{2, 0}, Cell{0, 1}, Cell{2, 2}));
  EXPECT_EQ(map->NumPatrolmen(), 3);
  EXPECT_EQ(RenderMap(*map, Cell{0, 0}, map->patrol_starts, 0), "R.P.a\nP...b\n..P.E\n");
  EXPECT_EQ(RenderMap(*map, Cell{0, 1}, map->patrol_starts, 0b11), "..P..\nX....\n..P.E\n");
  EXPECT_EQ(DescribeMap(*map),
            "test.map: 5x3, 2 targets (a b), 3 patrolmen, 0 obstacles, R (0,0), E (4,2)");
}

TEST(ParseMapTest, PatrolmanWithoutTargets) {
  absl::StatusOr<GridMap> map = ParseMap("R.P.E\n", kSource);
  ASSERT_TRUE(map.ok()) << map.status();
  EXPECT_EQ(map->NumTargets(), 0);
  EXPECT_EQ(map->patrol_starts[0], (Cell{2, 0}));
  EXPECT_TRUE(map->HasPatrolman()) << "an explicit P means a patrolman";
}

TEST(ParseMapTest, NoTargetsAndNoPatrolmanMeansNoPatrolman) {
  absl::StatusOr<GridMap> map = ParseMap("R..\n..E\n", kSource);
  ASSERT_TRUE(map.ok()) << map.status();
  EXPECT_EQ(map->NumTargets(), 0);
  EXPECT_FALSE(map->HasPatrolman());
}

TEST(ParseMapTest, SkipsCommentsAndBlankLines) {
  absl::StatusOr<GridMap> map = ParseMap(
      "; a comment\n"
      "\n"
      "R.a\n"
      ";another comment, with # R E P and a ragged length\n"
      "   \n"
      "\t\n"
      "..E\n"
      "\n",
      kSource);
  ASSERT_TRUE(map.ok()) << map.status();
  EXPECT_EQ(map->width, 3);
  EXPECT_EQ(map->height, 2);
  EXPECT_EQ(map->robot_start, (Cell{0, 0}));
  EXPECT_EQ(map->exit, (Cell{2, 1}));
  EXPECT_THAT(map->targets, ElementsAre(Cell{2, 0}));
}

TEST(ParseMapTest, HandlesCrlfLineEndings) {
  const std::string lf = "; comment\n#R.a\n....\nb.#E\n";
  const std::string crlf = "; comment\r\n#R.a\r\n....\r\n\r\nb.#E\r\n";
  absl::StatusOr<GridMap> a = ParseMap(lf, kSource);
  absl::StatusOr<GridMap> b = ParseMap(crlf, kSource);
  ASSERT_TRUE(a.ok()) << a.status();
  ASSERT_TRUE(b.ok()) << b.status();
  EXPECT_EQ(b->width, 4);
  EXPECT_EQ(b->height, 3);
  EXPECT_EQ(b->width, a->width);
  EXPECT_EQ(b->height, a->height);
  EXPECT_EQ(b->obstacle, a->obstacle);
  EXPECT_EQ(b->robot_start, a->robot_start);
  EXPECT_EQ(b->exit, a->exit);
  EXPECT_EQ(b->targets, a->targets);
  EXPECT_EQ(b->target_letters, a->target_letters);
}

TEST(ParseMapTest, AcceptsAMapOfExactlyTheLargestSize) {
  // 256 x 256 = kMaxMapCells.
  static_assert(kMaxMapCells == 256 * 256);
  std::string text;
  for (int y = 0; y < 256; ++y) {
    std::string row(256, '.');
    if (y == 0) row[0] = 'R';
    if (y == 255) row[255] = 'E';
    text += row + "\n";
  }
  absl::StatusOr<GridMap> map = ParseMap(text, kSource);
  ASSERT_TRUE(map.ok()) << map.status();
  EXPECT_EQ(map->NumCells(), kMaxMapCells);
}

// ---------------------------------------------------------------------------------------------
// Errors: each one names file:line:column. Line numbers count comment and blank lines.

TEST(ParseMapErrorTest, RaggedRowTooShort) {
  EXPECT_THAT(ParseError("; header\n"
                         "R..\n"
                         "..\n"
                         "..E\n"),
              StartsWith("test.map:3:3: ragged row"));
}

TEST(ParseMapErrorTest, RaggedRowTooLong) {
  EXPECT_THAT(ParseError("R..\n"
                         "\n"
                         "....\n"
                         "..E\n"),
              StartsWith("test.map:3:4: ragged row"));
}

TEST(ParseMapErrorTest, NoRobotStart) {
  const std::string message = ParseError(
      "; no robot\n"
      "...\n"
      "..E\n");
  EXPECT_THAT(message, StartsWith("test.map:2:1: "));
  EXPECT_THAT(message, HasSubstr("'R'"));
}

TEST(ParseMapErrorTest, NoExit) {
  const std::string message = ParseError(
      "\n"
      "\n"
      "R..\n"
      "..a\n");
  EXPECT_THAT(message, StartsWith("test.map:3:1: "));
  EXPECT_THAT(message, HasSubstr("'E'"));
}

TEST(ParseMapErrorTest, UnknownCharacter) {
  EXPECT_THAT(ParseError("R..\n"
                         ".*.\n"
                         "..E\n"),
              StartsWith("test.map:2:2: unknown character '*'"));
  // Upper-case letters other than R E P are not targets.
  EXPECT_THAT(ParseError("R.A\n"
                         "..E\n"),
              StartsWith("test.map:1:3: unknown character 'A'"));
  // A space inside a row is not a free cell.
  EXPECT_THAT(ParseError("R. \n"
                         "..E\n"),
              StartsWith("test.map:1:3: unknown character ' '"));
  // A non-printable byte is shown by value.
  EXPECT_THAT(ParseError("R.\x01\n"
                         "..E\n"),
              StartsWith("test.map:1:3: unknown character byte 1"));
}

TEST(ParseMapErrorTest, DuplicateTarget) {
  EXPECT_THAT(ParseError("Ra.\n"
                         "..a\n"
                         "..E\n"),
              StartsWith("test.map:2:3: duplicate target 'a' (first at 1:2)"));
}

TEST(ParseMapErrorTest, DuplicateRobotStart) {
  const std::string message = ParseError(
      "R..\n"
      ".R.\n"
      "..E\n");
  EXPECT_THAT(message, StartsWith("test.map:2:2: duplicate robot start 'R'"));
  EXPECT_THAT(message, HasSubstr("(first at 1:1)"));
}

TEST(ParseMapErrorTest, DuplicateExit) {
  const std::string message = ParseError(
      "R.E\n"
      "E..\n");
  EXPECT_THAT(message, StartsWith("test.map:2:1: duplicate exit 'E'"));
  EXPECT_THAT(message, HasSubstr("(first at 1:3)"));
}

TEST(ParseMapErrorTest, MoreThanTheLargestNumberOfPatrolmen) {
  // Row 2 holds 17 Ps: the 17th (column 18) is named.
  const std::string message = ParseError(
      "; too many patrolmen\n"
      "R" +
      std::string(kMaxPatrolmen + 1, 'P') + "a\n" + std::string(kMaxPatrolmen + 1, '.') + ".E\n");
  EXPECT_THAT(message, StartsWith("test.map:2:18: more than 16 patrolmen 'P'"));
}

TEST(ParseMapErrorTest, UnreachableTargetWalledIn) {
  const std::string message = ParseError(
      "R....\n"
      "...#.\n"
      "..#a#\n"
      "...#.\n"
      "....E\n");
  EXPECT_THAT(message, StartsWith("test.map:3:4: target 'a'"));
  EXPECT_THAT(message, HasSubstr("cannot be reached"));
}

TEST(ParseMapErrorTest, UnreachableExit) {
  const std::string message = ParseError(
      "R..#.\n"
      ".a.#E\n"
      "...#.\n");
  EXPECT_THAT(message, StartsWith("test.map:2:5: exit 'E'"));
  EXPECT_THAT(message, HasSubstr("cannot be reached"));
}

TEST(ParseMapErrorTest, UnreachablePatrolmanStart) {
  const std::string message = ParseError(
      "R.#P\n"
      "..##\n"
      "...E\n");
  EXPECT_THAT(message, StartsWith("test.map:1:4: patrolman start 'P'"));
  EXPECT_THAT(message, HasSubstr("cannot be reached"));
}

TEST(ParseMapErrorTest, EmptyMap) {
  EXPECT_THAT(ParseError(""), StartsWith("test.map:1:1: map has no rows"));
  EXPECT_THAT(ParseError("; only a comment\n\n   \n"), StartsWith("test.map:1:1: map has no rows"));
}

TEST(ParseMapErrorTest, MapTooLarge) {
  // 257 x 256 = 65792 cells > kMaxMapCells; the error points at the first row (line 2).
  std::string text = "; too large\n";
  for (int y = 0; y < 256; ++y) {
    std::string row(257, '.');
    if (y == 0) row[0] = 'R';
    if (y == 255) row[256] = 'E';
    text += row + "\n";
  }
  const std::string message = ParseError(text);
  EXPECT_THAT(message, StartsWith("test.map:2:1: map is 257x256"));
  EXPECT_THAT(message, HasSubstr("65536"));
}

// ---------------------------------------------------------------------------------------------
// Files.

TEST(LoadMapFileTest, MissingFileNamesThePath) {
  const std::string path = "/nonexistent/mndq/no_such_map.txt";
  absl::StatusOr<GridMap> map = LoadMapFile(path);
  ASSERT_FALSE(map.ok());
  EXPECT_EQ(map.status().code(), absl::StatusCode::kNotFound);
  EXPECT_THAT(std::string(map.status().message()), HasSubstr(path));
}

TEST(LoadMapFileTest, ErrorsInAFileNameThePath) {
  const std::string path = ::testing::TempDir() + "/map_test_bad_map.txt";
  {
    std::ofstream out(path, std::ios::binary);
    out << "; bad\nR..\n.?.\n..E\n";
  }
  absl::StatusOr<GridMap> map = LoadMapFile(path);
  ASSERT_FALSE(map.ok());
  EXPECT_THAT(std::string(map.status().message()), StartsWith(path + ":3:2: unknown character"));
  std::remove(path.c_str());
}

struct BundledMap {
  const char* file;
  int width;
  int height;
};

class BundledMapTest : public ::testing::TestWithParam<BundledMap> {};

TEST_P(BundledMapTest, LoadsWithThreeTargets) {
  const BundledMap& want = GetParam();
  absl::StatusOr<GridMap> map = LoadMapFile(MapPath(want.file));
  ASSERT_TRUE(map.ok()) << map.status();
  EXPECT_EQ(map->width, want.width);
  EXPECT_EQ(map->height, want.height);
  EXPECT_EQ(map->robot_start, (Cell{0, 0}));
  EXPECT_EQ(map->exit, (Cell{want.width - 1, want.height - 1}));
  EXPECT_EQ(map->patrol_starts[0], map->exit);
  EXPECT_TRUE(map->HasPatrolman());
  EXPECT_THAT(map->target_letters, ElementsAre('a', 'b', 'c'));
  EXPECT_EQ(map->source, MapPath(want.file));
}

INSTANTIATE_TEST_SUITE_P(Scenes, BundledMapTest,
                         ::testing::Values(BundledMap{"scene1_10x10.txt", 10, 10},
                                           BundledMap{"scene1_20x20.txt", 20, 20},
                                           BundledMap{"scene2_10x10.txt", 10, 10},
                                           BundledMap{"scene2_20x20.txt", 20, 20}),
                         [](const ::testing::TestParamInfo<BundledMap>& info) {
                           std::string name = info.param.file;
                           return name.substr(0, name.find('.'));
                         });

TEST(BundledMapDetailTest, Scene2TargetCells) {
  absl::StatusOr<GridMap> map = LoadMapFile(MapPath("scene2_10x10.txt"));
  ASSERT_TRUE(map.ok()) << map.status();
  EXPECT_THAT(map->targets, ElementsAre(Cell{7, 2}, Cell{1, 6}, Cell{8, 6}));
}

TEST(BundledMapDetailTest, DynaMaze) {
  absl::StatusOr<GridMap> map = LoadMapFile(MapPath("dyna_maze.txt"));
  ASSERT_TRUE(map.ok()) << map.status();
  EXPECT_EQ(map->height, 6);
  EXPECT_EQ(map->width, 9);
  EXPECT_EQ(map->robot_start, (Cell{0, 2}));
  EXPECT_EQ(map->exit, (Cell{8, 0}));
  EXPECT_EQ(map->NumTargets(), 0);
  EXPECT_FALSE(map->HasPatrolman());
  // Sutton & Barto's walls, as (row, column).
  const std::vector<std::pair<int, int>> walls = {{1, 2}, {2, 2}, {3, 2}, {0, 7},
                                                  {1, 7}, {2, 7}, {4, 5}};
  std::vector<uint8_t> expected(map->NumCells(), 0);
  for (const auto& [row, col] : walls) expected[map->Index({col, row})] = 1;
  EXPECT_EQ(map->obstacle, expected);
}

// ---------------------------------------------------------------------------------------------
// Rendering.

TEST(RenderMapTest, Scene2AtTheStart) {
  absl::StatusOr<GridMap> map = LoadMapFile(MapPath("scene2_10x10.txt"));
  ASSERT_TRUE(map.ok()) << map.status();
  // The patrolman starts on the exit and is drawn over it.
  EXPECT_EQ(RenderMap(*map, map->robot_start, map->patrol_starts, 0),
            "R.........\n"
            "..........\n"
            "..##...a..\n"
            "..#.......\n"
            "..#..###..\n"
            ".....#....\n"
            ".b...#..c.\n"
            ".....#....\n"
            "..####....\n"
            ".........P\n");
}

TEST(RenderMapTest, Scene2CaughtOnACollectedTarget) {
  absl::StatusOr<GridMap> map = LoadMapFile(MapPath("scene2_10x10.txt"));
  ASSERT_TRUE(map.ok()) << map.status();
  // Target b (bit 1) collected; robot and patrolman both on b's cell: X. The exit shows again.
  const Cell b = map->targets[1];
  EXPECT_EQ(RenderMap(*map, b, {b}, 0b010),
            "..........\n"
            "..........\n"
            "..##...a..\n"
            "..#.......\n"
            "..#..###..\n"
            ".....#....\n"
            ".X...#..c.\n"
            ".....#....\n"
            "..####....\n"
            ".........E\n");
}

TEST(RenderMapTest, CollectedTargetsDisappearAndRobotCoversTheExit) {
  absl::StatusOr<GridMap> map = ParseMap("Ra#\nb.E\n", kSource);
  ASSERT_TRUE(map.ok()) << map.status();
  EXPECT_EQ(RenderMap(*map, Cell{2, 1}, {Cell{1, 1}}, 0b01), "..#\nbPR\n");
  EXPECT_EQ(RenderMap(*map, Cell{0, 0}, {Cell{1, 0}}, 0b11), "RP#\n..E\n");
}

TEST(RenderMapTest, NoPatrolmanIsDrawnWhenTheMapHasNone) {
  absl::StatusOr<GridMap> map = ParseMap("R.\n.E\n", kSource);
  ASSERT_TRUE(map.ok()) << map.status();
  ASSERT_FALSE(map->HasPatrolman());
  EXPECT_EQ(RenderMap(*map, map->robot_start, map->patrol_starts, 0), "R.\n.E\n");
  EXPECT_EQ(RenderMap(*map, Cell{1, 1}, {Cell{1, 1}}, 0), "..\n.R\n");
}

}  // namespace
}  // namespace mndq
