// mndq_learner --resume and mndq_eval on checkpoints: a damaged or foreign checkpoint stops
// with exit code 2 and says which; a good one evaluates.
#include <unistd.h>

#include <filesystem>

#include "common/run/run_files.h"
#include "common/transport/inproc_transport.h"
#include "common/util/files.h"
#include "gmock/gmock.h"
#include "gtest/gtest.h"
#include "learner/checkpoint.h"
#include "learner/learner.h"
#include "tests/tools/run_command.h"

namespace mndq {
namespace {

class CheckpointToolsTest : public testing::Test {
 protected:
  void SetUp() override {
    // One folder per test and process: ctest runs the tests of this file in parallel.
    dir_ = testing::TempDir() + "checkpoint_tools_test_" +
           testing::UnitTest::GetInstance()->current_test_info()->name() + "_" +
           std::to_string(getpid());
    std::filesystem::remove_all(dir_);
    std::filesystem::create_directories(dir_);
    const std::string path = MNDQ_SOURCE_DIR "/deploy/maps/scene2_10x10.txt";
    const std::string text = *ReadFile(path);
    const proto::RunConfig config = MakeRunConfig("mndq", 1, 10, 10, path, text,
                                                  ResolveParams(Params{}, *ParseMap(text, path)));
    ASSERT_TRUE(WriteJson(dir_ + "/config.json", config).ok());
    InprocBus bus;
    InprocTransport t(&bus, "tools");
    LearnerOptions o;
    o.run_id = "tools";
    o.checkpoint_path = dir_ + "/" + kCheckpointFile;
    auto learner = Learner::Create(config, &t, o);
    ASSERT_TRUE(learner.ok());
    ASSERT_TRUE((*learner)->WriteCheckpoint().ok());
  }
  std::string Checkpoint() const { return dir_ + "/" + kCheckpointFile; }

  std::string dir_;
};

TEST_F(CheckpointToolsTest, EvalWritesEvalJson) {
  const CommandResult r = RunCommand(
      std::string(MNDQ_BINARY_DIR "/bin/mndq_eval --episodes=5 --checkpoint=") + Checkpoint());
  EXPECT_EQ(r.exit_code, 0) << r.output;
  EXPECT_THAT(r.output, testing::HasSubstr("greedy evaluation, 5 episodes"));
  EXPECT_TRUE(std::filesystem::exists(dir_ + "/checkpoint_eval/eval.json"));
  // Issue 15: what it loaded, and the risk table as mndq_train writes it (tools/plot.py risk).
  EXPECT_THAT(r.output, testing::HasSubstr("map " MNDQ_SOURCE_DIR
                                           "/deploy/maps/scene2_10x10.txt: 10x10, 3 targets"));
  EXPECT_THAT(Slurp(dir_ + "/checkpoint_eval/risk.csv"),
              testing::StartsWith("dx,dy,state,max_q\n"));
  const CommandResult plot =
      RunCommand(std::string(MNDQ_BINARY_DIR "/bin/mndq_eval --episodes=2 --plot --checkpoint=") +
                 Checkpoint());
  EXPECT_EQ(plot.exit_code, 0) << plot.output;
  for (const char* png : {"/checkpoint_eval/trajectory.png", "/checkpoint_eval/risk.png"}) {
    EXPECT_GT(std::filesystem::file_size(dir_ + png), 1000u) << png << ": " << plot.output;
  }
}

TEST_F(CheckpointToolsTest, ADamagedCheckpointIsRefusedWithExitCode2) {
  std::string bytes = *ReadFile(Checkpoint());
  bytes[bytes.size() - 3] ^= 0x01;
  ASSERT_TRUE(WriteTextFile(Checkpoint(), bytes).ok());
  for (const std::string& command :
       {std::string(MNDQ_BINARY_DIR "/bin/mndq_learner --resume=") + dir_,
        std::string(MNDQ_BINARY_DIR "/bin/mndq_eval --checkpoint=") + Checkpoint()}) {
    const CommandResult r = RunCommand(command);
    EXPECT_EQ(r.exit_code, 2) << command << ": " << r.output;
    EXPECT_THAT(r.output, testing::HasSubstr("checkpoint.pb: checkpoint checksum mismatch"));
  }
  ASSERT_TRUE(WriteTextFile(Checkpoint(), bytes.substr(0, bytes.size() / 2)).ok());
  const CommandResult r =
      RunCommand(std::string(MNDQ_BINARY_DIR "/bin/mndq_learner --resume=") + dir_);
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_THAT(r.output, testing::HasSubstr("truncated checkpoint"));
}

TEST_F(CheckpointToolsTest, AForeignCheckpointIsRefusedWithExitCode2) {
  const CommandResult flag =
      RunCommand(std::string(MNDQ_BINARY_DIR "/bin/mndq_learner --resume=") + dir_ +
                 " --map=" MNDQ_SOURCE_DIR "/deploy/maps/scene1_10x10.txt");
  EXPECT_EQ(flag.exit_code, 2) << flag.output;
  EXPECT_THAT(flag.output, testing::HasSubstr("foreign checkpoint"));
  // The run folder says another map than the checkpoint holds.
  proto::RunConfig other;
  other.set_map_hash("0123456789abcdef");
  ASSERT_TRUE(WriteJson(dir_ + "/config.json", other).ok());
  const CommandResult folder =
      RunCommand(std::string(MNDQ_BINARY_DIR "/bin/mndq_learner --resume=") + dir_);
  EXPECT_EQ(folder.exit_code, 2) << folder.output;
  EXPECT_THAT(folder.output, testing::HasSubstr("foreign checkpoint: its map hash"));
  const CommandResult none =
      RunCommand(std::string(MNDQ_BINARY_DIR "/bin/mndq_eval --checkpoint=") + MNDQ_SOURCE_DIR
                 "/deploy/maps/scene1_10x10.txt");
  EXPECT_EQ(none.exit_code, 2);
  EXPECT_THAT(none.output, testing::HasSubstr("not an MNDQ checkpoint"));
}

}  // namespace
}  // namespace mndq
