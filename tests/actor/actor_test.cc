// The actor over the in-process transport: it waits for a learner with a clear message, never
// goes back to an older table, and drops snapshots that are not valid.
#include "actor/actor.h"

#include <atomic>
#include <cmath>
#include <thread>

#include "common/run/run_files.h"
#include "common/transport/inproc_transport.h"
#include "common/wire/table_delta.h"
#include "common/wire/wire.h"
#include "gmock/gmock.h"
#include "gtest/gtest.h"
#include "tests/common/test_config.h"

namespace mndq {
namespace {

proto::RunConfig Config() { return TestConfig(); }
std::string Name(DropReason reason) { return std::string(DropReasonName(reason)); }

class ActorTest : public testing::Test {
 protected:
  ActorTest() : learner_side_(&bus_, "r"), actor_side_(&bus_, "r") {
    config_writer_ = std::move(*learner_side_.CreateWriter(Topic::kConfig));
    tables_writer_ = std::move(*learner_side_.CreateWriter(Topic::kTables));
    setup_ = std::move(*RunSetup::FromConfig(Config()));
  }
  void PublishConfig() {
    ASSERT_TRUE(
        config_writer_
            ->Write({"r", kLearnerSender, 1, Config().SerializeAsString()}, absl::Seconds(1))
            .ok());
  }
  void PublishTable(uint64_t version, double value, bool done = false, uint64_t epoch = 0) {
    AgentTables t(setup_->layout());
    t.main.values()[0] = value;
    ASSERT_TRUE(tables_writer_
                    ->Write({"r", kLearnerSender, version,
                             EncodeSnapshot(t, {.version = version, .done = done, .epoch = epoch})},
                            absl::Seconds(1))
                    .ok());
  }
  std::unique_ptr<Actor> Connect() {
    ActorOptions o;
    o.run_id = "r";
    o.wait = absl::Milliseconds(500);
    auto a = Actor::Connect(&actor_side_, o, stop_);
    EXPECT_TRUE(a.ok()) << a.status();
    return a.ok() ? std::move(*a) : nullptr;
  }

  // A connected actor that sends batches of 8 transitions, and a reader of them.
  std::unique_ptr<Actor> ConnectReading(std::unique_ptr<Reader>* transitions) {
    *transitions = std::move(*learner_side_.CreateReader(Topic::kTransitions));
    ActorOptions o;
    o.run_id = "r";
    o.batch_size = 8;
    // No learner acknowledges these batches: without this the actor stops sending (flow
    // control) after 128, and a drop it counts later is never reported.
    o.max_in_flight = 1 << 30;
    auto a = Actor::Connect(&actor_side_, o, stop_);
    EXPECT_TRUE(a.ok()) << a.status();
    return a.ok() ? std::move(*a) : nullptr;
  }
  // Each batch carries the actor's drop counts: takes batches until one counts `reason` at
  // least `count` times.
  void WaitForReport(Reader* transitions, DropReason reason, uint64_t count = 1) {
    DecodedBatch batch;
    std::vector<Envelope> got;
    while (batch.dropped[std::string(DropReasonName(reason))] < count) {
      transitions->Wait(absl::Milliseconds(50));
      got.clear();
      ASSERT_TRUE(transitions->Take(&got, 100).ok());
      for (const Envelope& e : got) {
        DropReason why = DropReason::kDecode;
        ASSERT_TRUE(DecodeBatch(e.payload, setup_->map(), setup_->params(), setup_->layout(),
                                &batch, &why));
      }
    }
  }

  InprocBus bus_;
  InprocTransport learner_side_, actor_side_;
  std::unique_ptr<Writer> config_writer_, tables_writer_;
  std::unique_ptr<RunSetup> setup_;
  std::atomic<bool> stop_{false};
};

// Deltas (common/wire/table_delta.h): applied to exactly the version they are from, so the
// actor never holds a mix of versions; one that comes before its base waits for it.
TEST_F(ActorTest, AppliesDeltasToTheirBaseOnlyAndKeepsTheOnesAhead) {
  PublishConfig();
  PublishTable(5, 1.0);
  std::unique_ptr<Actor> a = Connect();
  ASSERT_NE(a, nullptr);
  AgentTables learner(setup_->layout());
  learner.main.values()[0] = 1.0;
  DeltaEncoder encoder(setup_->layout());
  encoder.Keyframe(learner);
  uint64_t delta_seq = 0;
  std::unique_ptr<Writer> deltas = std::move(*learner_side_.CreateWriter(Topic::kTableDeltas));
  auto publish = [&](const std::string& payload) {
    ASSERT_TRUE(deltas->Write({"r", kLearnerSender, ++delta_seq, payload}, absl::Seconds(1)).ok());
  };
  size_t rows = 0;
  learner.main.values()[3] = 3.0;
  learner.risk.values()[1] = -1.0;
  publish(encoder.Encode(learner, {.version = 6}, &rows));
  EXPECT_TRUE(a->PollTables());
  EXPECT_EQ(a->table_version(), 6u);
  EXPECT_EQ(a->tables().main.values(), learner.main.values());
  EXPECT_EQ(a->tables().risk.values(), learner.risk.values());

  // 7 -> 8 comes before 6 -> 7: it waits, then both go in, in turn.
  learner.main.values()[4] = 4.0;
  const std::string to7 = encoder.Encode(learner, {.version = 7}, &rows);
  learner.main.values()[5] = 5.0;
  publish(encoder.Encode(learner, {.version = 8}, &rows));
  EXPECT_FALSE(a->PollTables());
  EXPECT_EQ(a->table_version(), 6u);
  EXPECT_EQ(a->tables().main.values()[4], 0.0);
  EXPECT_EQ(a->tables().main.values()[5], 0.0);
  publish(to7);
  EXPECT_TRUE(a->PollTables());
  EXPECT_EQ(a->table_version(), 8u);
  EXPECT_EQ(a->tables().main.values(), learner.main.values());
  EXPECT_EQ(a->counters().deltas, 3u);

  // A malformed delta of the version held is dropped, whole.
  proto::TableDelta bad;
  ASSERT_TRUE(bad.ParseFromString(encoder.Encode(learner, {.version = 9}, &rows)));
  proto::DeltaRows* r = bad.add_tables();
  r->set_table(1);
  r->add_rows(0);
  for (int i = 0; i < learner.risk.actions(); ++i) r->add_values(i == 2 ? std::nan("") : 9.0);
  publish(bad.SerializeAsString());
  EXPECT_FALSE(a->PollTables());
  EXPECT_EQ(a->table_version(), 8u);
  EXPECT_EQ(a->tables().risk.values()[0], 0.0);
  EXPECT_EQ(a->counters().dropped.at(Name(DropReason::kNonFinite)), 1u);

  // Version 9 never arrives; 9 -> 10 waits for it until the keyframe of version 11 passes it.
  learner.main.values()[6] = 6.0;
  publish(encoder.Encode(learner, {.version = 10}, &rows));
  EXPECT_FALSE(a->PollTables());
  EXPECT_EQ(a->table_version(), 8u);
  EXPECT_EQ(a->tables().main.values()[6], 0.0);
  AgentTables t(setup_->layout());
  t.main.values() = learner.main.values();
  ASSERT_TRUE(
      tables_writer_
          ->Write({"r", kLearnerSender, 100, EncodeSnapshot(t, {.version = 11})}, absl::Seconds(1))
          .ok());
  encoder.Keyframe(t);
  learner = t;
  // A delta from that keyframe, taken in the same poll: both, keyframe first.
  learner.main.values()[7] = 7.0;
  publish(encoder.Encode(learner, {.version = 12}, &rows));
  EXPECT_TRUE(a->PollTables());
  EXPECT_EQ(a->table_version(), 12u);
  EXPECT_EQ(a->tables().main.values(), learner.main.values());
  EXPECT_EQ(a->counters().keyframes, 2u);
  EXPECT_EQ(a->counters().deltas, 4u);
  EXPECT_EQ(a->counters().deltas_unused, 1u);

  // A delta of another epoch is not applied to these tables.
  learner.main.values()[8] = 8.0;
  publish(encoder.Encode(learner, {.version = 13, .epoch = 1}, &rows));
  EXPECT_FALSE(a->PollTables());
  EXPECT_EQ(a->table_version(), 12u);
  EXPECT_EQ(a->tables().main.values()[8], 0.0);
}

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
  ASSERT_TRUE(
      tables_writer_
          ->Write({"r", kLearnerSender, 9, EncodeSnapshot(nan, {.version = 9})}, absl::Seconds(1))
          .ok());
  ASSERT_TRUE(
      tables_writer_->Write({"r", kLearnerSender, 10, "not a snapshot"}, absl::Seconds(1)).ok());
  PublishTable(6, 1.0, /*done=*/true);
  ASSERT_TRUE(a->Run(stop_).ok());  // stops on "done"
  EXPECT_EQ(a->table_version(), 6u);
}

TEST_F(ActorTest, DropsTablesNotFromTheLearnerOrFarAheadAndCountsThem) {
  PublishConfig();
  PublishTable(5, 1.0);
  std::unique_ptr<Reader> reader;
  std::unique_ptr<Actor> a = ConnectReading(&reader);
  ASSERT_NE(a, nullptr);
  std::thread run([&] { EXPECT_TRUE(a->Run(stop_).ok()); });
  // Another sender (an actor's id), and a version or an epoch far ahead: if taken, every table
  // of the real learner after it would be "older". Each "done": taken, it would stop the actor.
  AgentTables t(setup_->layout());
  auto rogue = std::move(*learner_side_.CreateWriter(Topic::kTables));
  ASSERT_TRUE(
      rogue->Write({"r", 3, 1, EncodeSnapshot(t, {.version = 100, .done = true})}, absl::Seconds(1))
          .ok());
  WaitForReport(reader.get(), DropReason::kSender);
  PublishTable(6 + kMaxVersionJump, 7.0, /*done=*/true);
  WaitForReport(reader.get(), DropReason::kSequence);
  PublishTable(1, 7.0, /*done=*/true, /*epoch=*/kMaxEpochJump + 1);
  WaitForReport(reader.get(), DropReason::kSequence, 2);
  PublishTable(4, 7.0, /*done=*/true);
  WaitForReport(reader.get(), DropReason::kStale);
  PublishTable(7, 2.0, /*done=*/true);
  run.join();  // stops on the real "done"
  EXPECT_EQ(a->table_version(), 7u);
  EXPECT_EQ(a->counters().dropped.at(Name(DropReason::kSender)), 1u);
  EXPECT_EQ(a->counters().dropped.at(Name(DropReason::kSequence)), 2u);
  EXPECT_EQ(a->counters().dropped.at(Name(DropReason::kStale)), 1u);
}

TEST_F(ActorTest, CountsConfigurationsThatAreNotTheRunsOwn) {
  PublishConfig();
  PublishTable(1, 0.0);
  std::unique_ptr<Reader> reader;
  std::unique_ptr<Actor> a = ConnectReading(&reader);
  ASSERT_NE(a, nullptr);
  proto::RunConfig other = Config();
  other.set_seed(99);  // valid, but not this run's
  proto::RunConfig nan = Config();
  nan.mutable_params()->set_alpha(std::nan(""));
  auto rogue = std::move(*learner_side_.CreateWriter(Topic::kConfig));
  ASSERT_TRUE(rogue->Write({"r", 7, 1, Config().SerializeAsString()}, absl::Seconds(1)).ok());
  PublishConfig();  // the learner's own, again (a resumed learner): not a drop
  ASSERT_TRUE(
      config_writer_->Write({"r", kLearnerSender, 2, other.SerializeAsString()}, absl::Seconds(1))
          .ok());
  std::thread run([&] { EXPECT_TRUE(a->Run(stop_).ok()); });
  WaitForReport(reader.get(), DropReason::kConflict);
  ASSERT_TRUE(
      config_writer_->Write({"r", kLearnerSender, 3, nan.SerializeAsString()}, absl::Seconds(1))
          .ok());
  WaitForReport(reader.get(), DropReason::kRange);
  PublishTable(2, 0.0, /*done=*/true);
  run.join();
  EXPECT_EQ(a->counters().dropped.at(Name(DropReason::kSender)), 1u);
  EXPECT_EQ(a->counters().dropped.at(Name(DropReason::kConflict)), 1u);
  EXPECT_EQ(a->counters().dropped.at(Name(DropReason::kRange)), 1u);
  EXPECT_EQ(a->config().seed(), 1u);  // it still trains with the run's configuration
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

// issue 11: a rogue learner with epoch + 1 took the actors within 1 s, and after it left every
// real snapshot was refused as stale; one forged "done" stopped every actor. An actor follows
// the learner whose configuration it took, while that one is alive.
TEST_F(ActorTest, FollowsItsLearnerAndNoOtherWhileItIsAlive) {
  PublishConfig();
  PublishTable(1, 1.0);
  std::unique_ptr<Reader> reader;
  std::unique_ptr<Actor> a = ConnectReading(&reader);
  ASSERT_NE(a, nullptr);
  std::thread run([&] { EXPECT_TRUE(a->Run(stop_).ok()); });
  InprocTransport rogue(&bus_, "r");
  auto rogue_config = rogue.CreateWriter(Topic::kConfig);
  auto rogue_tables = rogue.CreateWriter(Topic::kTables);
  ASSERT_TRUE(rogue_config.ok() && rogue_tables.ok());
  // The run's own configuration, then a newer epoch's tables that say "done".
  ASSERT_TRUE((*rogue_config)
                  ->Write({"r", kLearnerSender, 1, Config().SerializeAsString()}, absl::Seconds(1))
                  .ok());
  AgentTables t(setup_->layout());
  ASSERT_TRUE((*rogue_tables)
                  ->Write({"r", kLearnerSender, 7,
                           EncodeSnapshot(t, {.version = 100, .done = true, .epoch = 5})},
                          absl::Seconds(1))
                  .ok());
  WaitForReport(reader.get(), DropReason::kForeign);
  PublishTable(2, 2.0);  // the real learner goes on, and is followed
  PublishTable(3, 3.0, /*done=*/true);
  run.join();
  EXPECT_EQ(a->table_version(), 3u);
  EXPECT_GE(a->counters().dropped.at(Name(DropReason::kForeign)), 1u);
}

// When the learner followed is gone, the actor follows a live one that publishes the run's
// configuration (a resumed learner), and takes its tables.
TEST_F(ActorTest, FollowsALearnerThatResumesTheRunWhenItsOwnIsGone) {
  PublishConfig();
  PublishTable(10, 1.0);
  std::unique_ptr<Reader> reader;
  std::unique_ptr<Actor> a = ConnectReading(&reader);
  ASSERT_NE(a, nullptr);
  absl::Status result;
  std::atomic<bool> finished{false};
  std::thread run([&] {
    result = a->Run(stop_);
    finished = true;
  });
  config_writer_.reset();  // the learner's process goes (its reader stays: someone reads)
  tables_writer_.reset();
  InprocTransport resumed(&bus_, "r");
  auto config = resumed.CreateWriter(Topic::kConfig);
  auto tables = resumed.CreateWriter(Topic::kTables);
  ASSERT_TRUE(config.ok() && tables.ok());
  ASSERT_TRUE((*config)
                  ->Write({"r", kLearnerSender, 1, Config().SerializeAsString()}, absl::Seconds(1))
                  .ok());
  AgentTables t(setup_->layout());
  ASSERT_TRUE((*tables)
                  ->Write({"r", kLearnerSender, 1,
                           EncodeSnapshot(t, {.version = 4, .done = true, .epoch = 1})},
                          absl::Seconds(1))
                  .ok());
  // Its "done" ends the run; the actor is read only after its thread is.
  for (const absl::Time deadline = absl::Now() + absl::Seconds(10);
       !finished && absl::Now() < deadline;) {
    absl::SleepFor(absl::Milliseconds(20));
  }
  stop_ = true;  // should it still wait: end it
  run.join();
  EXPECT_TRUE(result.ok()) << result;
  EXPECT_EQ(a->table_version(), 4u);
}

// A reader of the transitions that is not the learner's is reported in every batch (without
// DDS Security such a reader, if it never reads, holds the actor's writes).
TEST_F(ActorTest, ReportsReadersOfItsTransitionsThatAreNotTheLearners) {
  PublishConfig();
  PublishTable(1, 0.0);
  InprocTransport stranger(&bus_, "r");
  std::unique_ptr<Reader> strangers_reader = std::move(*stranger.CreateReader(Topic::kTransitions));
  std::unique_ptr<Reader> reader;
  std::unique_ptr<Actor> a = ConnectReading(&reader);
  ASSERT_NE(a, nullptr);
  std::thread run([&] { EXPECT_TRUE(a->Run(stop_).ok()); });
  DecodedBatch batch;
  std::vector<Envelope> got;
  for (const absl::Time deadline = absl::Now() + absl::Seconds(10);
       batch.foreign_readers == 0 && absl::Now() < deadline;) {
    reader->Wait(absl::Milliseconds(50));
    got.clear();
    ASSERT_TRUE(reader->Take(&got, 100).ok());
    std::vector<Envelope> theirs;
    ASSERT_TRUE(strangers_reader->Take(&theirs, 1000).ok());  // so that it never blocks
    for (const Envelope& e : got) {
      DropReason why = DropReason::kDecode;
      ASSERT_TRUE(
          DecodeBatch(e.payload, setup_->map(), setup_->params(), setup_->layout(), &batch, &why));
    }
  }
  PublishTable(2, 0.0, /*done=*/true);
  run.join();
  EXPECT_EQ(batch.foreign_readers, 1u);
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

// Lock-step: after every step and after every episode the actor waits for the table that
// includes its transitions. A learner that goes away meanwhile is said to be gone (after
// orphan_timeout) at either place; after an episode it used to be waited for forever.
TEST_F(ActorTest, InLockStepALearnerGoneAfterAnEpisodeIsSaidToBeGone) {
  PublishConfig();
  PublishTable(1, 0.0);
  std::unique_ptr<Reader> transitions = std::move(*learner_side_.CreateReader(Topic::kTransitions));
  ActorOptions o;
  o.run_id = "r";
  o.lockstep = true;
  o.orphan_timeout = absl::Milliseconds(300);
  auto a = Actor::Connect(&actor_side_, o, stop_);
  ASSERT_TRUE(a.ok()) << a.status();
  absl::Status result;
  std::atomic<bool> finished{false};
  std::thread run([&] {
    result = (*a)->Run(stop_);
    finished = true;
  });
  // The learner's side of lock-step: a table that includes every transition, until a batch
  // finishes an episode; that one it leaves unanswered.
  uint64_t applied = 0, version = 1;
  bool episode_ended = false, decoded = true;
  const absl::Time deadline = absl::Now() + absl::Seconds(30);
  std::vector<Envelope> got;
  while (!episode_ended && decoded && !finished && absl::Now() < deadline) {
    transitions->Wait(absl::Milliseconds(50));
    got.clear();
    if (!transitions->Take(&got, 100).ok() || got.empty()) continue;
    for (const Envelope& e : got) {
      DecodedBatch batch;
      DropReason why = DropReason::kDecode;
      decoded &=
          DecodeBatch(e.payload, setup_->map(), setup_->params(), setup_->layout(), &batch, &why);
      applied += batch.transitions.size();
      episode_ended |= !batch.episodes.empty();
    }
    if (episode_ended) break;
    AgentTables t(setup_->layout());
    ++version;
    decoded &= tables_writer_
                   ->Write({.run_id = "r",
                            .sender = kLearnerSender,
                            .seq = version,
                            .payload = EncodeSnapshot(
                                t, {.version = version, .transitions_applied = applied})},
                           absl::Seconds(1))
                   .ok();
  }
  transitions.reset();  // the learner is gone
  for (const absl::Time until = absl::Now() + absl::Seconds(10);
       !finished && absl::Now() < until;) {
    absl::SleepFor(absl::Milliseconds(20));
  }
  const bool in_time = finished;
  stop_ = true;  // a regression waits for ever: end it
  run.join();
  EXPECT_TRUE(decoded);
  ASSERT_TRUE(episode_ended);
  EXPECT_TRUE(in_time) << "still waiting for the learner's table 10 s after it went";
  EXPECT_TRUE(absl::IsUnavailable(result)) << result;
  EXPECT_THAT(std::string(result.message()), testing::HasSubstr("the learner of run r is gone"));
  EXPECT_EQ((*a)->counters().episodes, 1u);
}

TEST_F(ActorTest, PublishesOnlyWhileALearnerReads) {
  PublishConfig();
  PublishTable(1, 0.0);
  std::unique_ptr<Reader> reader;
  std::unique_ptr<Actor> a = ConnectReading(&reader);
  ASSERT_NE(a, nullptr);
  std::thread run([&] { EXPECT_TRUE(a->Run(stop_).ok()); });
  std::vector<Envelope> got;
  while (got.size() < 5) {
    reader->Wait(absl::Milliseconds(50));
    ASSERT_TRUE(reader->Take(&got, 100).ok());
  }
  PublishTable(2, 0.0, /*done=*/true);
  run.join();
  EXPECT_GE(a->counters().transitions_published, 40u);
}

}  // namespace
}  // namespace mndq
