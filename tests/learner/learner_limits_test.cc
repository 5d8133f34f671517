// Every piece of state a sender can make the learner keep is bounded (issue 11, item 1): actor
// ids and their processes (kMaxActors, kMaxIncarnations), the acknowledgements of a snapshot,
// the drop-reason keys actors report, blocked_s sums, the stats log, the size of a stats
// message; what expired is forgotten and not checkpointed. Over the in-process transport, and
// mndq_learner's stats.csv end to end.
#include <sys/types.h>
#include <unistd.h>

#include <atomic>
#include <filesystem>
#include <set>
#include <string>
#include <thread>
#include <vector>

#include "absl/strings/str_cat.h"
#include "absl/strings/str_split.h"
#include "absl/synchronization/mutex.h"
#include "actor/actor.h"
#include "common/agent/episode.h"
#include "common/run/run_files.h"
#include "common/transport/inproc_transport.h"
#include "common/util/files.h"
#include "common/wire/wire.h"
#include "gtest/gtest.h"
#include "learner/learner.h"
#include "tests/common/test_config.h"
#include "tests/tools/run_command.h"

namespace mndq {
namespace {

proto::RunConfig Config(int episodes) { return TestConfig("scene2_10x10.txt", 1, episodes); }

// The first `n` steps of an episode of the run's environment that lasts longer (a random
// policy on zero tables): a stream any check of the learner takes, one step a batch.
std::vector<Transition> RealSteps(const RunSetup& setup, size_t n) {
  const AgentTables tables(setup.layout());
  for (uint64_t seed = 1;; ++seed) {
    GridWorld env(setup.terrain(), setup.params(), Rng(seed, 0, Stream::kEnvironment));
    Observer observer(setup.variant().risk, setup.risk_states());
    Rng rng(seed, 0, Stream::kPolicy);
    std::vector<Transition> steps;
    RunEpisode(env, observer, setup.policy(), tables, 1.0, rng,
               [&](const Transition& t, const GridWorld& w) {
                 if (!w.Done()) steps.push_back(t);
                 return steps.size() <= n;
               });
    if (steps.size() > n) return {steps.begin(), steps.begin() + n};
  }
}

// One step of an actor process's stream (its `seq`-th), in a batch of its own.
Envelope Batch(uint32_t sender, uint64_t seq, uint64_t incarnation, const Transition& step,
               double blocked_s = 0, const DropCounts& dropped = {}) {
  return {"run", sender, seq, EncodeBatch(sender, incarnation, 1, {step}, {}, blocked_s, dropped)};
}

class LimitsTest : public testing::Test {
 protected:
  explicit LimitsTest(absl::Duration identity_expiry = absl::Minutes(1))
      : transport_(&bus_, "run") {
    LearnerOptions lo;
    lo.run_id = "run";
    lo.identity_expiry = identity_expiry;
    learner_ = std::move(*Learner::Create(Config(10), &transport_, lo));
    steps_ = RealSteps(learner_->setup(), 200);
  }
  // The first batch of a process: the first step of an episode.
  Envelope First(uint32_t sender, uint64_t incarnation, double blocked_s = 0,
                 const DropCounts& dropped = {}) const {
    return Batch(sender, 1, incarnation, steps_[0], blocked_s, dropped);
  }
  // The `seq`-th batch of an honest process.
  Envelope Next(uint32_t sender, uint64_t seq, uint64_t incarnation) const {
    return Batch(sender, seq, incarnation, steps_.at(seq - 1));
  }
  uint64_t Dropped(DropReason reason) const {
    auto it = learner_->dropped().find(std::string(DropReasonName(reason)));
    return it == learner_->dropped().end() ? 0 : it->second;
  }
  const proto::ActorStats* ActorRow(const proto::Stats& s, uint32_t id) const {
    for (const proto::ActorStats& a : s.actors()) {
      if (a.actor_id() == id) return &a;
    }
    return nullptr;
  }
  // The stats as a monitor sees them: false when DecodeStats refuses them.
  bool MonitorAccepts(const proto::Stats& s, DropReason* reason) const {
    proto::Stats out;
    return DecodeStats(s.SerializeAsString(), "run", &out, reason);
  }

  InprocBus bus_;
  InprocTransport transport_;
  std::unique_ptr<Learner> learner_;
  std::vector<Transition> steps_;
};

// issue 11: 64,000 actor ids × 2 incarnations of one-transition batches made every snapshot
// carry 128k acknowledgements (the actors refused them all), the stats 1.37 MB.
TEST_F(LimitsTest, AFloodOfMadeUpIdentitiesStaysWithinTheLimits) {
  constexpr uint32_t kHonest = 0;
  constexpr uint64_t kHonestIncarnation = 4242;
  uint64_t honest_seq = 0;
  learner_->Ingest(Next(kHonest, ++honest_seq, kHonestIncarnation));
  for (uint32_t id = 1; id <= 64000; ++id) {
    for (uint64_t incarnation : {1, 2}) learner_->Ingest(First(id, incarnation));
    // The honest actor keeps sending through the flood.
    if (id % 500 == 0) learner_->Ingest(Next(kHonest, ++honest_seq, kHonestIncarnation));
  }
  const absl::Time now = absl::Now();
  EXPECT_LE(learner_->actors_tracked(), static_cast<size_t>(kMaxActors));
  EXPECT_LE(learner_->processes_tracked(), static_cast<size_t>(kMaxActors * kMaxIncarnations));
  const std::vector<ActorAck> acks = learner_->Acks(now);
  EXPECT_LE(acks.size(), static_cast<size_t>(kMaxActors * kMaxIncarnations));
  EXPECT_LE(acks.size(), static_cast<size_t>(kMaxAcks));
  // The honest actor has its acknowledgement, up to its newest batch, and all its transitions.
  bool acked = false;
  for (const ActorAck& ack : acks) {
    acked |=
        ack.actor_id == kHonest && ack.incarnation == kHonestIncarnation && ack.seq == honest_seq;
  }
  EXPECT_TRUE(acked);
  // Ids 1 … kMaxActors − 1 got in (two processes each); everything after was refused.
  const uint64_t admitted = 2 * (kMaxActors - 1);
  EXPECT_EQ(learner_->transitions_total(), honest_seq + admitted);
  EXPECT_EQ(Dropped(DropReason::kIdentities), 2 * 64000 - admitted);
  const proto::Stats stats = learner_->MakeStats(now);
  EXPECT_LE(stats.actors_size(), kMaxActors);
  EXPECT_LE(stats.ByteSizeLong(), kMaxStatsBytes);
  EXPECT_EQ(stats.dropped().at("identities"), 2 * 64000 - admitted);
  const proto::ActorStats* honest = ActorRow(stats, kHonest);
  ASSERT_NE(honest, nullptr);
  EXPECT_EQ(honest->transitions(), honest_seq);
  EXPECT_EQ(honest->lost(), 0u);
  EXPECT_TRUE(honest->alive());
  DropReason reason = DropReason::kDecode;
  EXPECT_TRUE(MonitorAccepts(stats, &reason)) << reason;
  // A checkpoint taken during the flood holds the identities the learner kept, no more.
  const proto::Checkpoint checkpoint = learner_->MakeCheckpoint();
  EXPECT_LE(checkpoint.actors_size(), kMaxActors * kMaxIncarnations);
  for (const proto::ActorAck& ack : checkpoint.actors()) {
    EXPECT_LT(ack.actor_id(), static_cast<uint32_t>(kMaxActors)) << ack.ShortDebugString();
  }
  // And a snapshot with these acknowledgements is one an actor takes.
  AgentTables tables(learner_->setup().layout());
  SnapshotInfo info{.version = 1, .acks = acks};
  EXPECT_TRUE(DecodeSnapshot(EncodeSnapshot(tables, info), &tables, &info, &reason)) << reason;
}

// An actor whose learner is gone calls for one (actor.cc CallForLearner): a batch with sequence
// number 0 and nothing in it. It keeps no state of a process, is never sequenced (a call no
// learner heard is not a lost batch) and never applied; one that carries a step is refused.
TEST_F(LimitsTest, ACallForALearnerIsNeitherAppliedNorSequenced) {
  for (uint32_t id = 0; id < 3 * kMaxActors; ++id) {
    learner_->Ingest({"run", id, 0, EncodeBatch(id, 7, 1, {}, {}, 0, {}, 0, 0)});
  }
  EXPECT_EQ(learner_->actors_tracked(), 0u);
  EXPECT_TRUE(learner_->dropped().empty());
  learner_->Ingest(Batch(1, 0, 7, steps_[0]));
  EXPECT_EQ(Dropped(DropReason::kSequence), 1u);
  EXPECT_EQ(learner_->transitions_total(), 0u);
  // The process's first batch after its calls is its first: nothing missing before it.
  learner_->Ingest(First(1, 7));
  const proto::Stats stats = learner_->MakeStats(absl::Now());
  EXPECT_EQ(stats.lost_total(), 0u);
  EXPECT_EQ(learner_->transitions_total(), 1u);
}

TEST_F(LimitsTest, AFloodOfProcessesOfOneIdLeavesItsLiveProcessAlone) {
  learner_->Ingest(Next(1, 1, 500));  // the real process
  for (uint64_t incarnation = 1001; incarnation <= 2000; ++incarnation) {
    learner_->Ingest(First(1, incarnation));
  }
  learner_->Ingest(Next(1, 2, 500));
  EXPECT_EQ(learner_->processes_tracked(), static_cast<size_t>(kMaxIncarnations));
  EXPECT_EQ(Dropped(DropReason::kIdentities), 1000u - (kMaxIncarnations - 1));
  bool acked = false;
  for (const ActorAck& ack : learner_->Acks(absl::Now())) {
    acked |= ack.incarnation == 500 && ack.seq == 2;
  }
  EXPECT_TRUE(acked);
  EXPECT_EQ(learner_->MakeStats(absl::Now()).lost_total(), 0u);
}

// issue 11: a batch with actor 0's real incarnation (readable in every snapshot's acks) and
// sequence last + 2^24 made all of actor 0's later batches `duplicate` for ~28 minutes. The
// process's identity is bound to the DDS participant that sent its first batch.
TEST_F(LimitsTest, AnotherParticipantCannotMoveAnActorsSequence) {
  constexpr uint64_t kActor = 1001, kAttacker = 6666, kIncarnation = 500;
  auto from = [](Envelope e, uint64_t origin) {
    e.origin = origin;
    return e;
  };
  learner_->Ingest(from(Next(0, 1, kIncarnation), kActor));
  learner_->Ingest(from(Batch(0, 1 + kMaxSeqGap, kIncarnation, steps_[1]), kAttacker));
  learner_->Ingest(from(Next(0, 2, kIncarnation), kAttacker));  // even the right next one
  EXPECT_EQ(Dropped(DropReason::kImpostor), 2u);
  learner_->Ingest(from(Next(0, 2, kIncarnation), kActor));
  learner_->Ingest(from(Next(0, 3, kIncarnation), kActor));
  EXPECT_EQ(Dropped(DropReason::kDuplicate), 0u);
  EXPECT_EQ(learner_->transitions_total(), 3u);
  bool acked = false;
  for (const ActorAck& ack : learner_->Acks(absl::Now())) {
    acked |= ack.actor_id == 0 && ack.incarnation == kIncarnation && ack.seq == 3;
  }
  EXPECT_TRUE(acked);
  const proto::Stats stats = learner_->MakeStats(absl::Now());
  ASSERT_EQ(stats.actors_size(), 1);
  EXPECT_EQ(stats.actors(0).lost(), 0u);
}

// A writer DDS knows as actor 5's (its partition; with Security, actor-5's identity alone may
// write there) cannot speak for actor 0, even with actor 0's next sequence, nor for none.
TEST_F(LimitsTest, AWriterBoundToOneActorCannotSpeakForAnother) {
  auto bound = [](Envelope e, uint32_t actor) {
    e.origin = 77;
    e.bound_sender = actor;
    return e;
  };
  learner_->Ingest(bound(Next(0, 1, 500), 0));
  learner_->Ingest(bound(Next(0, 2, 500), 5));
  learner_->Ingest(bound(Next(0, 2, 500), kLearnerSender));
  EXPECT_EQ(Dropped(DropReason::kImpostor), 2u);
  learner_->Ingest(bound(Next(0, 2, 500), 0));
  EXPECT_EQ(learner_->transitions_total(), 2u);
}

// A process whose batches are refused again and again is quarantined: its batches are then
// dropped unread (no decode, no audit), and the stats list it; other processes go on.
TEST_F(LimitsTest, AProcessRefusedAgainAndAgainIsQuarantined) {
  constexpr uint64_t kHonest = 11, kAttacker = 12;
  auto from = [](Envelope e, uint64_t origin) {
    e.origin = origin;
    return e;
  };
  learner_->Ingest(from(Next(0, 1, 500), kHonest));
  for (int i = 0; i < 150; ++i) learner_->Ingest(from({"run", 3, 1, "not a batch"}, kAttacker));
  EXPECT_EQ(Dropped(DropReason::kDecode), Learner::kQuarantineRefusals);
  EXPECT_EQ(Dropped(DropReason::kQuarantined), 150 - Learner::kQuarantineRefusals);
  learner_->Ingest(from(Next(0, 2, 500), kHonest));
  EXPECT_EQ(learner_->transitions_total(), 2u);
  const proto::Stats stats = learner_->MakeStats(absl::Now());
  ASSERT_EQ(stats.quarantined_size(), 1);
  EXPECT_EQ(stats.quarantined(0), kAttacker);
}

// issue 11: blocked_s = 1e308 twice summed to infinity, and every monitor refused the stats.
TEST_F(LimitsTest, BlockedSecondsStayFinite) {
  learner_->Ingest(First(7, 1, 1e308));
  learner_->Ingest(First(7, 2, 1e308));
  EXPECT_EQ(Dropped(DropReason::kRange), 2u);
  learner_->Ingest(First(7, 3, kMaxBlockedSeconds));  // the most a process may report
  learner_->Ingest(First(7, 4, kMaxBlockedSeconds));
  const proto::Stats stats = learner_->MakeStats(absl::Now());
  ASSERT_EQ(stats.actors_size(), 1);
  EXPECT_TRUE(std::isfinite(stats.actors(0).blocked_s()));
  EXPECT_EQ(stats.actors(0).blocked_s(), 2 * kMaxBlockedSeconds);
  DropReason reason = DropReason::kDecode;
  EXPECT_TRUE(MonitorAccepts(stats, &reason)) << reason;
}

// issue 11: 32 distinct drop-reason keys from a fake sender made the stats invalid for good.
TEST_F(LimitsTest, UnknownDropReasonKeysAreSummedUnderOther) {
  DropCounts first{{"stale", 2}}, second{{"decode", 1}};
  for (int i = 0; i < 40; ++i) (i < 20 ? first : second)[absl::StrCat("made-up-", i)] = 3;
  first["other"] = 1;  // the key itself, sent by a sender, counts as unknown too
  learner_->Ingest(First(9, 1, 0, first));
  learner_->Ingest(First(9, 2, 0, second));
  const proto::Stats stats = learner_->MakeStats(absl::Now());
  ASSERT_EQ(stats.actors_size(), 1);
  std::set<std::string> allowed = {std::string(kOtherDropReason)};
  for (DropReason r : kAllDropReasons) allowed.insert(std::string(DropReasonName(r)));
  for (const auto& [key, count] : stats.actors(0).dropped()) {
    EXPECT_TRUE(allowed.contains(key)) << key;
  }
  EXPECT_LE(stats.actors(0).dropped_size(), static_cast<int>(allowed.size()));
  EXPECT_EQ(stats.actors(0).dropped().at("other"), 40u * 3 + 1);
  EXPECT_EQ(stats.actors(0).dropped().at("stale"), 2u);
  EXPECT_EQ(stats.actors(0).dropped().at("decode"), 1u);
  DropReason reason = DropReason::kDecode;
  EXPECT_TRUE(MonitorAccepts(stats, &reason)) << reason;
}

class ExpiryTest : public LimitsTest {
 protected:
  ExpiryTest() : LimitsTest(absl::Milliseconds(300)) {}
};

TEST_F(ExpiryTest, WhatIsNotHeardFromExpiresAndIsNotCheckpointed) {
  for (uint32_t id = 1; id <= 1000; ++id) learner_->Ingest(First(id, 1));
  EXPECT_EQ(learner_->actors_tracked(), static_cast<size_t>(kMaxActors));
  EXPECT_GT(Dropped(DropReason::kIdentities), 0u);
  absl::SleepFor(absl::Milliseconds(400));
  // Actor 0 is the only one heard from since: the checkpoint and the acknowledgements hold it
  // alone, and the flood's ids make room for new ones.
  learner_->Ingest(First(0, 5));
  const proto::Checkpoint checkpoint = learner_->MakeCheckpoint();
  ASSERT_EQ(checkpoint.actors_size(), 1);
  EXPECT_EQ(checkpoint.actors(0).actor_id(), 0u);
  ASSERT_EQ(learner_->Acks(absl::Now()).size(), 1u);
  const uint64_t refused = Dropped(DropReason::kIdentities);
  learner_->Ingest(First(2000, 1));  // a new id: taken, the expired ones forgotten
  EXPECT_EQ(Dropped(DropReason::kIdentities), refused);
  EXPECT_EQ(learner_->actors_tracked(), 2u);
  EXPECT_EQ(learner_->MakeStats(absl::Now()).actors_size(), 2);
}

// A resumed learner does not inherit more than the limits from an older learner's checkpoint.
TEST_F(LimitsTest, AResumeTakesNoMoreThanTheLimits) {
  proto::Checkpoint checkpoint = learner_->MakeCheckpoint();
  for (uint32_t id = 0; id < 2000; ++id) {
    for (uint64_t incarnation = 1; incarnation <= 20; ++incarnation) {
      proto::ActorAck* ack = checkpoint.add_actors();
      ack->set_actor_id(id);
      ack->set_incarnation(incarnation);
      ack->set_seq(3);
    }
  }
  InprocBus bus;
  InprocTransport transport(&bus, "run");
  LearnerOptions lo;
  lo.run_id = "run";
  auto resumed = Learner::Resume(checkpoint, &transport, lo);
  ASSERT_TRUE(resumed.ok()) << resumed.status();
  EXPECT_EQ((*resumed)->actors_tracked(), static_cast<size_t>(kMaxActors));
  EXPECT_EQ((*resumed)->processes_tracked(), static_cast<size_t>(kMaxActors * kMaxIncarnations));
  EXPECT_LE((*resumed)->Acks(absl::Now()).size(), static_cast<size_t>(kMaxAcks));
}

// issue 12: after a resume an actor's counters start again (blocked_s counted from its first
// batch to the resumed learner), and an actor of the checkpoint that is not heard from again
// has no row in the stats.
TEST_F(LimitsTest, AfterAResumeCountersStartAgainAndSilentActorsHaveNoRow) {
  learner_->Ingest(Batch(0, 1, 500, steps_[0], /*blocked_s=*/40));
  learner_->Ingest(Batch(1, 1, 600, steps_[0], /*blocked_s=*/7));
  ASSERT_EQ(learner_->MakeStats(absl::Now()).actors_size(), 2);
  InprocBus bus;
  InprocTransport transport(&bus, "run");
  LearnerOptions lo;
  lo.run_id = "run";
  auto resumed = Learner::Resume(learner_->MakeCheckpoint(), &transport, lo);
  ASSERT_TRUE(resumed.ok()) << resumed.status();
  EXPECT_EQ((*resumed)->MakeStats(absl::Now()).actors_size(), 0);
  (*resumed)->Ingest(Batch(0, 2, 500, steps_[1], /*blocked_s=*/41.5));
  (*resumed)->Ingest(Batch(0, 3, 500, steps_[2], /*blocked_s=*/43));
  const proto::Stats stats = (*resumed)->MakeStats(absl::Now());
  ASSERT_EQ(stats.actors_size(), 1);
  EXPECT_EQ(stats.actors(0).actor_id(), 0u);
  EXPECT_DOUBLE_EQ(stats.actors(0).blocked_s(), 1.5);
  EXPECT_EQ(stats.actors(0).transitions(), 2u);
  EXPECT_EQ(stats.actors(0).lost(), 0u);
}

// issue 11: the stats log kept every message (the learner grew without end).
TEST(LearnerStatsLogTest, StaysBoundedOverManyStatsIntervals) {
  InprocBus bus;
  InprocTransport transport(&bus, "run");
  LearnerOptions lo;
  lo.run_id = "run";
  lo.stats_interval = absl::Milliseconds(1);
  lo.max_time = absl::Milliseconds(600);
  int published = 0;
  lo.on_stats = [&](const proto::Stats&) { ++published; };
  auto learner = Learner::Create(Config(10), &transport, lo);
  ASSERT_TRUE(learner.ok());
  std::atomic<bool> stop{false};
  ASSERT_TRUE((*learner)->Run(stop).ok());
  EXPECT_GT(published, static_cast<int>(2 * Learner::kMaxStatsLog));
  EXPECT_LE((*learner)->stats_log().size(), Learner::kMaxStatsLog);
  EXPECT_TRUE((*learner)->stats_log().back().done());
}

// A learner and one honest actor (id 0) training over the in-process transport, the
// attacker's side of the bus beside them; the newest stats are kept.
class HonestRunTest : public testing::Test {
 protected:
  HonestRunTest()
      : learner_side_(&bus_, "run"), actor_side_(&bus_, "run"), attacker_side_(&bus_, "run") {}
  ~HonestRunTest() override { Stop(); }

  // Starts both and waits until the actor has had `transitions` applied.
  void Start(int max_in_flight, uint64_t transitions) {
    LearnerOptions lo;
    lo.run_id = "run";
    lo.max_episodes = 1 << 30;
    lo.max_time = absl::Seconds(60);
    lo.broadcast_interval = absl::Milliseconds(20);
    lo.stats_interval = absl::Milliseconds(50);
    lo.on_stats = [this](const proto::Stats& s) {
      absl::MutexLock lock(&mu_);
      stats_ = s;
    };
    auto learner = Learner::Create(Config(10), &learner_side_, lo);
    ASSERT_TRUE(learner.ok());
    learner_ = std::move(*learner);
    learner_thread_ = std::thread([this] { learner_status_ = learner_->Run(stop_); });
    actor_thread_ = std::thread([this, max_in_flight] {
      ActorOptions ao;
      ao.run_id = "run";
      ao.actor_id = 0;
      ao.max_in_flight = max_in_flight;
      auto actor = Actor::Connect(&actor_side_, ao, stop_);
      ASSERT_TRUE(actor.ok()) << actor.status();
      EXPECT_TRUE((*actor)->Run(stop_).ok());
    });
    const absl::Time deadline = absl::Now() + absl::Seconds(20);
    while (HonestTransitions() < transitions && absl::Now() < deadline) {
      absl::SleepFor(absl::Milliseconds(20));
    }
    ASSERT_GE(HonestTransitions(), transitions) << "the actor never trained";
  }
  void Stop() {
    stop_ = true;
    if (learner_thread_.joinable()) learner_thread_.join();
    if (actor_thread_.joinable()) actor_thread_.join();
  }
  proto::Stats NewestStats() {
    absl::MutexLock lock(&mu_);
    return stats_;
  }
  uint64_t HonestTransitions() {
    const proto::Stats s = NewestStats();
    for (const proto::ActorStats& a : s.actors()) {
      if (a.actor_id() == 0) return a.transitions();
    }
    return 0;
  }
  // Waits until the actor has had `more` transitions applied since `since`.
  bool TrainsOn(uint64_t since, uint64_t more) {
    const absl::Time deadline = absl::Now() + absl::Seconds(20);
    while (HonestTransitions() < since + more && absl::Now() < deadline) {
      absl::SleepFor(absl::Milliseconds(20));
    }
    return HonestTransitions() >= since + more;
  }

  InprocBus bus_;
  InprocTransport learner_side_, actor_side_, attacker_side_;
  std::unique_ptr<Learner> learner_;
  absl::Status learner_status_;
  std::atomic<bool> stop_{false};
  std::thread learner_thread_, actor_thread_;
  absl::Mutex mu_;
  proto::Stats stats_;
};

// The flood over the transport while a real actor trains: its snapshots stay within what
// actors take, so the honest actor goes on getting its acknowledgements (flow control) and
// training.
TEST_F(HonestRunTest, AnHonestActorKeepsTrainingThroughAFlood) {
  // Acknowledgement counts of the snapshots the learner publishes, as an actor would read them.
  auto tables_reader = *attacker_side_.CreateReader(Topic::kTables);
  Start(/*max_in_flight=*/8, 1);  // waits for acknowledgements often
  const Transition first = RealSteps(learner_->setup(), 1)[0];
  for (uint32_t id = 1; id <= 64000; ++id) {
    // One writer per made-up actor, as DDS would need (each speaks for one actor only).
    auto writer = *attacker_side_.CreateTransitionsWriter(id);
    for (uint64_t incarnation : {1, 2}) {
      ASSERT_TRUE(writer->Write(Batch(id, 1, incarnation, first), absl::Seconds(5)).ok());
    }
  }
  // After the flood: the actor goes on training.
  EXPECT_TRUE(TrainsOn(HonestTransitions(), 5000)) << "the actor stopped training";
  std::vector<Envelope> snapshots;
  ASSERT_TRUE(tables_reader->Take(&snapshots, 1 << 16).ok());
  ASSERT_FALSE(snapshots.empty());
  for (const Envelope& e : snapshots) {
    proto::TableSnapshot s;
    ASSERT_TRUE(s.ParseFromString(e.payload));
    EXPECT_LE(s.acks_size(), kMaxActors * kMaxIncarnations);
  }
  Stop();
  EXPECT_TRUE(learner_status_.ok()) << learner_status_;
  EXPECT_LE(learner_->actors_tracked(), static_cast<size_t>(kMaxActors));
  EXPECT_GT(learner_->dropped().at("identities"), 0u);
}

// The acknowledgements of many processes (up to kMaxActors * kMaxIncarnations, tens of
// kilobytes in every broadcast) leave deltas deltas: judged by their bytes, every broadcast
// of a small map became a keyframe (attack_test: after the `identities` attack, a rogue
// learner's flood then displaced the keyframes an actor's flow control waited for).
TEST_F(HonestRunTest, ManyAcknowledgedProcessesLeaveTheTablesAsDeltas) {
  Start(ActorOptions{}.max_in_flight, 20000);
  const Transition first = RealSteps(learner_->setup(), 1)[0];
  constexpr int kIds = 200;
  for (uint32_t id = 1; id <= kIds; ++id) {
    auto writer = *attacker_side_.CreateTransitionsWriter(id);
    for (uint64_t k = 1; k <= static_cast<uint64_t>(kMaxIncarnations); ++k) {
      // Incarnations are random 64-bit numbers: ten bytes each on the wire.
      ASSERT_TRUE(
          writer->Write(Batch(id, 1, k * 0x9E3779B97F4A7C15ull, first), absl::Seconds(5)).ok());
    }
  }
  // Until they are applied, and acknowledged from then on (a slow build takes its time).
  const size_t want = static_cast<size_t>(kIds * kMaxIncarnations);
  for (const absl::Time deadline = absl::Now() + absl::Seconds(20);
       learner_->Acks(absl::Now()).size() < want && absl::Now() < deadline;) {
    absl::SleepFor(absl::Milliseconds(20));
  }
  ASSERT_GE(learner_->Acks(absl::Now()).size(), want);
  const proto::TableTraffic before = NewestStats().tables_sent();
  const uint64_t trained = HonestTransitions();
  absl::SleepFor(absl::Seconds(1));
  const proto::TableTraffic after = NewestStats().tables_sent();
  EXPECT_TRUE(TrainsOn(trained, 1)) << "the actor stopped training";
  Stop();
  EXPECT_TRUE(learner_status_.ok()) << learner_status_;
  // About 50 broadcasts in that second; the keyframe interval is 10 s. Judged by bytes every
  // broadcast was a keyframe and none a delta. Judged by rows, most are deltas; a delta that
  // holds half the rows of this small map's tables still goes out whole, and how often that
  // happens depends on how many transitions a broadcast interval holds (the actor's speed
  // against the learner's: under ASan, 5 keyframes in the second), so the test asks for most,
  // not all.
  const uint64_t deltas = after.deltas() - before.deltas();
  const uint64_t keyframes = after.keyframes() - before.keyframes();
  EXPECT_GE(deltas, 10u);
  EXPECT_LE(4 * keyframes, deltas) << keyframes << " keyframes, " << deltas << " deltas";
}

// mndq_learner writes each stats row to stats.csv as it publishes it: a learner killed with
// SIGKILL leaves every row up to then (it used to write the file only at the end), and a run
// with more stats messages than the learner keeps in memory has all of them.
class StatsCsvTest : public testing::Test {
 protected:
  void SetUp() override {
    dir_ = testing::TempDir() + "learner_limits_test_" +
           testing::UnitTest::GetInstance()->current_test_info()->name() + "_" +
           std::to_string(getpid());
    std::filesystem::remove_all(dir_);
    std::filesystem::create_directories(dir_);
  }
  std::string LearnerCommand(const std::string& flags) const {
    return absl::StrCat(MNDQ_BINARY_DIR "/bin/mndq_learner --map=" MNDQ_SOURCE_DIR
                                        "/deploy/maps/scene2_10x10.txt --run_id=limits-",
                        getpid(), " --out=", dir_, " --eval_episodes=1 ", flags);
  }
  std::vector<std::string> Rows() const {
    absl::StatusOr<std::string> csv = ReadFile(dir_ + "/stats.csv");
    EXPECT_TRUE(csv.ok()) << csv.status();
    if (!csv.ok()) return {};
    return absl::StrSplit(*csv, '\n', absl::SkipEmpty());
  }
  std::string dir_;
};

TEST_F(StatsCsvTest, HasEveryRowEvenWhenTheLearnerIsKilled) {
  // About 500 stats messages in 3 s (fewer on a slow machine), then SIGKILL: far more rows than
  // the learner keeps in memory, and no end-of-run step to write them.
  const CommandResult r =
      RunCommand("timeout -s KILL 3 " + LearnerCommand("--stats_interval_ms=5 --max_seconds=60"));
  EXPECT_NE(r.exit_code, 0) << r.output;  // killed
  const std::vector<std::string> rows = Rows();
  ASSERT_FALSE(rows.empty());
  EXPECT_EQ(rows[0] + "\n", StatsCsvHeader());
  EXPECT_GT(rows.size(), 2 * Learner::kMaxStatsLog + 1) << r.output;
  double last = -1;
  for (size_t i = 1; i < rows.size(); ++i) {
    const double elapsed = std::stod(rows[i].substr(0, rows[i].find(',')));
    EXPECT_GE(elapsed, last) << rows[i];
    last = elapsed;
  }
  // A run that ends by itself has its rows too, the final one included.
  const CommandResult done = RunCommand(LearnerCommand("--stats_interval_ms=50 --max_seconds=1"));
  ASSERT_EQ(done.exit_code, 0) << done.output;
  EXPECT_GE(Rows().size(), 1u + 10) << done.output;
  // Issue 15: what it loaded, and the risk table as mndq_train writes it (tools/plot.py risk).
  EXPECT_NE(done.output.find("map " MNDQ_SOURCE_DIR "/deploy/maps/scene2_10x10.txt: 10x10"),
            std::string::npos)
      << done.output;
  absl::StatusOr<std::string> risk = ReadFile(dir_ + "/risk.csv");
  ASSERT_TRUE(risk.ok()) << risk.status();
  EXPECT_TRUE(risk->starts_with("dx,dy,state,max_q\n")) << risk->substr(0, 100);
}

}  // namespace
}  // namespace mndq
