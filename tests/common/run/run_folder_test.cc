// The run folder (common/run/run_folder.h): the folder is made with its parents, each file
// lands under its name with its header, risk.csv only with a risk table, and the errors start
// with the folder or the file.
#include "common/run/run_folder.h"

#include <unistd.h>

#include <algorithm>
#include <filesystem>
#include <string>
#include <vector>

#include "common/run/run_files.h"
#include "common/util/files.h"
#include "gmock/gmock.h"
#include "google/protobuf/struct.pb.h"
#include "google/protobuf/util/json_util.h"
#include "gtest/gtest.h"
#include "tests/common/test_config.h"

namespace mndq {
namespace {

using ::testing::HasSubstr;
using ::testing::StartsWith;

std::string TempDir(const std::string& name) {
  // The process id too: ctest runs tests in parallel, each in its own process.
  const std::string dir =
      testing::TempDir() + "run_folder_test_" + name + "_" + std::to_string(getpid());
  std::filesystem::remove_all(dir);
  return dir;
}

std::string Slurp(const std::string& path) {
  absl::StatusOr<std::string> text = ReadFile(path);
  EXPECT_TRUE(text.ok()) << text.status();
  return text.ok() ? *text : "";
}

size_t Lines(const std::string& text) { return std::count(text.begin(), text.end(), '\n'); }

GridMap TestMap() {
  const proto::RunConfig config = TestConfig();
  absl::StatusOr<GridMap> map = ParseMap(config.map_text(), config.map_path());
  EXPECT_TRUE(map.ok()) << map.status();
  return *map;
}

TEST(RunFolderTest, CreatesTheFolderAndItsParents) {
  const std::string dir = TempDir("create") + "/a/b";
  ASSERT_TRUE(CreateRunFolder(dir).ok());
  EXPECT_TRUE(std::filesystem::is_directory(dir));
  EXPECT_TRUE(CreateRunFolder(dir).ok()) << "an existing folder is fine";
}

TEST(RunFolderTest, AFolderThatCannotBeMadeIsAnErrorStartingWithIt) {
  const std::string file = TempDir("blocked");
  ASSERT_TRUE(WriteTextFile(file, "a file, not a folder").ok());
  const absl::Status s = CreateRunFolder(file + "/run");
  ASSERT_FALSE(s.ok());
  EXPECT_EQ(s.code(), absl::StatusCode::kInvalidArgument);
  EXPECT_THAT(std::string(s.message()), StartsWith(file + "/run: cannot create folder: "));
}

TEST(RunFolderTest, WritesConfigEpisodesEvalTrajectoryAndRisk) {
  const std::string dir = TempDir("results");
  ASSERT_TRUE(CreateRunFolder(dir).ok());
  ASSERT_TRUE(WriteConfigJson(dir, TestConfig()).ok());
  const std::vector<EpisodeSummary> episodes = {{.reward = 1.5, .steps = 7}, {.steps = 9}};
  const EvalResult eval{.episodes = 3, .success_rate = 1};
  TrajectoryStep start;
  const std::vector<TrajectoryStep> trajectory = {start};
  ASSERT_TRUE(
      WriteRunResults(dir, TestMap(), episodes, eval, trajectory, "dx,dy,state,max_q\n").ok());

  EXPECT_THAT(Slurp(dir + "/config.json"), HasSubstr("\"algo\": \"mndq\""));
  const std::string csv = Slurp(dir + "/episodes.csv");
  EXPECT_THAT(csv, StartsWith("episode,reward,steps,collisions,targets,success\n1,1.5,7,"));
  EXPECT_EQ(Lines(csv), 3u) << "the header and one row per episode";
  EXPECT_THAT(Slurp(dir + "/eval.json"), HasSubstr("\"episodes\": 3"));
  const std::string steps = Slurp(dir + "/trajectory.csv");
  EXPECT_THAT(steps, StartsWith("step,robot_x,robot_y,patrol_x,patrol_y,action,event,patrolman\n"));
  EXPECT_EQ(Lines(steps), 2u);
  EXPECT_EQ(Slurp(dir + "/risk.csv"), "dx,dy,state,max_q\n");
}

TEST(RunFolderTest, NoRiskCsvWithoutARiskTable) {
  const std::string dir = TempDir("norisk");
  ASSERT_TRUE(CreateRunFolder(dir).ok());
  ASSERT_TRUE(WriteRunResults(dir, TestMap(), {}, EvalResult{}, {}, "").ok());
  EXPECT_TRUE(std::filesystem::exists(dir + "/episodes.csv"));
  EXPECT_TRUE(std::filesystem::exists(dir + "/eval.json"));
  EXPECT_TRUE(std::filesystem::exists(dir + "/trajectory.csv"));
  EXPECT_FALSE(std::filesystem::exists(dir + "/risk.csv"));
}

TEST(RunFolderTest, AFileThatCannotBeWrittenIsAnErrorNamingIt) {
  const std::string dir = TempDir("missing") + "/never_made";
  const absl::Status s = WriteRunResults(dir, TestMap(), {}, EvalResult{}, {}, "");
  ASSERT_FALSE(s.ok());
  EXPECT_THAT(std::string(s.message()), HasSubstr(dir + "/episodes.csv"));
  EXPECT_FALSE(WriteEvalJson(dir, EvalResult{}).ok());
  EXPECT_FALSE(WriteTrajectoryCsv(dir, {}, TestMap()).ok());
}

// stats.csv: wall-clock time and epoch on every row; a resumed run's older file (before the
// unix_time column) is taken under today's header, its rows with the new column empty.
TEST(StatsCsvTest, EveryRowHasItsWallClockTimeAndEpoch) {
  proto::Stats s;
  s.set_elapsed_s(2.5);
  s.set_epoch(3);
  s.set_unix_time(1766188800.25);
  const std::string row = StatsCsvRow(s);
  const std::string header = StatsCsvHeader();
  EXPECT_EQ(std::count(row.begin(), row.end(), ','), std::count(header.begin(), header.end(), ','));
  EXPECT_THAT(header, testing::EndsWith(",unix_time\n"));
  EXPECT_THAT(row, testing::EndsWith(",1766188800.250\n"));
  EXPECT_THAT(row, HasSubstr(",3,,"));  // the epoch, then no background evaluation yet
  EXPECT_THAT(StatsJson(s), HasSubstr("\"unix_time\": 1766188800.250, \"epoch\": 3"));
}

// mndq_monitor --json says every field of the stats, by its proto name: a field added to
// proto::Stats (or to what it holds) and not to StatsJson fails here.
TEST(StatsJsonTest, EveryFieldOfTheStatsIsInTheJson) {
  proto::Stats s;
  s.add_actors()->mutable_dropped()->insert({"decode", 1});
  s.mutable_eval();
  s.add_quarantined(7);
  s.add_quarantined(9);
  const std::string json = StatsJson(s);
  const google::protobuf::Descriptor* messages[] = {
      proto::Stats::descriptor(), proto::ActorStats::descriptor(),
      proto::TableTraffic::descriptor(), proto::GreedyEval::descriptor()};
  for (const google::protobuf::Descriptor* d : messages) {
    for (int i = 0; i < d->field_count(); ++i) {
      const std::string name = d->field(i)->name();
      if (name == "schema") continue;  // the wire's, not a figure
      EXPECT_THAT(json, HasSubstr("\"" + name + "\": ")) << d->name() << "." << name;
    }
  }
  EXPECT_THAT(json, HasSubstr("\"quarantined\": [7, 9]"));
  google::protobuf::Struct parsed;  // and it is JSON
  EXPECT_TRUE(google::protobuf::util::JsonStringToMessage(json, &parsed).ok()) << json;
}

TEST(StatsCsvTest, AnOlderFileIsTakenUnderTodaysHeader) {
  const std::string header = StatsCsvHeader();
  const std::string old_header = header.substr(0, header.rfind(",unix_time")) + "\n";
  const std::optional<std::string> up = StatsCsvUpgraded(old_header + "1.000,1,2\n2.000,3,4\n");
  ASSERT_TRUE(up.has_value());
  EXPECT_EQ(*up, header + "1.000,1,2,\n2.000,3,4,\n");
  EXPECT_EQ(StatsCsvUpgraded(header + "5,6\n"), header + "5,6\n");  // today's: as it is
  EXPECT_FALSE(StatsCsvUpgraded("episode,reward\n1,2\n").has_value());
  EXPECT_FALSE(StatsCsvUpgraded("").has_value());
}

}  // namespace
}  // namespace mndq
