// Checkpoints: a bit-identical round trip, every kind of damage refused, and a resumed learner
// that goes on from where the run was.
#include "learner/checkpoint.h"
#include "common/util/files.h"

#include <unistd.h>

#include <algorithm>
#include <filesystem>
#include <thread>

#include "actor/actor.h"
#include "common/run/run_files.h"
#include "common/transport/inproc_transport.h"
#include "gmock/gmock.h"
#include "gtest/gtest.h"
#include "learner/learner.h"
#include "tests/common/test_config.h"

namespace mndq {
namespace {

proto::RunConfig Config(int episodes) { return TestConfig("scene2_10x10.txt", 3, episodes); }

// Trains `episodes` episodes with one in-process actor.
void Train(Learner& learner, InprocBus& bus, const std::string& run) {
  InprocTransport side(&bus, run);
  std::atomic<bool> stop{false};
  std::thread actor([&] {
    ActorOptions o;
    o.run_id = run;
    auto a = Actor::Connect(&side, o, stop);
    ASSERT_TRUE(a.ok()) << a.status();
    EXPECT_TRUE((*a)->Run(stop).ok());
  });
  ASSERT_TRUE(learner.Run(stop).ok());
  stop = true;
  actor.join();
}

class CheckpointTest : public testing::Test {
 protected:
  void SetUp() override {
    // One folder per test and process: ctest runs the tests of this file in parallel.
    dir_ = testing::TempDir() + "checkpoint_test_" +
           testing::UnitTest::GetInstance()->current_test_info()->name() + "_" +
           std::to_string(getpid());
    std::filesystem::remove_all(dir_);
    std::filesystem::create_directories(dir_);
    LearnerOptions o;
    o.run_id = "ck";
    o.max_episodes = 50;
    o.checkpoint_path = dir_ + "/" + kCheckpointFile;
    auto l = Learner::Create(Config(50), &transport_, o);
    ASSERT_TRUE(l.ok());
    learner_ = std::move(*l);
    Train(*learner_, bus_, "ck");
  }
  std::string Path() const { return dir_ + "/" + kCheckpointFile; }

  std::string dir_;
  InprocBus bus_;
  InprocTransport transport_{&bus_, "ck"};
  std::unique_ptr<Learner> learner_;
};

TEST_F(CheckpointTest, RoundTripIsBitIdentical) {
  absl::StatusOr<proto::Checkpoint> c = ReadCheckpointFile(Path());
  ASSERT_TRUE(c.ok()) << c.status();
  InprocBus bus;
  InprocTransport t(&bus, "ck");
  LearnerOptions o;
  o.run_id = "ck";
  auto resumed = Learner::Resume(*c, &t, o);
  ASSERT_TRUE(resumed.ok()) << resumed.status();
  EXPECT_EQ((*resumed)->tables().main.values(), learner_->tables().main.values());
  EXPECT_EQ((*resumed)->tables().risk.values(), learner_->tables().risk.values());
  // Q_e^j and the learned patrolman's Q_p too, and they hold something after 50 episodes.
  EXPECT_EQ((*resumed)->tables().risk_by_behaviour.values(),
            learner_->tables().risk_by_behaviour.values());
  EXPECT_EQ((*resumed)->tables().patrol.values(), learner_->tables().patrol.values());
  const std::vector<double>& q_p = learner_->tables().patrol.values();
  EXPECT_TRUE(std::any_of(q_p.begin(), q_p.end(), [](double v) { return v != 0; }));
  EXPECT_EQ((*resumed)->transitions_total(), learner_->transitions_total());
  EXPECT_EQ((*resumed)->episodes().size(), learner_->episodes().size());
  // The whole state, model and planning stream included, survives: a second checkpoint of
  // the resumed learner is the same message.
  proto::Checkpoint again = (*resumed)->MakeCheckpoint();
  EXPECT_EQ(again.epoch(), c->epoch() + 1);  // a resumed learner is the next epoch
  again.set_written_unix_ns(c->written_unix_ns());
  again.set_epoch(c->epoch());
  EXPECT_EQ(again.SerializeAsString(), c->SerializeAsString());
}

TEST_F(CheckpointTest, ResumeGoesOnFromTheVersionAndTheEpisodes) {
  absl::StatusOr<proto::Checkpoint> c = ReadCheckpointFile(Path());
  ASSERT_TRUE(c.ok());
  const uint64_t version = learner_->table_version();
  proto::Checkpoint more = *c;
  more.mutable_config()->set_episodes(90);
  InprocBus bus;
  InprocTransport t(&bus, "ck");
  LearnerOptions o;
  o.run_id = "ck";
  o.max_episodes = 90;
  auto resumed = Learner::Resume(more, &t, o);
  ASSERT_TRUE(resumed.ok());
  Train(**resumed, bus, "ck");
  EXPECT_GT((*resumed)->table_version(), version);
  EXPECT_EQ((*resumed)->episodes().size(), 90u);
  EXPECT_GT((*resumed)->transitions_total(), learner_->transitions_total());
}

TEST_F(CheckpointTest, RefusesDamageSayingWhich) {
  const std::string good = *ReadFile(Path());
  EXPECT_THAT(
      std::string(DecodeCheckpointFile(good.substr(0, good.size() - 10), "f").status().message()),
      testing::HasSubstr("truncated checkpoint"));
  EXPECT_THAT(std::string(DecodeCheckpointFile(good.substr(0, 20), "f").status().message()),
              testing::HasSubstr("truncated checkpoint"));
  std::string flipped = good;
  flipped[good.size() / 2] ^= 0x10;
  EXPECT_THAT(std::string(DecodeCheckpointFile(flipped, "f").status().message()),
              testing::HasSubstr("checksum mismatch"));
  EXPECT_THAT(std::string(DecodeCheckpointFile("R..E\n", "f").status().message()),
              testing::HasSubstr("not an MNDQ checkpoint"));
  EXPECT_THAT(std::string(DecodeCheckpointFile(good + "x", "f").status().message()),
              testing::HasSubstr("bytes after its payload"));
  // A checkpoint whose tables are another map's size is refused whole.
  proto::Checkpoint c = *DecodeCheckpointFile(good, "f");
  c.mutable_tables()->add_main(0.5);
  InprocBus bus;
  InprocTransport t(&bus, "ck");
  LearnerOptions o;
  o.run_id = "ck";
  EXPECT_THAT(std::string(Learner::Resume(c, &t, o).status().message()),
              testing::HasSubstr("does not fit its configuration"));
}

TEST_F(CheckpointTest, WritingReplacesTheFileWholeAndLeavesNoTemporary) {
  ASSERT_TRUE(learner_->WriteCheckpoint().ok());
  EXPECT_FALSE(std::filesystem::exists(Path() + ".tmp"));
  EXPECT_TRUE(ReadCheckpointFile(Path()).ok());
}

}  // namespace
}  // namespace mndq

namespace mndq {
namespace {

// mndq_learner's mode: the episodes stream out through on_episode; the checkpoint holds the
// count and the stats window only, so neither memory nor checkpoints grow with the run.
TEST(EpisodeStreamTest, CheckpointHoldsTheCountAndTheWindowOnly) {
  const std::string dir = testing::TempDir() + "episode_stream_" + std::to_string(getpid());
  std::filesystem::remove_all(dir);
  std::filesystem::create_directories(dir);
  InprocBus bus;
  InprocTransport t(&bus, "es");
  LearnerOptions o;
  o.run_id = "es";
  o.max_episodes = 60;
  o.stats_window = 10;
  o.keep_episode_log = false;
  o.checkpoint_path = dir + "/" + kCheckpointFile;
  EpisodesCsv csv;
  ASSERT_TRUE(csv.Open(dir + "/episodes.csv", true).ok());
  uint64_t streamed = 0, flushes = 0;
  o.on_episode = [&](const EpisodeLogRow& row) { csv.Append(++streamed, row.summary, row.actor); };
  o.before_checkpoint = [&] {
    ++flushes;
    EXPECT_TRUE(csv.Flush().ok());
  };
  auto l = Learner::Create(Config(60), &t, o);
  ASSERT_TRUE(l.ok()) << l.status();
  Train(**l, bus, "es");
  ASSERT_TRUE(csv.Close().ok());
  EXPECT_EQ(streamed, 60u);
  EXPECT_GE(flushes, 1u);
  EXPECT_TRUE((*l)->episodes().empty());
  EXPECT_EQ((*l)->episodes_total(), 60u);
  absl::StatusOr<proto::Checkpoint> c = ReadCheckpointFile(o.checkpoint_path);
  ASSERT_TRUE(c.ok()) << c.status();
  EXPECT_EQ(c->episodes_total(), 60u);
  EXPECT_EQ(c->episodes_size(), 10);

  // Resumed the same way, it counts on from 60 and its stats window is the checkpoint's.
  InprocBus bus2;
  InprocTransport t2(&bus2, "es");
  auto resumed = Learner::Resume(*c, &t2, o);
  ASSERT_TRUE(resumed.ok()) << resumed.status();
  EXPECT_EQ((*resumed)->episodes_total(), 60u);
  EXPECT_EQ((*resumed)->MakeStats(absl::Now()).window_episodes(), 10);
  // A learner that keeps the whole log refuses it: the log is not there.
  LearnerOptions keep = o;
  keep.keep_episode_log = true;
  InprocBus bus3;
  InprocTransport t3(&bus3, "es");
  auto refused = Learner::Resume(*c, &t3, keep);
  ASSERT_FALSE(refused.ok());
  EXPECT_THAT(refused.status().message(), testing::HasSubstr("last 10 of 60 episodes"));

  // episodes.csv reopened at the checkpoint's count drops rows written after it.
  EpisodesCsv again;
  ASSERT_TRUE(again.Reopen(dir + "/episodes.csv", true, 55).ok());
  again.Append(56, EpisodeSummary{}, 0);
  ASSERT_TRUE(again.Close().ok());
  const std::string text = *ReadFile(dir + "/episodes.csv");
  EXPECT_EQ(std::count(text.begin(), text.end(), '\n'), 57);         // header + 56
  EXPECT_FALSE(again.Reopen(dir + "/episodes.csv", true, 99).ok());  // fewer rows than counted
}

// A standby's episodes.csv begins after the episodes of the state it took (episode 501 here):
// reopened by the episode numbers, not by counting rows; a row cut short by a crash is dropped.
TEST(EpisodesCsvTest, AStandbysFileIsReopenedByEpisodeNumber) {
  const std::string dir = testing::TempDir() + "/standby_csv";
  std::filesystem::create_directories(dir);
  EpisodesCsv csv;
  ASSERT_TRUE(csv.Open(dir + "/episodes.csv", true).ok());
  for (uint64_t n = 501; n <= 510; ++n) csv.Append(n, EpisodeSummary{}, 1);
  ASSERT_TRUE(csv.Close().ok());
  ASSERT_TRUE(
      WriteFileAtomically(dir + "/cut.csv", *ReadFile(dir + "/episodes.csv") + "511,1,-3").ok());
  EpisodesCsv again;
  ASSERT_TRUE(again.Reopen(dir + "/episodes.csv", true, 505).ok());
  ASSERT_TRUE(again.Close().ok());
  std::string text = *ReadFile(dir + "/episodes.csv");
  EXPECT_EQ(std::count(text.begin(), text.end(), '\n'), 6);  // header + 501 … 505
  EXPECT_NE(text.find("\n505,"), std::string::npos);
  EXPECT_EQ(text.find("\n506,"), std::string::npos);
  EXPECT_FALSE(again.Reopen(dir + "/episodes.csv", true, 520).ok());  // stops short at 505
  ASSERT_TRUE(again.Reopen(dir + "/cut.csv", true, 510).ok());
  ASSERT_TRUE(again.Close().ok());
  text = *ReadFile(dir + "/cut.csv");
  EXPECT_EQ(text.find("511,"), std::string::npos);
}

}  // namespace
}  // namespace mndq
