// mndq_train end to end: the run folder's files and columns, and bad input stopping with a
// message that names the flag or file and exit code 2.
#include <unistd.h>
#include <cstdio>

#include <algorithm>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>

#include "gmock/gmock.h"
#include "gtest/gtest.h"
#include "tests/tools/run_command.h"

namespace {

mndq::CommandResult RunTrain(const std::string& args) {
  return mndq::RunCommand(std::string(MNDQ_BINARY_DIR "/bin/mndq_train ") + args);
}

using mndq::Slurp;

std::string TempDir(const std::string& name) { return mndq::FreshTestDir("mndq_train_test", name); }

const std::string kMap = "--map=" MNDQ_SOURCE_DIR "/deploy/maps/scene2_10x10.txt";

TEST(MndqTrainTest, WritesEveryRunFile) {
  const std::string out = TempDir("files");
  const mndq::CommandResult r = RunTrain(kMap + " --episodes=20 --eval_episodes=5 --out=" + out);
  ASSERT_EQ(r.exit_code, 0) << r.output;
  EXPECT_THAT(r.output, testing::HasSubstr("episode   20/20"));
  EXPECT_THAT(r.output, testing::HasSubstr("greedy evaluation, 5 episodes"));

  const std::string config = Slurp(out + "/config.json");
  for (const char* key :
       {"\"algo\": \"mndq\"", "\"seed\"", "\"map_path\"", "\"map_hash\"", "\"map_text\"",
        "\"alpha\": 0.1", "\"gamma\": 0.95", "\"planning_steps\": 5", "\"sensing_range\": 5",
        "\"max_steps\": 400", "\"stay_action\": true", "\"p_track\": 0.8",
        "\"patrolman\": \"learned\""}) {
    EXPECT_THAT(config, testing::HasSubstr(key));
  }
  const std::string episodes = Slurp(out + "/episodes.csv");
  EXPECT_EQ(episodes.substr(0, episodes.find('\n')),
            "episode,reward,steps,collisions,targets,success");
  EXPECT_EQ(std::count(episodes.begin(), episodes.end(), '\n'), 21);

  const std::string eval = Slurp(out + "/eval.json");
  for (const char* key : {"\"episodes\": 5", "\"success_rate\"", "\"mean_collisions\"",
                          "\"mean_steps\"", "\"mean_reward\"", "\"games\""}) {
    EXPECT_THAT(eval, testing::HasSubstr(key));
  }
  const std::string trajectory = Slurp(out + "/trajectory.csv");
  EXPECT_EQ(trajectory.substr(0, trajectory.find('\n')),
            "step,robot_x,robot_y,patrol_x,patrol_y,action,event,patrolman");
  EXPECT_THAT(trajectory, testing::HasSubstr("\n0,0,0,9,9,-,start,-\n"));
  // The patrolman's choice in every step: patrol, track, or - when it did not see the robot.
  int rows = 0, recorded = 0;
  for (size_t at = trajectory.find('\n'); at + 1 < trajectory.size();
       at = trajectory.find('\n', at + 1)) {
    const std::string line = trajectory.substr(at + 1, trajectory.find('\n', at + 1) - at - 1);
    ++rows;
    const std::string last = line.substr(line.rfind(',') + 1);
    recorded += last == "-" || last == "patrol" || last == "track";
  }
  EXPECT_GT(rows, 1);
  EXPECT_EQ(recorded, rows);
}

// Issue 15: a typo in a row (any letter is a target) trained silently; every tool that loads
// a map now says what it parsed.
TEST(MndqTrainTest, SaysWhatItParsedOfTheMap) {
  const std::string out = TempDir("map_line");
  std::filesystem::create_directories(out);
  std::string text = Slurp(MNDQ_SOURCE_DIR "/deploy/maps/scene2_10x10.txt");
  text.replace(text.find("R........."), 10, "R...x.....");
  const std::string map = out + "/typo.txt";
  std::ofstream(map) << text;
  const mndq::CommandResult r = RunTrain("--map=" + map + " --episodes=1 --out=" + out);
  ASSERT_EQ(r.exit_code, 0) << r.output;
  EXPECT_THAT(r.output, testing::HasSubstr("map " + map +
                                           ": 10x10, 4 targets (a b c x), 1 patrolman, 14 "
                                           "obstacles, R (0,0), E (9,9)"));
}

// Issue 15: --flagfile (gflags' format, read by the project's parser: a bad line exits 2
// naming it), and a run run again from its config.json by tools/rerun_flags.py: the same
// episodes, whatever became of its map file.
TEST(MndqTrainTest, ARunRunsAgainFromItsConfigJson) {
  const std::string first = TempDir("rerun_first"), again = TempDir("rerun_again");
  const mndq::CommandResult r = RunTrain(kMap +
                                         " --episodes=25 --seed=4 --alpha=0.2 "
                                         "--patrolman=scripted --out=" +
                                         first);
  ASSERT_EQ(r.exit_code, 0) << r.output;
  const mndq::CommandResult flags =
      mndq::RunCommand("/usr/bin/python3 " MNDQ_SOURCE_DIR "/tools/rerun_flags.py " + first +
                       "/config.json " + again);
  ASSERT_EQ(flags.exit_code, 0) << flags.output;
  EXPECT_THAT(Slurp(again + "/run.flags"), testing::HasSubstr("\n--alpha=0.2\n"));
  const mndq::CommandResult rerun =
      RunTrain("--flagfile=" + again + "/run.flags --out=" + again + "/run");
  ASSERT_EQ(rerun.exit_code, 0) << rerun.output;
  EXPECT_EQ(Slurp(again + "/run/episodes.csv"), Slurp(first + "/episodes.csv"));
  const mndq::CommandResult bad =
      mndq::RunCommand("/usr/bin/python3 " MNDQ_SOURCE_DIR "/tools/rerun_flags.py " + first +
                       "/episodes.csv " + again);
  EXPECT_EQ(bad.exit_code, 2) << bad.output;
  EXPECT_THAT(bad.output, testing::HasSubstr("episodes.csv: not JSON"));
}

TEST(MndqTrainTest, SameSeedSameRun) {
  const std::string a = TempDir("seed_a"), b = TempDir("seed_b");
  ASSERT_EQ(RunTrain(kMap + " --episodes=30 --eval_episodes=3 --seed=7 --out=" + a).exit_code, 0);
  ASSERT_EQ(RunTrain(kMap + " --episodes=30 --eval_episodes=3 --seed=7 --out=" + b).exit_code, 0);
  EXPECT_EQ(Slurp(a + "/episodes.csv"), Slurp(b + "/episodes.csv"));
  EXPECT_EQ(Slurp(a + "/trajectory.csv"), Slurp(b + "/trajectory.csv"));
}

TEST(MndqTrainTest, LockstepWithOneActorWritesTheSameFilesAsTheDirectRun) {
  const std::string a = TempDir("direct"), b = TempDir("lockstep");
  ASSERT_EQ(RunTrain(kMap + " --episodes=100 --eval_episodes=20 --out=" + a).exit_code, 0);
  const mndq::CommandResult r =
      RunTrain(kMap + " --episodes=100 --eval_episodes=20 --actors=1 --lockstep --out=" + b);
  ASSERT_EQ(r.exit_code, 0) << r.output;
  EXPECT_EQ(Slurp(a + "/episodes.csv"), Slurp(b + "/episodes.csv"));
  EXPECT_EQ(Slurp(a + "/eval.json"), Slurp(b + "/eval.json"));
  EXPECT_EQ(Slurp(a + "/trajectory.csv"), Slurp(b + "/trajectory.csv"));
}

TEST(MndqTrainTest, SingleProcessModeOverDds) {
  const std::string out = TempDir("dds");
  const mndq::CommandResult r = RunTrain(kMap +
                                         " --episodes=600 --eval_episodes=20 --actors=2 "
                                         "--transport=dds --out=" +
                                         out);
  ASSERT_EQ(r.exit_code, 0) << r.output;
  EXPECT_THAT(r.output, testing::HasSubstr("Cyclone DDS: 2 actors"));
  EXPECT_THAT(r.output, testing::HasSubstr(" 0 dropped, 0 lost"));
  const std::string episodes = Slurp(out + "/episodes.csv");
  EXPECT_EQ(std::count(episodes.begin(), episodes.end(), '\n'), 601);
}

TEST(MndqTrainTest, UntilQualityEndsTheRunWhenTheGreedyPolicyReachesTheBar) {
  const std::string out = TempDir("until");
  const mndq::CommandResult r = RunTrain(kMap +
                                         " --episodes=100000 --eval_episodes=20 --actors=1 "
                                         "--until_quality=0.9,0.1 --eval_interval_s=0.05 --out=" +
                                         out);
  ASSERT_EQ(r.exit_code, 0) << r.output;
  EXPECT_THAT(r.output, testing::HasSubstr("--until_quality reached, the run ended there"));
  const std::string episodes = Slurp(out + "/episodes.csv");
  EXPECT_LT(std::count(episodes.begin(), episodes.end(), '\n'), 100001);
}

TEST(MndqTrainTest, PlotRendersTheTrajectoryTheCurvesAndTheRiskContour) {
  const std::string out = TempDir("plot");
  const mndq::CommandResult r =
      RunTrain(kMap + " --episodes=30 --eval_episodes=2 --plot --out=" + out);
  ASSERT_EQ(r.exit_code, 0) << r.output;
  for (const char* name :
       {"trajectory.png", "curves.png", "risk.png", "trajectory.svg", "curves.svg", "risk.svg"}) {
    const std::string image = Slurp(out + "/" + name);
    EXPECT_GT(image.size(), 1000u) << name << ": " << r.output;
  }
  EXPECT_EQ(Slurp(out + "/trajectory.png").substr(0, 8), "\x89PNG\r\n\x1a\n");
}

struct BadInput {
  std::string args;
  std::string message;
};

class MndqTrainBadInputTest : public testing::TestWithParam<BadInput> {};

TEST_P(MndqTrainBadInputTest, StopsWithExitCode2AndNamesTheProblem) {
  const mndq::CommandResult r =
      RunTrain("--episodes=1 --out=" + TempDir("bad") + " " + GetParam().args);
  EXPECT_EQ(r.exit_code, 2) << r.output;
  EXPECT_THAT(r.output, testing::HasSubstr(GetParam().message));
}

INSTANTIATE_TEST_SUITE_P(
    Flags, MndqTrainBadInputTest,
    testing::Values(
        BadInput{"--map=/nonexistent/map.txt", "/nonexistent/map.txt: cannot open file"},
        BadInput{"--map=" MNDQ_SOURCE_DIR "/CMakeLists.txt",
                 "CMakeLists.txt:1:6: unknown character '_'"},
        BadInput{kMap + " --algo=sarsa", "--algo=sarsa: unknown algorithm"},
        BadInput{kMap + " --alpha=0", "--alpha=0: must be in (0, 1]"},
        BadInput{kMap + " --alpha=1.5", "--alpha=1.5: must be in (0, 1]"},
        BadInput{kMap + " --planning_steps=1001", "--planning_steps=1001: must be in [0, 1000]"},
        BadInput{kMap + " --gamma=-0.1", "--gamma=-0.1: must be in [0, 1]"},
        BadInput{kMap + " --epsilon=2", "--epsilon=2: must be in [0, 1]"},
        BadInput{kMap + " --planning_steps=-1", "--planning_steps=-1: must be in [0, 1000]"},
        BadInput{kMap + " --observation_radius=-1", "--observation_radius=-1"},
        BadInput{kMap + " --sensing_range=-2", "--sensing_range=-2"},
        // Found by wire_fuzzer (docs/testing.md "Fuzzing and sanitizers"): overflowed int before.
        BadInput{kMap + " --sensing_range=100000", "--sensing_range=100000: must be in [0, 128]"},
        BadInput{kMap + " --observation_radius=1e300", "--observation_radius=1e+300: must be"},
        BadInput{kMap + " --max_steps=-5", "--max_steps=-5"},
        BadInput{kMap + " --eval_episodes=-1", "--eval_episodes=-1: must be >= 0"},
        BadInput{kMap + " --episodes=-3", "--episodes=-3: must be >= 0"},
        BadInput{kMap + " --episodes=abc", "--episodes=abc: not a valid int32"},
        BadInput{kMap + " --no_such_flag=1", "unknown flag --no_such_flag"},
        BadInput{kMap + " stray", "unexpected argument 'stray'"},
        BadInput{kMap + " --actors=-1", "--actors=-1: must be >= 0"},
        BadInput{kMap + " --actors=2 --transport=tcp", "--transport=tcp: must be inproc or dds"},
        BadInput{kMap + " --actors=2 --lockstep", "--lockstep needs --actors=1"},
        BadInput{kMap + " --until_quality=0.9,0.1", "--until_quality needs --actors=N"},
        BadInput{kMap + " --eval_interval_s=1", "--eval_interval_s needs --actors=N"},
        BadInput{kMap + " --learner_threads=2", "--learner_threads needs --actors=N"},
        BadInput{kMap + " --actors=1 --learner_threads=0",
                 "--learner_threads=0: must be in [1, 256]"},
        BadInput{kMap + " --actors=1 --until_quality=0.9", "--until_quality=0.9: must be S,C"},
        BadInput{kMap + " --actors=1 --until_quality=2,0", "--until_quality=2,0: must be S,C"},
        BadInput{kMap + " --actors=1 --until_quality=0.9,0.1 --eval_interval_s=0",
                 "--until_quality=0.9,0.1: needs the background evaluation"},
        BadInput{kMap + " --actors=1 --eval_interval_s=-1", "--eval_interval_s=-1: must be in"},
        BadInput{kMap + " --actors=1 --eval_background_episodes=0",
                 "--eval_background_episodes=0: must be in [1, 100000]"}));

}  // namespace
