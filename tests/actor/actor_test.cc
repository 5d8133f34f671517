// The actor over the in-process transport: it waits for a learner with a clear message, never
// goes back to an older table, and drops snapshots that are not valid.
#include "actor/actor.h"

#include <cmath>
#include <thread>

#include "common/inproc_transport.h"
#include "common/run_files.h"
#include "common/wire.h"
#include "gmock/gmock.h"
#include "gtest/gtest.h"

namespace mndq {
namespace {

proto::RunConfig Config() {
  const std::string path = MNDQ_SOURCE_DIR "/deploy/maps/scene2_10x10.txt";
  absl::StatusOr<std::string> text = ReadFile(path);
  absl::StatusOr<GridMap> map = ParseMap(*text, path);
  return MakeRunConfig("mndq", 1, 10, 10, path, *text, ResolveParams(Params{}, *map));
}

class ActorTest : public testing::Test {
 protected:
  ActorTest() : learner_side_(&bus_, "r"), actor_side_(&bus_, "r") {
    config_writer_ = std::move(*learner_side_.CreateWriter(Topic::kConfig));
    tables_writer_ = std::move(*learner_side_.CreateWriter(Topic::kTables));
    setup_ = std::move(*RunSetup::FromConfig(Config()));
  }
  void PublishConfig() {
    ASSERT_TRUE(config_writer_->Write({"r", kLearnerSender, 1, Config().SerializeAsString()},
                                      absl::Seconds(1)).ok());
  }
  void PublishTable(uint64_t version, double value, bool done = false, uint64_t epoch = 0) {
    AgentTables t(setup_->layout());
    t.main.values()[0] = value;
    ASSERT_TRUE(tables_writer_->Write({"r", kLearnerSender, version,
                                       EncodeSnapshot(t, {version, 0, done, 0, {}, epoch})},
                                      absl::Seconds(1)).ok());
  }
  std::unique_ptr<Actor> Connect() {
    ActorOptions o;
    o.run_id = "r";
    o.wait = absl::Milliseconds(500);
    auto a = Actor::Connect(&actor_side_, o, stop_);
    EXPECT_TRUE(a.ok()) << a.status();
    return a.ok() ? std::move(*a) : nullptr;
  }

  InprocBus bus_;
  InprocTransport learner_side_, actor_side_;
  std::unique_ptr<Writer> config_writer_, tables_writer_;
  std::unique_ptr<RunSetup> setup_;
  std::atomic<bool> stop_{false};
};

TEST_F(ActorTest, WithoutALearnerItGivesUpNamingTheRun) {
  ActorOptions o;
  o.run_id = "r";
  o.wait = absl::Milliseconds(200);
  auto a = Actor::Connect(&actor_side_, o, stop_);
  ASSERT_FALSE(a.ok());
  EXPECT_TRUE(absl::IsDeadlineExceeded(a.status()));
  EXPECT_THAT(std::string(a.status().message()), testing::HasSubstr("run id r"));
  EXPECT_THAT(std::string(a.status().message()), testing::HasSubstr("no learner answered"));
}

TEST_F(ActorTest, JoinsWithTheConfigurationAndTheNewestTable) {
  PublishConfig();
  PublishTable(1, 1.0);
  PublishTable(2, 2.0);
  std::unique_ptr<Actor> a = Connect();
  ASSERT_NE(a, nullptr);
  EXPECT_EQ(a->table_version(), 2u);
  EXPECT_EQ(a->config().map_hash(), Config().map_hash());
}

TEST_F(ActorTest, NeverGoesBackToAnOlderTableAndDropsBadOnes) {
  PublishConfig();
  PublishTable(5, 1.0);
  std::unique_ptr<Actor> a = Connect();
  ASSERT_NE(a, nullptr);
  PublishTable(3, 9.0);  // older: refused
  AgentTables nan(setup_->layout());
  nan.main.values()[1] = std::nan("");
  ASSERT_TRUE(tables_writer_->Write({"r", kLearnerSender, 9, EncodeSnapshot(nan, {9, 0, false, 0, {}})},
                                    absl::Seconds(1)).ok());
  ASSERT_TRUE(tables_writer_->Write({"r", kLearnerSender, 10, "not a snapshot"}, absl::Seconds(1)).ok());
  PublishTable(6, 1.0, /*done=*/true);
  ASSERT_TRUE(a->Run(stop_).ok());  // stops on "done"
  EXPECT_EQ(a->table_version(), 6u);
}

TEST_F(ActorTest, TakesTheTablesOfAResumedLearnerThoughTheirVersionIsLower) {
  PublishConfig();
  PublishTable(50, 1.0);
  std::unique_ptr<Actor> a = Connect();
  ASSERT_NE(a, nullptr);
  PublishTable(40, 2.0, /*done=*/true, /*epoch=*/1);  // resumed from an older checkpoint
  ASSERT_TRUE(a->Run(stop_).ok());                    // and its "done" stops the actor
  EXPECT_EQ(a->table_version(), 40u);
}

TEST_F(ActorTest, WhenNobodyReadsTransitionsItWaitsThenSaysTheLearnerIsGone) {
  PublishConfig();
  PublishTable(1, 0.0);
  ActorOptions o;
  o.run_id = "r";
  o.batch_size = 1;
  o.orphan_timeout = absl::Milliseconds(300);
  auto a = Actor::Connect(&actor_side_, o, stop_);
  ASSERT_TRUE(a.ok()) << a.status();
  // No learner reads the transitions topic here.
  const absl::Status s = (*a)->Run(stop_);
  EXPECT_TRUE(absl::IsUnavailable(s)) << s;
  EXPECT_THAT(std::string(s.message()), testing::HasSubstr("the learner of run r is gone"));
  EXPECT_EQ((*a)->counters().transitions_published, 0u);
}

TEST_F(ActorTest, PublishesOnlyWhileALearnerReads) {
  PublishConfig();
  PublishTable(1, 0.0);
  auto reader = std::move(*learner_side_.CreateReader(Topic::kTransitions));
  ActorOptions o;
  o.run_id = "r";
  o.batch_size = 8;
  auto a = Actor::Connect(&actor_side_, o, stop_);
  ASSERT_TRUE(a.ok());
  std::thread run([&] { EXPECT_TRUE((*a)->Run(stop_).ok()); });
  std::vector<Envelope> got;
  while (got.size() < 5) {
    reader->Wait(absl::Milliseconds(50));
    ASSERT_TRUE(reader->Take(&got, 100).ok());
  }
  PublishTable(2, 0.0, /*done=*/true);
  run.join();
  EXPECT_GE((*a)->counters().transitions_published, 40u);
}

}  // namespace
}  // namespace mndq
