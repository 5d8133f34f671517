// mndq_experiment end to end on a small suite (2 seeds, 30 episodes, the 10×10 maps), and
// tools/plot.py on a fixture of its output.
#include <unistd.h>

#include <cctype>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <map>
#include <set>
#include <sstream>
#include <string>
#include <vector>

#include "absl/strings/str_split.h"
#include "gmock/gmock.h"
#include "gtest/gtest.h"
#include "tests/tools/run_command.h"

namespace {

using Row = std::map<std::string, std::string>;

std::string Slurp(const std::string& path) {
  std::ifstream in(path);
  std::stringstream s;
  s << in.rdbuf();
  return s.str();
}

std::vector<std::string> Lines(const std::string& text) {
  return absl::StrSplit(text, '\n', absl::SkipEmpty());
}

// The rows of a CSV file with a header, as column → value.
std::vector<Row> ReadCsv(const std::string& path, std::string* header) {
  const std::vector<std::string> lines = Lines(Slurp(path));
  std::vector<Row> rows;
  if (lines.empty()) return rows;
  *header = lines[0];
  const std::vector<std::string> names = absl::StrSplit(lines[0], ',');
  for (size_t i = 1; i < lines.size(); ++i) {
    const std::vector<std::string> values = absl::StrSplit(lines[i], ',');
    EXPECT_EQ(values.size(), names.size()) << path << " line " << i + 1;
    Row row;
    for (size_t c = 0; c < names.size() && c < values.size(); ++c) row[names[c]] = values[c];
    rows.push_back(row);
  }
  return rows;
}

std::string TempDir(const std::string& name) {
  const std::string dir =
      testing::TempDir() + "mndq_experiment_test_" + name + "_" + std::to_string(getpid());
  std::filesystem::remove_all(dir);
  return dir;
}

mndq::CommandResult RunExperiment(const std::string& args) {
  return mndq::RunCommand(
      std::string("cd " MNDQ_SOURCE_DIR " && " MNDQ_BINARY_DIR "/bin/mndq_experiment ") + args);
}

const std::string kSmall = "--suite=all --episodes=30 --sizes=10x10 --eval_episodes=5 ";
const std::vector<std::string> kMaps = {"scene1_10x10", "scene2_10x10"};
const std::vector<std::string> kCompared = {"mndq", "qlearning_mne", "dynaq", "qlearning", "ddpg"};
const std::vector<std::string> kAblation = {"mndq", "exp1", "exp2", "exp3"};

class MndqExperimentTest : public testing::Test {
 protected:
  static void SetUpTestSuite() {
    out_ = new std::string(TempDir("two_seeds"));
    const mndq::CommandResult r = RunExperiment(kSmall + "--seeds=2 --jobs=2 --out=" + *out_);
    ASSERT_EQ(r.exit_code, 0) << r.output;
    output_ = new std::string(r.output);
  }
  static std::string* out_;
  static std::string* output_;
};
std::string* MndqExperimentTest::out_ = nullptr;
std::string* MndqExperimentTest::output_ = nullptr;

TEST_F(MndqExperimentTest, CurvesHaveTheColumnsAndEveryEpisodeWithFiniteNumbers) {
  std::string header;
  const std::vector<Row> rows = ReadCsv(*out_ + "/curves.csv", &header);
  EXPECT_EQ(header,
            "suite,map,algo,episode,reward_mean,reward_std,steps_mean,steps_std,collisions_mean");
  // ablation on scene2_10x10 (4 algorithms), scene1 and scene2 on their map (5 each).
  EXPECT_EQ(rows.size(), (4u + 5u + 5u) * 30u);
  std::set<std::string> suites;
  for (const Row& row : rows) {
    suites.insert(row.at("suite"));
    for (const char* column :
         {"reward_mean", "reward_std", "steps_mean", "steps_std", "collisions_mean"}) {
      const double v = std::stod(row.at(column));
      EXPECT_TRUE(std::isfinite(v)) << column;
      if (std::string(column).find("std") != std::string::npos) {
        EXPECT_GE(v, 0) << column;
      }
    }
    const double steps = std::stod(row.at("steps_mean"));
    EXPECT_GE(steps, 1);
    EXPECT_LE(steps, 400);  // max_steps = 4·W·H
  }
  EXPECT_EQ(suites, (std::set<std::string>{"ablation", "scene1", "scene2"}));
}

TEST_F(MndqExperimentTest, Table2HasEveryMapAndAlgorithm) {
  std::string header;
  const std::vector<Row> rows = ReadCsv(*out_ + "/table2.csv", &header);
  EXPECT_EQ(header.substr(0, header.find(",collisions_min")),
            "map,algo,seeds,collisions_mean,collisions_std,success_rate,reward_mean,steps_mean");
  ASSERT_EQ(rows.size(), kMaps.size() * (kCompared.size() + 3));  // and exp1 exp2 exp3
  for (const Row& row : rows) {
    EXPECT_EQ(row.at("seeds"), "2");
    const double success = std::stod(row.at("success_rate"));
    EXPECT_GE(success, 0);
    EXPECT_LE(success, 1);
    EXPECT_TRUE(std::isfinite(std::stod(row.at("collisions_mean"))));
    // The spread over the seeds brackets the mean; bad seeds are counted among the seeds.
    const double lo = std::stod(row.at("collisions_min")), hi = std::stod(row.at("collisions_max"));
    const double mean = std::stod(row.at("collisions_mean"));
    EXPECT_LE(lo, std::stod(row.at("collisions_q1")));
    EXPECT_LE(std::stod(row.at("collisions_q1")), std::stod(row.at("collisions_median")));
    EXPECT_LE(std::stod(row.at("collisions_median")), std::stod(row.at("collisions_q3")));
    EXPECT_LE(std::stod(row.at("collisions_q3")), hi);
    EXPECT_LE(lo, mean + 1e-9);
    EXPECT_GE(hi, mean - 1e-9);
    EXPECT_GE(std::stoi(row.at("bad_seeds")), 0);
    EXPECT_LE(std::stoi(row.at("bad_seeds")), 2);
    EXPECT_LE(std::stod(row.at("train_reward_min")), std::stod(row.at("train_reward_last50")));
    EXPECT_GE(std::stod(row.at("train_reward_max")), std::stod(row.at("train_reward_last50")));
    // Only the MNE variants play the game.
    const bool game = row.at("algo") == "mndq" || row.at("algo") == "qlearning_mne";
    if (!game) {
      EXPECT_EQ(row.at("games"), "0") << row.at("algo");
    }
    const double mixed = std::stod(row.at("games_mixed_share"));
    EXPECT_GE(mixed, 0);
    EXPECT_LE(mixed, 1);
  }
  const std::string md = Slurp(*out_ + "/table2.md");
  EXPECT_THAT(md, testing::HasSubstr(
                      "| Scene | MNDQ | Dyna-Q | Q-learning | Q-learning with MNE policy | DDPG | "
                      "exp1 | exp2 | exp3 |"));
  EXPECT_THAT(md, testing::HasSubstr("| Scene 1 (10×10) |"));
  EXPECT_THAT(md, testing::HasSubstr("| Scene 2 (10×10) |"));
  EXPECT_THAT(*output_, testing::HasSubstr("| Scene 2 (10×10) |"));  // printed too
  EXPECT_THAT(md, testing::HasSubstr("Mean reward of the last 50 training episodes"));
  EXPECT_THAT(md, testing::HasSubstr("bad seeds"));
  EXPECT_THAT(md, testing::HasSubstr("The MNE game in the greedy evaluation"));
}

// The robustness suites: p_track and r_o sweeps and 20 generated maps, three algorithms each.
TEST_F(MndqExperimentTest, RobustnessHasTheSweepsAndTheGeneratedMaps) {
  std::string header;
  const std::vector<Row> rows = ReadCsv(*out_ + "/robustness.csv", &header);
  EXPECT_EQ(header.substr(0, header.find(",seeds")), "suite,map,condition,algo");
  std::set<std::string> conditions, generated, algos;
  for (const Row& row : rows) {
    algos.insert(row.at("algo"));
    if (row.at("suite") == "sweeps") {
      EXPECT_EQ(row.at("map"), "scene2_10x10");
      conditions.insert(row.at("condition"));
    } else {
      EXPECT_EQ(row.at("suite"), "generated");
      EXPECT_EQ(row.at("condition"), "");
      generated.insert(row.at("map"));
    }
    EXPECT_EQ(row.at("seeds"), "2");
    EXPECT_TRUE(std::isfinite(std::stod(row.at("train_reward_last50"))));
  }
  EXPECT_EQ(algos, (std::set<std::string>{"mndq", "exp1", "qlearning_mne"}));
  EXPECT_EQ(conditions.size(), 5u + 7u);  // p_track 0 … 1, r_o 2 … 8
  EXPECT_TRUE(conditions.count("p_track=0.5"));
  EXPECT_TRUE(conditions.count("observation_radius=8"));
  EXPECT_EQ(generated.size(), 20u);
  EXPECT_EQ(rows.size(), (12u + 20u) * 3u);
  const std::string md = Slurp(*out_ + "/robustness.md");
  EXPECT_THAT(md, testing::HasSubstr("| p_track=0.25 |"));
  EXPECT_THAT(md, testing::HasSubstr("| gen_20x20_s20 |"));
  EXPECT_THAT(md, testing::HasSubstr("| mean |"));
}

// risk.csv is written for the variants with Q_e only (DESIGN §7), as mndq_train does.
bool HasRiskTable(const std::string& algo) {
  return algo == "mndq" || algo == "exp1" || algo == "qlearning_mne";
}

TEST_F(MndqExperimentTest, ASeedOneRunFolderPerMapAndAlgorithm) {
  for (const std::string& map : kMaps) {
    for (const std::string& algo : kCompared) {
      const std::string dir = *out_ + "/seed1/" + map + "/" + algo;
      for (const char* file : {"config.json", "episodes.csv", "eval.json", "trajectory.csv"}) {
        EXPECT_TRUE(std::filesystem::exists(dir + "/" + file)) << dir << "/" << file;
      }
      EXPECT_EQ(std::filesystem::exists(dir + "/risk.csv"), HasRiskTable(algo)) << dir;
      // Fig. 7's value maps: the layered variants only.
      EXPECT_EQ(std::filesystem::exists(dir + "/values.csv"),
                algo == "mndq" || algo == "qlearning_mne")
          << dir;
    }
  }
  for (const std::string& algo : kAblation) {
    const std::string dir = *out_ + "/seed1/scene2_10x10/" + algo;
    EXPECT_TRUE(std::filesystem::exists(dir + "/trajectory.csv"));
    EXPECT_EQ(std::filesystem::exists(dir + "/risk.csv"), HasRiskTable(algo)) << dir;
  }
}

// Every map has targets a b c: a successful episode collected all three.
TEST_F(MndqExperimentTest, ASuccessImpliesEveryTargetCollected) {
  int successes = 0;
  for (const std::string& map : kMaps) {
    for (const std::string& algo : kCompared) {
      std::string header;
      for (const Row& row :
           ReadCsv(*out_ + "/seed1/" + map + "/" + algo + "/episodes.csv", &header)) {
        if (row.at("success") == "1") {
          ++successes;
          EXPECT_EQ(row.at("targets"), "3")
              << map << " " << algo << " episode " << row.at("episode");
        }
      }
      const std::vector<std::string> trajectory =
          Lines(Slurp(*out_ + "/seed1/" + map + "/" + algo + "/trajectory.csv"));
      ASSERT_FALSE(trajectory.empty());
      if (trajectory.back().find("success") != std::string::npos) {
        std::string all;
        for (const std::string& line : trajectory) all += line;
        for (const char* t : {"target:a", "target:b", "target:c"}) {
          EXPECT_THAT(all, testing::HasSubstr(t)) << map << " " << algo;
        }
      }
    }
  }
  EXPECT_GT(successes, 0);  // the check above ran on something
}

// An earlier experiment's folder is refused, not mixed into (its seed1/ and plots/ would stay).
TEST_F(MndqExperimentTest, AFolderWithAnExperimentInItIsRefused) {
  const mndq::CommandResult r = RunExperiment(kSmall + "--seeds=1 --out=" + *out_);
  EXPECT_EQ(r.exit_code, 2) << r.output;
  EXPECT_THAT(r.output, testing::HasSubstr("--out=" + *out_ + ": the folder holds files already"));
  EXPECT_TRUE(std::filesystem::exists(*out_ + "/seed1/scene2_10x10/mndq/trajectory.csv"));
}

TEST_F(MndqExperimentTest, OneSeedHasZeroStdAndTheSameRunsWhateverTheJobs) {
  const std::string one = TempDir("one_seed");
  const mndq::CommandResult r = RunExperiment(kSmall + "--seeds=1 --jobs=1 --out=" + one);
  ASSERT_EQ(r.exit_code, 0) << r.output;
  std::string header;
  const std::vector<Row> rows = ReadCsv(one + "/curves.csv", &header);
  ASSERT_FALSE(rows.empty());
  for (const Row& row : rows) {
    EXPECT_EQ(std::stod(row.at("reward_std")), 0);
    EXPECT_EQ(std::stod(row.at("steps_std")), 0);
  }
  // Seed 1 of the 2-seed, 2-job run is the same run as this 1-job run: same files.
  for (const std::string& map : kMaps) {
    for (const std::string& algo : kCompared) {
      const std::string rel = "/seed1/" + map + "/" + algo + "/episodes.csv";
      EXPECT_EQ(Slurp(one + rel), Slurp(*out_ + rel)) << rel;
    }
  }
}

TEST_F(MndqExperimentTest, PlotRendersTheExperiment) {
  const mndq::CommandResult r = mndq::RunCommand(
      std::string("/usr/bin/python3 " MNDQ_SOURCE_DIR "/tools/plot.py experiment ") + *out_);
  ASSERT_EQ(r.exit_code, 0) << r.output;
  for (const char* name : {"curves_ablation_scene2_10x10.png", "curves_scene1_scene1_10x10.png",
                           "curves_scene2_scene2_10x10.png", "trajectories_scene2_10x10.png"}) {
    const std::string image = Slurp(*out_ + "/plots/" + name);
    EXPECT_GT(image.size(), 1000u) << name;
    EXPECT_EQ(image.substr(0, 8), "\x89PNG\r\n\x1a\n") << name;
  }
  EXPECT_GT(Slurp(*out_ + "/seed1/scene2_10x10/mndq/risk.png").size(), 1000u);
}

// Issue 15: --suite=table2 --plot said "plotting failed ... is python3-matplotlib installed?",
// exited 0 and "plots in plots/" with none (its curves.csv has no rows). Each suite plots what
// it has; a plot that fails says plot.py's reason and exits 1.
TEST(MndqExperimentPlotTest, Table2PlotsItsSeedOneRuns) {
  const std::string out = TempDir("table2_plot");
  const mndq::CommandResult r = RunExperiment(
      "--suite=table2 --seeds=1 --episodes=5 --sizes=10x10 --eval_episodes=2 --plot --out=" + out);
  ASSERT_EQ(r.exit_code, 0) << r.output;
  EXPECT_THAT(r.output, testing::HasSubstr("plots in plots/"));
  EXPECT_GT(Slurp(out + "/plots/trajectories_scene2_10x10.png").size(), 1000u) << r.output;
}

TEST(MndqExperimentPlotTest, AFailedPlotExitsOneWithPlotPysReason) {
  const std::string out = TempDir("failed_plot");
  const std::string fake = TempDir("no_matplotlib");
  std::filesystem::create_directories(fake + "/matplotlib");
  std::ofstream(fake + "/matplotlib/__init__.py") << "raise ImportError('not here')\n";
  const mndq::CommandResult r =
      mndq::RunCommand("cd " MNDQ_SOURCE_DIR " && PYTHONPATH=" + fake +
                       " " MNDQ_BINARY_DIR
                       "/bin/mndq_experiment --suite=scene2 --seeds=1 --episodes=5 --sizes=10x10 "
                       "--eval_episodes=2 --plot --out=" +
                       out);
  EXPECT_EQ(r.exit_code, 1) << r.output;
  EXPECT_THAT(r.output, testing::HasSubstr("python3-matplotlib is not installed"));
  EXPECT_THAT(r.output, testing::Not(testing::HasSubstr("plots in plots/")));
  EXPECT_TRUE(std::filesystem::exists(out + "/curves.csv"));  // the results are written
}

// The plotting tool on the committed fixture (tests/tools/fixtures/experiment).
TEST(PlotToolTest, RendersTheFixtureIntoPngs) {
  const std::string dir = TempDir("fixture");
  std::filesystem::copy(MNDQ_SOURCE_DIR "/tests/tools/fixtures/experiment", dir,
                        std::filesystem::copy_options::recursive);
  const mndq::CommandResult r = mndq::RunCommand(
      std::string("/usr/bin/python3 " MNDQ_SOURCE_DIR "/tools/plot.py experiment ") + dir);
  ASSERT_EQ(r.exit_code, 0) << r.output;
  for (const std::string& path :
       {dir + "/plots/curves_scene2_scene2_10x10.png",
        dir + "/plots/curves_scene2_scene2_10x10.svg", dir + "/plots/trajectories_scene2_10x10.png",
        dir + "/seed1/scene2_10x10/mndq/trajectory.png", dir + "/seed1/scene2_10x10/mndq/risk.png",
        dir + "/seed1/scene2_10x10/ddpg/trajectory.png"}) {
    EXPECT_GT(Slurp(path).size(), 1000u) << path;
  }
  EXPECT_FALSE(std::filesystem::exists(dir + "/seed1/scene2_10x10/ddpg/risk.png"));
}

TEST(PlotToolTest, AMissingFileIsAClearError) {
  const mndq::CommandResult r = mndq::RunCommand(
      std::string("/usr/bin/python3 " MNDQ_SOURCE_DIR "/tools/plot.py risk ") + testing::TempDir());
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_THAT(r.output, testing::HasSubstr("risk.csv"));
}

struct BadFlag {
  std::string args;
  std::string message;
};
class MndqExperimentBadFlagTest : public testing::TestWithParam<BadFlag> {};

TEST_P(MndqExperimentBadFlagTest, ExitsTwoNamingTheFlag) {
  const mndq::CommandResult r = RunExperiment("--out=" + TempDir("bad") + " " + GetParam().args);
  EXPECT_EQ(r.exit_code, 2) << r.output;
  EXPECT_THAT(r.output, testing::HasSubstr(GetParam().message));
}

INSTANTIATE_TEST_SUITE_P(Flags, MndqExperimentBadFlagTest,
                         testing::Values(BadFlag{"--suite=fig99", "--suite=fig99"},
                                         BadFlag{"--seeds=0", "--seeds=0"},
                                         BadFlag{"--sizes=30x30", "--sizes=30x30"},
                                         BadFlag{"--map=deploy/maps/scene1_10x10.txt", "--map"},
                                         BadFlag{"--maps_dir=/nonexistent", "--maps_dir"},
                                         BadFlag{"--alpha=2", "--alpha=2"},
                                         BadFlag{"--ddpg_batch=0", "--ddpg_batch"},
                                         BadFlag{"--no_such_flag", "no_such_flag"}),
                         [](const testing::TestParamInfo<BadFlag>& info) {
                           std::string name;
                           for (char c : info.param.args) {
                             if (std::isalnum(static_cast<unsigned char>(c))) name += c;
                             if (c == '=') break;
                           }
                           return name + std::to_string(info.index);
                         });

}  // namespace
