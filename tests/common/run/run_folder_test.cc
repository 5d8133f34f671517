// The run folder (common/run/run_folder.h): the folder is made with its parents, each file
// lands under its name with its header, risk.csv only with a risk table, and the errors start
// with the folder or the file.
#include "common/run/run_folder.h"

#include <unistd.h>

#include <algorithm>
#include <filesystem>
#include <string>
#include <vector>

#include "absl/strings/str_replace.h"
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

// mndq_dashboard --run_dir reads stats.csv back: ParseStatsCsv gives the rows' stats, whose
// StatsCsv is the text again; an older file's rows come without the newer columns.
TEST(StatsCsvTest, ParsedBackItGivesTheSameRows) {
  std::vector<proto::Stats> stats(3);
  for (int i = 0; i < 3; ++i) {
    proto::Stats& s = stats[i];
    s.set_elapsed_s(0.5 * (i + 1));
    s.set_table_version(10 * i + 1);
    s.set_transitions_total(uint64_t{123456789012} * (i + 1));
    s.set_transitions_per_s(2.25e6);
    s.set_planning_updates_per_s(1.1e7);
    s.set_episodes_total(40 * i);
    s.set_mean_reward(-12.3456);
    s.set_mean_steps(87.5);
    s.set_mean_collisions(0.125);
    s.set_success_rate(0.9375);
    s.set_actors_alive(2);
    s.set_dropped_total(i);
    s.set_lost_total(0);
    s.set_epoch(i / 2);
    s.set_unix_time(1766188800.25 + i);
    if (i > 0) {  // the first row before any background evaluation
      proto::GreedyEval* g = s.mutable_eval();
      g->set_elapsed_s(0.4);
      g->set_table_version(9);
      g->set_episodes(20);
      g->set_success_rate(0.95);
      g->set_mean_collisions(0.05);
      g->set_mean_steps(60.5);
      g->set_mean_reward(3.25);
    }
  }
  const std::string text = StatsCsv(stats);
  absl::StatusOr<std::vector<proto::Stats>> parsed = ParseStatsCsv(text, "run/stats.csv");
  ASSERT_TRUE(parsed.ok()) << parsed.status();
  ASSERT_EQ(parsed->size(), 3u);
  EXPECT_EQ(StatsCsv(*parsed), text);
  EXPECT_FALSE((*parsed)[0].has_eval());
  EXPECT_EQ((*parsed)[2].transitions_total(), uint64_t{370370367036});
  // A file from before unix_time: its rows without it.
  const std::string header = StatsCsvHeader();
  const std::string old_header = header.substr(0, header.rfind(",unix_time")) + "\n";
  const std::string row = StatsCsvRow(stats[0]);
  parsed = ParseStatsCsv(old_header + row.substr(0, row.rfind(',')) + "\n", "old/stats.csv");
  ASSERT_TRUE(parsed.ok()) << parsed.status();
  ASSERT_EQ(parsed->size(), 1u);
  EXPECT_EQ((*parsed)[0].unix_time(), 0);
  EXPECT_EQ((*parsed)[0].table_version(), 1u);
}

TEST(StatsCsvTest, AMalformedFileIsRefusedNamingItsLineAndColumn) {
  const std::string header = StatsCsvHeader();
  proto::Stats s;
  s.set_elapsed_s(1);
  const std::string row = StatsCsvRow(s);  // "1.000,0,0,…"
  const auto refusal = [](const std::string& text) {
    absl::StatusOr<std::vector<proto::Stats>> got = ParseStatsCsv(text, "runs/x/stats.csv");
    return got.ok() ? std::string("accepted") : std::string(got.status().message());
  };
  EXPECT_THAT(refusal("episode,reward\n1,2\n"), StartsWith("runs/x/stats.csv:1: not the header"));
  EXPECT_THAT(refusal(header + row + "1.000,2\n"),
              StartsWith("runs/x/stats.csv:3: 2 fields, the header has 22"));
  EXPECT_THAT(refusal(header + "abc" + row.substr(row.find(','))),
              StartsWith("runs/x/stats.csv:2: column 1 (elapsed_s): \"abc\" is not a number"));
  EXPECT_THAT(refusal(header + "1.000,-3" + row.substr(row.find(",0,") + 2)),
              StartsWith("runs/x/stats.csv:2: column 2 (table_version): \"-3\" is not a count"));
  EXPECT_THAT(refusal(header + "1.000,2.5" + row.substr(row.find(",0,") + 2)),
              HasSubstr("\"2.5\" is not a count"));
  EXPECT_THAT(refusal(header + "nan" + row.substr(row.find(','))), HasSubstr("is not a number"));
  // Empty fields only where a row may have none (no evaluation yet, no unix_time).
  EXPECT_THAT(refusal(header + "," + row.substr(row.find(',') + 1)),
              HasSubstr("column 1 (elapsed_s): \"\" is not a number"));
  // A last row cut short as it was written (no '\n'): left out, the rows before it taken; and
  // a resumed learner's file goes on without it (StatsCsvUpgraded).
  absl::StatusOr<std::vector<proto::Stats>> cut =
      ParseStatsCsv(header + row + row.substr(0, 9), "runs/x/stats.csv");
  ASSERT_TRUE(cut.ok()) << cut.status();
  EXPECT_EQ(cut->size(), 1u);
  EXPECT_EQ(StatsCsvUpgraded(header + row + row.substr(0, 9)), header + row);
  // An evaluation's columns are all given or all empty (a half would make NaNs).
  proto::Stats evaluated = s;
  evaluated.mutable_eval()->set_episodes(20);
  std::string half = StatsCsvRow(evaluated);
  half.replace(half.rfind(",20,") + 1, 2, "");  // eval_episodes emptied
  EXPECT_THAT(refusal(header + half), HasSubstr("column 17 (eval_episodes): \"\" is not a number"));
  // Windows line ends, and a file made but not written yet.
  absl::StatusOr<std::vector<proto::Stats>> crlf =
      ParseStatsCsv(absl::StrReplaceAll(header + row + row, {{"\n", "\r\n"}}), "runs/x/stats.csv");
  ASSERT_TRUE(crlf.ok()) << crlf.status();
  EXPECT_EQ(crlf->size(), 2u);
  EXPECT_EQ(refusal(""), "accepted");
  EXPECT_EQ(refusal(header), "accepted");
  EXPECT_EQ(refusal(header + row), "accepted");
}

}  // namespace
}  // namespace mndq
