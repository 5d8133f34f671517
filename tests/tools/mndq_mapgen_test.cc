// mndq_mapgen end to end: a map to stdout, to a file and --count of them to a folder, each the
// bytes GenerateMap and MapText give; the header's command makes the same map again; bad
// flags stop with a message naming the flag and exit code 2.
#include <unistd.h>

#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>

#include "common/env/map_generator.h"
#include "gmock/gmock.h"
#include "gtest/gtest.h"
#include "tests/tools/run_command.h"

namespace mndq {
namespace {

using ::testing::HasSubstr;

const std::string kMapgen = MNDQ_BINARY_DIR "/bin/mndq_mapgen";

CommandResult RunMapgen(const std::string& args) { return RunCommand(kMapgen + " " + args); }

using mndq::Slurp;

std::string TempDir(const std::string& name) {
  return mndq::FreshTestDir("mndq_mapgen_test", name);
}

std::string Expected(const MapSpec& spec) {
  absl::StatusOr<GridMap> map = GenerateMap(spec);
  EXPECT_TRUE(map.ok()) << map.status();
  return map.ok() ? MapText(*map, DescribeSpec(spec)) : "";
}

TEST(MndqMapgenTest, PrintsTheMapToStdoutAndTheSummaryToStderr) {
  // Only stdout: the subshell sends the binary's stderr away.
  const CommandResult out = RunCommand("(" + kMapgen + " --seed=4 2>/dev/null)");
  ASSERT_EQ(out.exit_code, 0) << out.output;
  EXPECT_EQ(out.output, Expected({.seed = 4}));
  const CommandResult err = RunCommand("(" + kMapgen + " --seed=4 >/dev/null)");
  EXPECT_EQ(err.output, "stdout: 20x20, 3 targets, 1 patrolman, obstacles 20.0% (seed 4)\n");
}

TEST(MndqMapgenTest, WritesOneMapToAFile) {
  const std::string dir = TempDir("file");
  const std::string path = dir + "/sub/map.txt";  // the folders are made
  const CommandResult r = RunMapgen(
      "--width=16 --height=9 --density=0.3 --shape=rooms --targets=5 --patrolmen=0 --seed=12 "
      "--out=" +
      path);
  ASSERT_EQ(r.exit_code, 0) << r.output;
  EXPECT_EQ(r.output, path + ": 16x9, 5 targets, 1 patrolman, obstacles 29.9% (seed 12)\n");
  const MapSpec spec{.width = 16,
                     .height = 9,
                     .density = 0.3,
                     .shape = "rooms",
                     .targets = 5,
                     .patrolmen = 0,
                     .seed = 12};
  EXPECT_EQ(Slurp(path), Expected(spec));
}

TEST(MndqMapgenTest, CountWritesAFolderOfMapsOneLineEach) {
  const std::string dir = TempDir("count");
  const CommandResult r =
      RunMapgen("--width=12 --height=10 --shape=scatter --seed=5 --count=3 --out=" + dir);
  ASSERT_EQ(r.exit_code, 0) << r.output;
  for (uint64_t seed : {5, 6, 7}) {
    const MapSpec spec{.width = 12, .height = 10, .shape = "scatter", .seed = seed};
    const std::string path = dir + "/" + GeneratedMapFileName(spec);
    EXPECT_EQ(GeneratedMapFileName(spec), "gen_12x10_s" + std::to_string(seed) + ".txt");
    EXPECT_EQ(Slurp(path), Expected(spec)) << path;
    EXPECT_THAT(r.output,
                HasSubstr(path + ": 12x10, 3 targets, 1 patrolman, obstacles 20.0% (seed " +
                          std::to_string(seed) + ")\n"));
  }
  EXPECT_EQ(std::distance(std::filesystem::directory_iterator(dir),
                          std::filesystem::directory_iterator()),
            3);
}

TEST(MndqMapgenTest, TheHeadersCommandMakesTheSameMap) {
  const std::string dir = TempDir("header");
  ASSERT_EQ(RunMapgen("--density=0.35 --shape=blocks --targets=7 --seed=99 --out=" + dir + "/a.txt")
                .exit_code,
            0);
  const std::string first = Slurp(dir + "/a.txt");
  ASSERT_EQ(first.rfind("; mndq_mapgen ", 0), 0u) << first;
  const std::string command = first.substr(2, first.find('\n') - 2);
  const CommandResult again =
      RunCommand(std::string(MNDQ_BINARY_DIR "/bin/") + command + " --out=" + dir + "/b.txt");
  ASSERT_EQ(again.exit_code, 0) << again.output;
  EXPECT_EQ(Slurp(dir + "/b.txt"), first);
}

TEST(MndqMapgenTest, BadFlagsExitTwoNamingTheFlag) {
  const std::string dir = TempDir("bad");
  std::filesystem::create_directories(dir);
  const struct {
    std::string args, message;
  } cases[] = {
      {"--width=3", "mndq_mapgen: --width=3: must be 4..256"},
      {"--height=300", "mndq_mapgen: --height=300: must be 4..256"},
      {"--patrolmen=17", "mndq_mapgen: --patrolmen=17: must be 0..16"},
      {"--density=0.9", "mndq_mapgen: --density=0.9: must be in [0, 0.6]"},
      {"--shape=maze", "mndq_mapgen: --shape=maze: must be blocks, scatter or rooms"},
      {"--targets=30", "mndq_mapgen: --targets=30: must be 1..26"},
      {"--width=4 --height=4 --density=0.6 --targets=9", "mndq_mapgen: --targets=9: R, E, 1 P"},
      {"--width=abc", "mndq_mapgen: --width=abc: not a valid int32"},
      {"--count=0 --out=" + dir, "mndq_mapgen: --count=0: must be >= 1"},
      {"--count=2", "mndq_mapgen: --count=2: needs --out, the folder for the maps"},
      {"--out=" + dir, "mndq_mapgen: --out=" + dir + ": is a folder"},
      {"--colour=red", "mndq_mapgen: unknown flag --colour"},
  };
  for (const auto& c : cases) {
    const CommandResult r = RunMapgen(c.args);
    EXPECT_EQ(r.exit_code, 2) << c.args << "\n" << r.output;
    EXPECT_THAT(r.output, HasSubstr(c.message)) << c.args;
  }
}

}  // namespace
}  // namespace mndq
