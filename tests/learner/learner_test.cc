// The learner over the in-process transport: lock-step equivalence with the direct trainer,
// and every kind of bad batch dropped and counted.
#include "learner/learner.h"
#include "common/util/files.h"

#include <algorithm>
#include <cmath>
#include <thread>

#include "absl/strings/str_join.h"
#include "actor/actor.h"
#include "common/agent/episode.h"
#include "common/env/grid_world.h"
#include "common/env/map_generator.h"
#include "common/run/run_files.h"
#include "common/run/tabular_trainer.h"
#include "common/transport/inproc_transport.h"
#include "common/wire/wire.h"
#include "gmock/gmock.h"
#include "gtest/gtest.h"
#include "tests/common/test_config.h"

namespace mndq {
namespace {

proto::RunConfig Config(const char* map_name, int episodes, uint64_t seed) {
  return TestConfig(map_name, seed, episodes);
}

TEST(LearnerTest, LockstepWithOneActorReproducesTheDirectRun) {
  const proto::RunConfig config = Config("scene2_10x10.txt", 60, 5);
  absl::StatusOr<GridMap> map = ParseMap(config.map_text(), config.map_path());
  auto trainer = TabularTrainer::Create(*map, Params{}, "mndq", 5);
  ASSERT_TRUE(trainer.ok());
  std::vector<EpisodeSummary> direct;
  for (int e = 0; e < 60; ++e) direct.push_back((*trainer)->TrainEpisode());

  InprocBus bus;
  InprocTransport learner_side(&bus, "lockstep"), actor_side(&bus, "lockstep");
  LearnerOptions lo;
  lo.run_id = "lockstep";
  lo.max_episodes = 60;
  lo.lockstep = true;
  auto learner = Learner::Create(config, &learner_side, lo);
  ASSERT_TRUE(learner.ok()) << learner.status();
  std::atomic<bool> stop{false};
  std::thread actor_thread([&] {
    ActorOptions ao;
    ao.run_id = "lockstep";
    ao.lockstep = true;
    auto actor = Actor::Connect(&actor_side, ao, stop);
    ASSERT_TRUE(actor.ok()) << actor.status();
    ASSERT_TRUE((*actor)->Run(stop).ok());
  });
  ASSERT_TRUE((*learner)->Run(stop).ok());
  actor_thread.join();

  ASSERT_EQ((*learner)->episodes().size(), direct.size());
  for (size_t e = 0; e < direct.size(); ++e) {
    const EpisodeSummary& got = (*learner)->episodes()[e].summary;
    EXPECT_EQ(got.steps, direct[e].steps) << "episode " << e + 1;
    EXPECT_EQ(got.reward, direct[e].reward) << "episode " << e + 1;
    EXPECT_EQ(got.collisions, direct[e].collisions) << "episode " << e + 1;
  }
  EXPECT_EQ((*learner)->tables().main.values(), (*trainer)->learner().tables().main.values());
  EXPECT_EQ((*learner)->tables().risk.values(), (*trainer)->learner().tables().risk.values());
}

// --learner_threads: one recorded stream of an actor's batches (episodes of a trained
// policy with exploration, as on the wire) applied by a learner with 1 and with 2 threads:
// every batch applied with its n_p planning steps, and greedy policies of the same quality.
// Under TSan (deploy/test.sh tsan) this is the check that the threads share the tables without
// a data race.
TEST(LearnerThreadsTest, TwoThreadsApplyEveryStepAndLearnAsWell) {
  const proto::RunConfig config = Config("scene2_10x10.txt", 100000, 9);
  absl::StatusOr<GridMap> map = ParseMap(config.map_text(), config.map_path());
  ASSERT_TRUE(map.ok());
  auto trainer = TabularTrainer::Create(*map, Params{}, "mndq", 9);
  ASSERT_TRUE(trainer.ok());
  for (int e = 0; e < 200; ++e) (*trainer)->TrainEpisode();
  auto setup = RunSetup::FromConfig(config);
  ASSERT_TRUE(setup.ok());
  GridWorld env((*setup)->terrain(), (*setup)->params(), Rng(3, 0, Stream::kEnvironment));
  Observer observer(true, (*setup)->risk_states());
  Rng rng(3, 0, Stream::kPolicy);
  std::vector<std::string> payloads;
  for (int e = 0; e < 400; ++e) {
    std::vector<Transition> episode;
    const EpisodeSummary summary =
        RunEpisode(env, observer, (*setup)->policy(), (*trainer)->learner().tables(), 0.2, rng,
                   [&](const Transition& t, const GridWorld&) {
                     episode.push_back(t);
                     return true;
                   });
    payloads.push_back(EncodeBatch(1, 1, 0, episode, {summary}));
  }
  // One thread is deterministic; two are not (the order in which the workers' reads and writes
  // of shared rows meet), and one run's greedy success spreads widely (0.69 to 1.0 in 24 runs
  // against one thread's 0.94): the median of 7 runs with two threads is compared.
  const auto train = [&](int threads) {
    InprocBus bus;
    InprocTransport transport(&bus, "threads");
    LearnerOptions lo;
    lo.run_id = "threads";
    lo.max_episodes = 100000;
    lo.threads = threads;
    auto learner = Learner::Create(config, &transport, lo);
    EXPECT_TRUE(learner.ok()) << learner.status();
    if (!learner.ok()) return 0.0;
    Learner& l = **learner;
    for (size_t i = 0; i < payloads.size(); ++i) l.Ingest({"threads", 1, i + 1, payloads[i]});
    EXPECT_TRUE(l.dropped().empty()) << threads << " thread(s)";
    EXPECT_GT(l.transitions_total(), 1000u);
    EXPECT_EQ(l.planning_updates(), 5 * l.transitions_total()) << threads << " thread(s)";
    for (double v : l.tables().main.values()) EXPECT_TRUE(std::isfinite(v));
    return l.setup().Evaluate(l.tables(), 1, 100, nullptr).success_rate;
  };
  const double one = train(1);
  std::vector<double> two;
  for (int run = 0; run < 7; ++run) two.push_back(train(2));
  std::sort(two.begin(), two.end());
  EXPECT_GE(one, 0.9);
  EXPECT_GE(two[3], one - 0.1) << "1 thread: " << one
                               << "; 2 threads, sorted: " << absl::StrJoin(two, ", ");
}

// Tables that no snapshot could carry (256x256, 26 targets: 70.8 MB as float64, over
// kMaxSnapshotBytes) are refused before the run starts, saying what would fit; as float32
// (35 MB) they go (tools/throughput.sh on such a map: docs/performance.md).
TEST(LearnerLimitsTest, RefusesTablesNoSnapshotCouldCarry) {
  MapSpec spec;
  spec.width = spec.height = 256;
  spec.targets = 26;
  spec.patrolmen = 4;
  absl::StatusOr<GridMap> map = GenerateMap(spec);
  ASSERT_TRUE(map.ok()) << map.status();
  const std::string text = MapText(*map);
  const proto::RunConfig config =
      MakeRunConfig("mndq", 1, 10, 10, "gen.txt", text, ResolveParams(Params{}, *map));
  InprocBus bus;
  InprocTransport transport(&bus, "big");
  LearnerOptions lo;
  lo.run_id = "big";
  lo.wire_float32 = false;
  auto learner = Learner::Create(config, &transport, lo);
  ASSERT_FALSE(learner.ok());
  EXPECT_TRUE(absl::IsInvalidArgument(learner.status()));
  EXPECT_THAT(learner.status().message(), testing::HasSubstr("70.8 MB as float64"));
  EXPECT_THAT(learner.status().message(), testing::HasSubstr("--wire_float32"));
  lo.wire_float32 = true;
  lo.lockstep = true;  // which sends float64 whatever the flag
  learner = Learner::Create(config, &transport, lo);
  ASSERT_FALSE(learner.ok());
  EXPECT_THAT(learner.status().message(), testing::HasSubstr("--lockstep sends float64"));
}

// An actor process whose batches have acted on the same tables, a second of broadcasts old,
// for a second (it missed a delta, or joined with an older keyframe) gets a keyframe at once,
// not at the next keyframe interval (here 10 min); while it stays behind the spacing doubles
// (1 s, then 2 s: two in 4.5 s, not four); one in step gets none.
TEST(ActorBehindTest, GetsAKeyframeAtOnceAndAnActorInStepNone) {
  for (const bool behind : {false, true}) {
    InprocBus bus;
    InprocTransport learner_side(&bus, "behind"), actor_side(&bus, "behind");
    LearnerOptions lo;
    lo.run_id = "behind";
    lo.max_episodes = 1 << 30;
    lo.keyframe_interval = absl::Minutes(10);
    auto learner = Learner::Create(Config("scene2_10x10.txt", 10, 1), &learner_side, lo);
    ASSERT_TRUE(learner.ok()) << learner.status();
    std::atomic<bool> stop{false};
    std::thread learner_thread([&] { EXPECT_TRUE((*learner)->Run(stop).ok()); });
    auto writer = *actor_side.CreateTransitionsWriter(3);
    // Steps that stay on the start (the patrolman out of sight): a possible stream, under the
    // map's 400 steps an episode. The batches claim table version 1 (behind), or one past any the
    // learner reaches (in step).
    Transition stay;
    stay.action = kStay;
    const absl::Time end = absl::Now() + absl::Milliseconds(4500);
    for (uint64_t seq = 1; absl::Now() < end; ++seq) {
      const std::string batch = EncodeBatch(3, 77, behind ? 1 : uint64_t{1} << 40, {stay}, {});
      ASSERT_TRUE(writer->Write({"behind", 3, seq, batch}, absl::Seconds(5)).ok());
      absl::SleepFor(absl::Milliseconds(15));
    }
    stop = true;
    learner_thread.join();
    EXPECT_TRUE((*learner)->dropped().empty());
    if (behind) {
      // At about 1 s (a second of broadcasts behind, on the same tables) and 3 s.
      EXPECT_EQ((*learner)->keyframes_for_behind(), 2u);
    } else {
      EXPECT_EQ((*learner)->keyframes_for_behind(), 0u);
    }
  }
}

class IngestTest : public testing::Test {
 protected:
  IngestTest() : transport_(&bus_, "run") {
    LearnerOptions lo;
    lo.run_id = "run";
    learner_ = std::move(*Learner::Create(Config("scene2_10x10.txt", 10, 1), &transport_, lo));
  }

  // A valid step: the robot stays on its start (the patrolman out of sight), so that any
  // number of them in a row is a possible stream (learner/transition_audit.h).
  static Transition Step() {
    Transition t;
    t.cell = 0;
    t.next_cell = 0;
    t.action = kStay;
    return t;
  }
  Envelope Batch(uint32_t sender, uint64_t seq, std::vector<Transition> ts,
                 std::vector<EpisodeSummary> episodes = {}, uint64_t incarnation = 77) {
    return {"run", sender, seq, EncodeBatch(sender, incarnation, 1, ts, episodes)};
  }
  uint64_t Dropped(DropReason reason) {
    auto it = learner_->dropped().find(std::string(DropReasonName(reason)));
    return it == learner_->dropped().end() ? 0 : it->second;
  }

  InprocBus bus_;
  InprocTransport transport_;
  std::unique_ptr<Learner> learner_;
};

TEST_F(IngestTest, AppliesAValidBatch) {
  learner_->Ingest(Batch(3, 1, {Step(), Step()}));
  EXPECT_EQ(learner_->transitions_total(), 2u);
  EXPECT_TRUE(learner_->dropped().empty());
}

TEST_F(IngestTest, DropsEachKindOfBadBatchAndCountsIt) {
  Envelope other = Batch(3, 1, {Step()});
  other.run_id = "another-run";
  learner_->Ingest(other);
  EXPECT_EQ(Dropped(DropReason::kRunId), 1u);

  learner_->Ingest({"run", 3, 1, "\xff\xff\xff garbage"});
  EXPECT_EQ(Dropped(DropReason::kDecode), 1u);

  proto::TransitionBatch future;
  future.set_schema(kWireSchema + 1);
  learner_->Ingest({"run", 3, 1, future.SerializeAsString()});
  EXPECT_EQ(Dropped(DropReason::kSchema), 1u);

  Envelope liar = Batch(3, 1, {Step()});
  liar.sender = 4;
  learner_->Ingest(liar);
  EXPECT_EQ(Dropped(DropReason::kSender), 1u);

  proto::TransitionBatch ragged;
  ragged.ParseFromString(Batch(3, 1, {Step()}).payload);
  ragged.add_cell(5);
  learner_->Ingest({"run", 3, 1, ragged.SerializeAsString()});
  EXPECT_EQ(Dropped(DropReason::kDims), 1u);

  for (auto bad : std::vector<void (*)(Transition&)>{
           [](Transition& t) { t.cell = 100; },      // off the map
           [](Transition& t) { t.next_cell = 22; },  // an obstacle of scene2_10x10
           [](Transition& t) { t.action = 5; }, [](Transition& t) { t.risk = 1000; },
           [](Transition& t) { t.layer = 4; }, [](Transition& t) { t.mask = 8; },
           [](Transition& t) { t.events.entered_target = 3; }}) {
    Transition t = Step();
    bad(t);
    learner_->Ingest(Batch(3, 1, {Step(), t}));
  }
  EXPECT_EQ(Dropped(DropReason::kRange), 7u);

  EpisodeSummary nan;
  nan.reward = std::nan("");
  nan.steps = 3;
  learner_->Ingest(Batch(3, 1, {Step()}, {nan}));
  EXPECT_EQ(Dropped(DropReason::kNonFinite), 1u);

  // Nothing of the above touched the tables.
  EXPECT_EQ(learner_->transitions_total(), 0u);
  for (double v : learner_->tables().main.values()) ASSERT_EQ(v, 0.0);
}

TEST_F(IngestTest, CountsDuplicatesAndGapsPerActor) {
  learner_->Ingest(Batch(1, 1, {Step()}));
  learner_->Ingest(Batch(1, 1, {Step()}));  // replayed
  learner_->Ingest(Batch(1, 5, {Step()}));  // 2, 3, 4 missing
  learner_->Ingest(Batch(2, 1, {Step()}));  // another actor has its own sequence
  EXPECT_EQ(Dropped(DropReason::kDuplicate), 1u);
  EXPECT_EQ(learner_->transitions_total(), 3u);
  const proto::Stats s = learner_->MakeStats(absl::Now());
  EXPECT_EQ(s.lost_total(), 3u);
  EXPECT_EQ(s.dropped_total(), 1u);
  ASSERT_EQ(s.actors_size(), 2);
  EXPECT_EQ(s.actors(0).lost(), 3u);
  EXPECT_EQ(s.actors(0).duplicates(), 1u);
  EXPECT_EQ(s.actors_alive(), 2u);
}

TEST_F(IngestTest, AnActorThatRestartsStartsANewSequence) {
  learner_->Ingest(Batch(1, 1, {Step()}));
  learner_->Ingest(Batch(1, 2, {Step()}));
  learner_->Ingest(Batch(1, 1, {Step()}, {}, 78));  // the same id, started again
  learner_->Ingest(Batch(1, 2, {Step()}, {}, 78));
  EXPECT_EQ(learner_->transitions_total(), 4u);
  EXPECT_EQ(learner_->MakeStats(absl::Now()).lost_total(), 0u);
  EXPECT_TRUE(learner_->dropped().empty());
}

TEST_F(IngestTest, TwoProcessesWithOneActorIdKeepTheirOwnSequences) {
  for (uint64_t seq = 1; seq <= 5; ++seq) {
    learner_->Ingest(Batch(1, seq, {Step()}, {}, 100));
    learner_->Ingest(Batch(1, seq, {Step()}, {}, 200));
  }
  EXPECT_EQ(learner_->transitions_total(), 10u);
  const proto::Stats s = learner_->MakeStats(absl::Now());
  EXPECT_EQ(s.lost_total(), 0u);
  EXPECT_TRUE(learner_->dropped().empty());
  ASSERT_EQ(s.actors_size(), 1);
  EXPECT_EQ(s.actors(0).processes(), 2u);
}

TEST_F(IngestTest, RefusesSequenceNumbersThatAreZeroOrJumpFarAhead) {
  learner_->Ingest(Batch(1, 0, {Step()}));               // sequences start at 1
  learner_->Ingest(Batch(1, 1 + kMaxSeqGap, {Step()}));  // a first batch far ahead
  learner_->Ingest(Batch(1, 1, {Step()}));
  // Someone who read the actor's incarnation in a snapshot pushes its sequence far ahead: the
  // actor's own next batches must still be taken.
  learner_->Ingest(Batch(1, 2 + kMaxSeqGap, {Step()}));
  learner_->Ingest(Batch(1, ~uint64_t{0}, {Step()}));
  learner_->Ingest(Batch(1, 2, {Step()}));
  learner_->Ingest(Batch(1, 1 + kMaxSeqGap, {Step()}));  // exactly the largest gap: lost
  EXPECT_EQ(Dropped(DropReason::kSequence), 4u);
  EXPECT_EQ(Dropped(DropReason::kDuplicate), 0u);
  EXPECT_EQ(learner_->transitions_total(), 3u);
  EXPECT_EQ(learner_->MakeStats(absl::Now()).lost_total(), kMaxSeqGap - 2);
}

TEST_F(IngestTest, RefusesSendersThatAreNoActorId) {
  learner_->Ingest(Batch(kMaxActorId + 1, 1, {Step()}));
  learner_->Ingest(Batch(kLearnerSender, 1, {Step()}));
  EXPECT_EQ(Dropped(DropReason::kSender), 2u);
  EXPECT_EQ(learner_->transitions_total(), 0u);
  EXPECT_EQ(learner_->MakeStats(absl::Now()).actors_size(), 0);
}

TEST_F(IngestTest, AFloodOfMadeUpProcessesKeepsTheStateBounded) {
  for (uint64_t incarnation = 1; incarnation <= 1000; ++incarnation) {
    learner_->Ingest(Batch(1, 1, {Step()}, {}, incarnation));
  }
  // All alive at once: past kMaxIncarnations the new ones are refused (learner_limits_test).
  EXPECT_EQ(learner_->transitions_total(), 16u);
  EXPECT_EQ(Dropped(DropReason::kIdentities), 1000u - 16);
  // Acknowledgements in the checkpoint (and every snapshot): one per process it keeps.
  EXPECT_LE(learner_->MakeCheckpoint().actors_size(), 16);
  EXPECT_EQ(learner_->MakeStats(absl::Now()).actors(0).processes(), 16u);
}

TEST_F(IngestTest, StatsCarryWhatEachActorReportsItDropped) {
  learner_->Ingest({"run", 2, 1, EncodeBatch(2, 9, 1, {Step()}, {}, 0, {{"stale", 3}})});
  learner_->Ingest(
      {"run", 2, 2, EncodeBatch(2, 9, 1, {Step()}, {}, 0, {{"stale", 5}, {"decode", 1}})});
  const proto::Stats s = learner_->MakeStats(absl::Now());
  ASSERT_EQ(s.actors_size(), 1);
  EXPECT_EQ(s.actors(0).dropped().at("stale"), 5u);  // the newest report, not a sum
  EXPECT_EQ(s.actors(0).dropped().at("decode"), 1u);
  EXPECT_EQ(s.dropped_total(), 0u);  // the learner itself dropped nothing
}

TEST_F(IngestTest, EpisodesAreLoggedWithTheirActor) {
  // A real episode (random actions) and its record, in one batch as an actor sends it.
  const RunSetup& setup = learner_->setup();
  GridWorld env(setup.terrain(), setup.params(), Rng(4, 6, Stream::kEnvironment));
  Observer observer(setup.variant().risk, setup.risk_states());
  Rng rng(4, 6, Stream::kPolicy);
  std::vector<Transition> ts;
  const EpisodeSummary s = RunEpisode(env, observer, setup.policy(), AgentTables(setup.layout()),
                                      1.0, rng, [&](const Transition& t, const GridWorld&) {
                                        ts.push_back(t);
                                        return true;
                                      });
  learner_->Ingest(Batch(6, 1, ts, {s}));
  ASSERT_EQ(learner_->episodes().size(), 1u);
  EXPECT_EQ(learner_->episodes()[0].actor, 6u);
  EXPECT_EQ(learner_->episodes()[0].summary.steps, s.steps);
  EXPECT_EQ(learner_->MakeStats(absl::Now()).episodes_total(), 1u);
}

}  // namespace
}  // namespace mndq
