// The payload checks of common/wire/wire.h that have no receiver state: run configurations, stats
// messages (as the monitor checks them), snapshots' sequence sanity, reported drop counts.
#include "common/wire/wire.h"

#include <cmath>
#include <limits>
#include <memory>
#include <optional>
#include <string>

#include "common/run/run_setup.h"
#include "gtest/gtest.h"
#include "tests/common/test_config.h"

namespace mndq {
namespace {

proto::RunConfig Config() { return TestConfig(); }

// The reason the check gives, nullopt when it accepts.
std::optional<DropReason> ConfigReason(const proto::RunConfig& c) {
  proto::RunConfig out;
  DropReason reason = DropReason::kDecode;
  if (DecodeConfig(c.SerializeAsString(), &out, &reason)) return std::nullopt;
  return reason;
}

TEST(DecodeConfigTest, AcceptsTheRunsConfiguration) {
  proto::RunConfig out;
  DropReason reason = DropReason::kDecode;
  ASSERT_TRUE(DecodeConfig(Config().SerializeAsString(), &out, &reason));
  EXPECT_EQ(out.map_hash(), Config().map_hash());
}

// A resumed learner given new limits or settings publishes the same run; another seed, map or
// parameter is another run.
TEST(SameRunTest, IgnoresLimitsAndSettingsOnly) {
  const proto::RunConfig c = Config();
  proto::RunConfig resumed = c;
  resumed.set_episodes(c.episodes() + 5);
  resumed.set_max_seconds(60);
  resumed.mutable_settings()->set_dds_domain(7);
  resumed.mutable_settings()->set_run_id("r");
  EXPECT_TRUE(SameRun(c, resumed));
  proto::RunConfig other = c;
  other.set_seed(c.seed() + 1);
  EXPECT_FALSE(SameRun(c, other));
  other = c;
  other.mutable_params()->set_alpha(c.params().alpha() / 2);
  EXPECT_FALSE(SameRun(c, other));
  other = c;
  other.set_map_hash("0");
  EXPECT_FALSE(SameRun(c, other));
}

TEST(DecodeConfigTest, DropsEachKindOfBadConfiguration) {
  proto::RunConfig out;
  DropReason reason = DropReason::kDecode;
  EXPECT_FALSE(DecodeConfig("\xff\xff\xff\xff", &out, &reason));
  EXPECT_EQ(reason, DropReason::kDecode);
  const std::string whole = Config().SerializeAsString();
  EXPECT_FALSE(DecodeConfig(whole.substr(0, whole.size() / 2), &out, &reason));
  EXPECT_EQ(reason, DropReason::kDecode);

  proto::RunConfig c = Config();
  c.set_schema_version(kWireSchema + 1);
  EXPECT_EQ(ConfigReason(c), DropReason::kSchema);
  c = Config();
  c.mutable_params()->set_alpha(std::nan(""));
  EXPECT_EQ(ConfigReason(c), DropReason::kRange);
  c = Config();
  c.mutable_params()->set_gamma(std::numeric_limits<double>::infinity());
  EXPECT_EQ(ConfigReason(c), DropReason::kRange);
  c = Config();
  c.set_map_text("R.#\n..");  // ragged, no exit
  EXPECT_EQ(ConfigReason(c), DropReason::kRange);
  c = Config();
  c.set_algo("ddpg-from-the-network");
  EXPECT_EQ(ConfigReason(c), DropReason::kRange);
  EXPECT_TRUE(out.map_text().empty());  // nothing written on failure
}

proto::Stats GoodStats() {
  proto::Stats s;
  s.set_schema(kWireSchema);
  s.set_run_id("r");
  s.set_elapsed_s(2.5);
  s.set_episodes_total(10);
  s.set_window_episodes(10);
  s.set_success_rate(0.5);
  s.set_actors_alive(1);
  (*s.mutable_dropped())[std::string(DropReasonName(DropReason::kDecode))] = 3;
  s.set_dropped_total(3);
  proto::ActorStats* a = s.add_actors();
  a->set_actor_id(4);
  a->set_lost(2);
  (*a->mutable_dropped())[std::string(DropReasonName(DropReason::kStale))] = 1;
  s.set_lost_total(2);
  s.set_table_version(40);
  proto::GreedyEval* g = s.mutable_eval();
  g->set_table_version(38);
  g->set_elapsed_s(2.0);
  g->set_episodes(20);
  g->set_success_rate(0.9);
  g->set_mean_collisions(0.1);
  g->set_mean_steps(44);
  g->set_mean_reward(3.5);
  g->set_eval_seconds(0.02);
  return s;
}

std::optional<DropReason> StatsReason(const proto::Stats& s) {
  proto::Stats out;
  DropReason reason = DropReason::kDecode;
  if (DecodeStats(s.SerializeAsString(), "r", &out, &reason)) return std::nullopt;
  return reason;
}

TEST(DecodeStatsTest, AcceptsTheLearnersStats) {
  EXPECT_EQ(StatsReason(GoodStats()), std::nullopt);
}

TEST(DecodeStatsTest, DropsEachKindOfBadStats) {
  proto::Stats out;
  DropReason reason = DropReason::kDecode;
  EXPECT_FALSE(DecodeStats("\x0a\xff\xff\xff\xff\x0f", "r", &out, &reason));  // length too long
  EXPECT_EQ(reason, DropReason::kDecode);

  using Edit = void (*)(proto::Stats&);
  const std::vector<std::pair<Edit, DropReason>> cases = {
      {[](proto::Stats& s) { s.set_schema(kWireSchema + 7); }, DropReason::kSchema},
      {[](proto::Stats& s) { s.set_run_id("other"); }, DropReason::kRunId},
      {[](proto::Stats& s) { s.set_mean_reward(std::nan("")); }, DropReason::kNonFinite},
      {[](proto::Stats& s) { s.set_transitions_per_s(-std::numeric_limits<double>::infinity()); },
       DropReason::kNonFinite},
      {[](proto::Stats& s) { s.mutable_actors(0)->set_blocked_s(std::nan("")); },
       DropReason::kNonFinite},
      {[](proto::Stats& s) { s.set_success_rate(1.5); }, DropReason::kRange},
      {[](proto::Stats& s) { s.set_elapsed_s(-1); }, DropReason::kRange},
      // The wall clock a watcher prints as JSON (issue 15).
      {[](proto::Stats& s) { s.set_unix_time(std::nan("")); }, DropReason::kNonFinite},
      {[](proto::Stats& s) { s.set_unix_time(-5); }, DropReason::kRange},
      {[](proto::Stats& s) { s.set_window_episodes(11); }, DropReason::kRange},
      {[](proto::Stats& s) { s.set_actors_alive(2); }, DropReason::kRange},
      {[](proto::Stats& s) { s.set_dropped_total(4); }, DropReason::kRange},
      {[](proto::Stats& s) { s.set_lost_total(0); }, DropReason::kRange},
      {[](proto::Stats& s) { s.mutable_actors(0)->set_actor_id(kMaxActorId + 1); },
       DropReason::kRange},
      {[](proto::Stats& s) {  // two counts that overflow and wrap to the total
         (*s.mutable_dropped())["a"] = std::numeric_limits<uint64_t>::max();
         (*s.mutable_dropped())["b"] = 2;
         s.set_dropped_total(4);
       },
       DropReason::kRange},
      {[](proto::Stats& s) {
         for (int i = 0; i <= kMaxReasons; ++i) (*s.mutable_dropped())[std::to_string(i)] = 0;
       },
       DropReason::kDims},
      {[](proto::Stats& s) { (*s.mutable_dropped())[std::string(kMaxReasonLength + 1, 'x')] = 0; },
       DropReason::kDims},
      {[](proto::Stats& s) {
         for (uint32_t i = 0; i <= kMaxActorId + 1; ++i) s.add_actors();
       },
       DropReason::kDims},
      // Issue 11: what no learner sends (it keeps kMaxActors ids, finite sums).
      {[](proto::Stats& s) {
         for (int i = 0; i < kMaxActors; ++i) s.add_actors();
       },
       DropReason::kDims},
      {[](proto::Stats& s) { s.mutable_actors(0)->set_blocked_s(1e300); }, DropReason::kRange},
      {[](proto::Stats& s) {  // an actor's counts that overflow
         (*s.mutable_actors(0)->mutable_dropped())["a"] = std::numeric_limits<uint64_t>::max();
       },
       DropReason::kRange},
      {[](proto::Stats& s) { s.set_run_id(std::string(kMaxStatsBytes, 'r')); },
       DropReason::kDecode},
      // The background evaluation (learner/background_eval.h).
      {[](proto::Stats& s) { s.mutable_eval()->set_mean_steps(std::nan("")); },
       DropReason::kNonFinite},
      {[](proto::Stats& s) { s.mutable_eval()->set_success_rate(1.01); }, DropReason::kRange},
      {[](proto::Stats& s) { s.mutable_eval()->set_mean_collisions(-1); }, DropReason::kRange},
      {[](proto::Stats& s) { s.mutable_eval()->set_episodes(-3); }, DropReason::kRange},
      {[](proto::Stats& s) { s.mutable_eval()->set_elapsed_s(3); }, DropReason::kRange},
      {[](proto::Stats& s) { s.mutable_eval()->set_table_version(41); }, DropReason::kRange},
  };
  for (const auto& [edit, want] : cases) {
    proto::Stats s = GoodStats();
    edit(s);
    EXPECT_EQ(StatsReason(s), want) << s.ShortDebugString().substr(0, 200);
  }
}

TEST(SnapshotFollowsTest, OrdersByEpochThenVersionAndRefusesAbsurdJumps) {
  DropReason reason = DropReason::kDecode;
  auto follows = [&](uint64_t held_epoch, uint64_t held_version, uint64_t epoch, uint64_t version) {
    reason = DropReason::kDecode;
    return SnapshotFollows({.version = held_version, .epoch = held_epoch},
                           {.version = version, .epoch = epoch}, &reason);
  };
  EXPECT_TRUE(follows(0, 0, 0, 1));  // the first table
  EXPECT_TRUE(follows(0, 5, 0, 6));
  EXPECT_TRUE(follows(0, 5, 1, 2));   // a resumed learner
  EXPECT_FALSE(follows(0, 0, 0, 0));  // no learner sends version 0
  EXPECT_EQ(reason, DropReason::kStale);
  EXPECT_FALSE(follows(0, 5, 0, 5));
  EXPECT_EQ(reason, DropReason::kStale);
  EXPECT_FALSE(follows(2, 5, 1, 900));
  EXPECT_EQ(reason, DropReason::kStale);
  EXPECT_TRUE(follows(0, 5, 0, 5 + kMaxVersionJump));
  EXPECT_FALSE(follows(0, 5, 0, 6 + kMaxVersionJump));
  EXPECT_EQ(reason, DropReason::kSequence);
  EXPECT_FALSE(follows(0, 5, 0, std::numeric_limits<uint64_t>::max()));
  EXPECT_EQ(reason, DropReason::kSequence);
  EXPECT_FALSE(follows(3, 5, 4 + kMaxEpochJump, 1));
  EXPECT_EQ(reason, DropReason::kSequence);
}

TEST(DecodeSnapshotTest, RefusesTooManyAcknowledgementsAndForeignActorIds) {
  const TableLayout layout = (*RunSetup::FromConfig(Config()))->layout();
  AgentTables tables(layout);
  SnapshotInfo info{.version = 1};
  info.acks.push_back({.actor_id = kMaxActorId + 1, .incarnation = 1, .seq = 1});
  DropReason reason = DropReason::kDecode;
  SnapshotInfo out;
  EXPECT_FALSE(DecodeSnapshot(EncodeSnapshot(tables, info), &tables, &out, &reason));
  EXPECT_EQ(reason, DropReason::kRange);
  info.acks.assign(kMaxAcks + 1, {.actor_id = 1, .incarnation = 1, .seq = 1});
  EXPECT_FALSE(DecodeSnapshot(EncodeSnapshot(tables, info), &tables, &out, &reason));
  EXPECT_EQ(reason, DropReason::kDims);
  info.acks.resize(kMaxAcks);
  EXPECT_TRUE(DecodeSnapshot(EncodeSnapshot(tables, info), &tables, &out, &reason));
}

// The patrolman's decision and the approached bit ride on each transition; impossible
// decisions, and arrays of another length, are dropped; an actor from before (no arrays) is
// read as no decisions.
TEST(DecodeBatchTest, CarriesThePatrolmansDecisionsAndRefusesImpossibleOnes) {
  auto setup = RunSetup::FromConfig(Config());
  ASSERT_TRUE(setup.ok());
  const TableLayout& layout = (*setup)->layout();
  Transition t;
  t.next_cell = 10;
  t.action = kSouth;
  t.risk = 3;
  t.next_risk = 4;
  t.events.approached = true;
  t.patrol = {.state = 5, .behaviour = kTrack, .next_state = layout.num_patrol_states - 1};
  DecodedBatch out;
  DropReason reason = DropReason::kDecode;
  auto decode = [&](const std::string& payload) {
    return DecodeBatch(payload, (*setup)->map(), (*setup)->params(), layout, &out, &reason);
  };
  ASSERT_TRUE(decode(EncodeBatch(1, 2, 3, {t}, {})));
  ASSERT_EQ(out.transitions.size(), 1u);
  EXPECT_TRUE(out.transitions[0].events.approached);
  EXPECT_EQ(out.transitions[0].patrol.state, 5);
  EXPECT_EQ(out.transitions[0].patrol.behaviour, kTrack);
  EXPECT_EQ(out.transitions[0].patrol.next_state, layout.num_patrol_states - 1);
  for (const PatrolDecision& bad :
       {PatrolDecision{.state = layout.num_patrol_states, .behaviour = kPatrol},
        PatrolDecision{.state = -1, .behaviour = kPatrol},
        PatrolDecision{.state = 5, .behaviour = kNoBehaviour},
        PatrolDecision{.state = 0, .behaviour = kTrack},
        PatrolDecision{.state = 0, .behaviour = kNoBehaviour, .next_state = 3},
        PatrolDecision{.state = 5, .behaviour = kTrack, .next_state = layout.num_patrol_states}}) {
    Transition b = t;
    b.patrol = bad;
    EXPECT_FALSE(decode(EncodeBatch(1, 2, 3, {b}, {}))) << bad.state << " " << int{bad.behaviour};
    EXPECT_EQ(reason, DropReason::kRange);
  }
  proto::TransitionBatch ragged;
  ASSERT_TRUE(ragged.ParseFromString(EncodeBatch(1, 2, 3, {t}, {})));
  ragged.add_patrol_behaviour(kPatrol);
  EXPECT_FALSE(decode(ragged.SerializeAsString()));
  EXPECT_EQ(reason, DropReason::kDims);
  proto::TransitionBatch old = ragged;
  old.clear_patrol_state();
  old.clear_patrol_behaviour();
  old.clear_patrol_next_state();
  ASSERT_TRUE(decode(old.SerializeAsString()));
  EXPECT_EQ(out.transitions[0].patrol.state, 0);
  EXPECT_EQ(out.transitions[0].patrol.behaviour, kNoBehaviour);
}

// Q_e^j and Q_p travel in snapshots; a snapshot from before them reads as zeros, one of another
// size is dropped.
TEST(DecodeSnapshotTest, CarriesTheConditionedRiskAndThePatrolmansTables) {
  const TableLayout layout = (*RunSetup::FromConfig(Config()))->layout();
  AgentTables tables(layout);
  tables.risk_by_behaviour.Row(2, kTrack)[kEast] = -3.5;
  tables.patrol.Row(7, 0)[kTrack] = 4.25;
  const std::string payload = EncodeSnapshot(tables, {.version = 1});
  AgentTables got(layout);
  SnapshotInfo info;
  DropReason reason = DropReason::kDecode;
  ASSERT_TRUE(DecodeSnapshot(payload, &got, &info, &reason));
  EXPECT_EQ(got.risk_by_behaviour.values(), tables.risk_by_behaviour.values());
  EXPECT_EQ(got.patrol.values(), tables.patrol.values());
  proto::TableSnapshot s;
  ASSERT_TRUE(s.ParseFromString(payload));
  s.clear_risk_by_behaviour();
  s.clear_patrol();
  ASSERT_TRUE(DecodeSnapshot(s.SerializeAsString(), &got, &info, &reason));
  EXPECT_EQ(got.patrol.Row(7, 0)[kTrack], 0.0);
  EXPECT_EQ(got.risk_by_behaviour.Row(2, kTrack)[kEast], 0.0);
  s.add_patrol(1.0);
  EXPECT_FALSE(DecodeSnapshot(s.SerializeAsString(), &got, &info, &reason));
  EXPECT_EQ(reason, DropReason::kDims);
}

// --wire_float32: every table as float32, about half the bytes, read back as the rounded
// values; a table in both fields, or a float that is not finite, is refused.
TEST(DecodeSnapshotTest, Float32ValuesAreHalfTheBytesAndReadBackRounded) {
  const TableLayout layout = (*RunSetup::FromConfig(Config()))->layout();
  AgentTables tables(layout);
  for (QTable* q : {&tables.main, &tables.risk, &tables.risk_by_behaviour, &tables.patrol}) {
    for (size_t i = 0; i < q->values().size(); ++i) q->values()[i] = 0.1 * i - 7e-9;
  }
  const std::string f64 = EncodeSnapshot(tables, {.version = 1});
  const std::string f32 = EncodeSnapshot(tables, {.version = 1}, ValuePrecision::kFloat32);
  EXPECT_LT(f32.size(), f64.size() * 0.51);
  AgentTables got(layout);
  SnapshotInfo info;
  DropReason reason = DropReason::kDecode;
  ASSERT_TRUE(DecodeSnapshot(f32, &got, &info, &reason)) << DropReasonName(reason);
  for (const auto& [sent, read] :
       {std::pair{&tables.main, &got.main}, std::pair{&tables.risk, &got.risk},
        std::pair{&tables.risk_by_behaviour, &got.risk_by_behaviour},
        std::pair{&tables.patrol, &got.patrol}}) {
    for (size_t i = 0; i < sent->values().size(); ++i) {
      ASSERT_EQ(read->values()[i], static_cast<float>(sent->values()[i])) << i;
    }
  }
  proto::TableSnapshot s;
  ASSERT_TRUE(s.ParseFromString(f32));
  s.add_risk(1.0);  // Q_e in both fields
  EXPECT_FALSE(DecodeSnapshot(s.SerializeAsString(), &got, &info, &reason));
  EXPECT_EQ(reason, DropReason::kDims);
  // A payload above the limit is refused before it is parsed (checkpoints pass a larger one).
  EXPECT_FALSE(DecodeSnapshot(f32, &got, &info, &reason, f32.size() - 1));
  EXPECT_EQ(reason, DropReason::kDecode);
  EXPECT_TRUE(DecodeSnapshot(f32, &got, &info, &reason, f32.size()));
  ASSERT_TRUE(s.ParseFromString(f32));
  s.set_patrol_f32(3, std::numeric_limits<float>::infinity());
  EXPECT_FALSE(DecodeSnapshot(s.SerializeAsString(), &got, &info, &reason));
  EXPECT_EQ(reason, DropReason::kNonFinite);
}

TEST(PeekSnapshotVersionTest, ReadsEpochAndVersionAsParsingDoes) {
  const TableLayout layout = (*RunSetup::FromConfig(Config()))->layout();
  AgentTables tables(layout);
  tables.main.values()[3] = 1.5;
  const std::string payload =
      EncodeSnapshot(tables, {.version = 77, .acks = {{.actor_id = 2, .seq = 9}}, .epoch = 5});
  uint64_t epoch = 0, version = 0;
  ASSERT_TRUE(PeekSnapshotVersion(payload, &epoch, &version));
  EXPECT_EQ(epoch, 5u);
  EXPECT_EQ(version, 77u);
  // A field given twice: the last one counts, as for the parser.
  proto::TableSnapshot s;
  ASSERT_TRUE(s.ParseFromString(payload));
  proto::TableSnapshot later;
  later.set_version(78);
  const std::string twice = payload + later.SerializeAsString();
  ASSERT_TRUE(s.ParseFromString(twice));
  ASSERT_TRUE(PeekSnapshotVersion(twice, &epoch, &version));
  EXPECT_EQ(version, s.version());
  EXPECT_EQ(epoch, 5u);
  // Not a message: a truncated one, a bad tag.
  EXPECT_FALSE(PeekSnapshotVersion(payload.substr(0, payload.size() - 3), &epoch, &version));
  EXPECT_FALSE(PeekSnapshotVersion(std::string("\x00\x01", 2), &epoch, &version));
  EXPECT_FALSE(PeekSnapshotVersion("\xff\xff\xff\xff", &epoch, &version));
}

TEST(DecodeBatchTest, CarriesTheActorsDropCountsWithinLimits) {
  const proto::RunConfig config = Config();
  auto setup = RunSetup::FromConfig(config);
  ASSERT_TRUE(setup.ok());
  Transition t;
  t.next_cell = 10;
  t.action = kSouth;
  DecodedBatch out;
  DropReason reason = DropReason::kDecode;
  const std::string stale(DropReasonName(DropReason::kStale));
  ASSERT_TRUE(DecodeBatch(EncodeBatch(1, 2, 3, {t}, {}, 0, {{stale, 4}}), (*setup)->map(),
                          (*setup)->params(), (*setup)->layout(), &out, &reason));
  EXPECT_EQ(out.dropped.at(stale), 4u);
  DropCounts many;
  for (int i = 0; i <= kMaxReasons; ++i) many[std::to_string(i)] = 1;
  EXPECT_FALSE(DecodeBatch(EncodeBatch(1, 2, 3, {t}, {}, 0, many), (*setup)->map(),
                           (*setup)->params(), (*setup)->layout(), &out, &reason));
  EXPECT_EQ(reason, DropReason::kDims);
}

// The largest batch an actor can send fits kMaxBatchBytes (the IDL bound of the transitions
// topic): kMaxBatchTransitions transitions with the largest values the wire takes, each
// ending an episode with a record of large counts, and every drop reason it may report.
TEST(DecodeBatchTest, TheLargestBatchAnActorCanSendFitsTheBound) {
  Transition t{.cell = 1 << 20,
               .mask = ~uint32_t{0},
               .risk = 1 << 20,
               .action = kNumActions - 1,
               .layer = 1 << 20,
               .events = {.bump = true,
                          .caught = true,
                          .collected = true,
                          .entered_exit = true,
                          .success = true,
                          .timeout = true,
                          .entered_target = -1},
               .next_cell = 1 << 20,
               .next_mask = ~uint32_t{0},
               .next_risk = 1 << 20,
               .patrol = {.state = 1 << 20, .behaviour = kTrack, .next_state = 1 << 20}};
  const std::vector<Transition> transitions(kMaxBatchTransitions, t);
  const EpisodeSummary record{.reward = -1e300,
                              .steps = 1 << 30,
                              .collisions = 1 << 30,
                              .targets = 1 << 30,
                              .success = true};
  const std::vector<EpisodeSummary> records(kMaxBatchTransitions, record);
  DropCounts dropped;
  for (int i = 0; i < kMaxReasons; ++i) {
    const std::string number = std::to_string(100 + i).substr(1);  // two digits
    dropped[std::string(kMaxReasonLength - number.size(), 'a') + number] = ~uint64_t{0};
  }
  const std::string payload = EncodeBatch(kMaxActorId, ~uint64_t{0}, ~uint64_t{0}, transitions,
                                          records, kMaxBlockedSeconds, dropped);
  EXPECT_LE(payload.size(), kMaxBatchBytes);
  EXPECT_LE(payload.size(), size_t{640000});  // as wire.h says
  EXPECT_LE(payload.size(), kMaxBatchHeaderBytes + kMaxBatchEntryBytes * 2 * kMaxBatchTransitions);
  // Each part alone within its per-entry bound, and with no records at all.
  const std::string transitions_only = EncodeBatch(1, 2, 3, transitions, {});
  EXPECT_LE(transitions_only.size(), kMaxBatchHeaderBytes + 48 * transitions.size());
  const std::string records_only = EncodeBatch(1, 2, 3, {}, records);
  EXPECT_LE(records_only.size(), kMaxBatchHeaderBytes + 32 * records.size());
}

// A real batch padded (an unknown field) beyond what its transitions take is refused.
TEST(DecodeBatchTest, RefusesABatchPaddedBeyondItsTransitions) {
  auto setup = RunSetup::FromConfig(Config());
  ASSERT_TRUE(setup.ok());
  Transition t;
  t.next_cell = 10;
  t.action = kSouth;
  const std::string batch = EncodeBatch(1, 2, 3, {t}, {});
  DecodedBatch out;
  DropReason reason = DropReason::kDecode;
  ASSERT_TRUE(
      DecodeBatch(batch, (*setup)->map(), (*setup)->params(), (*setup)->layout(), &out, &reason));
  // Field 1999, length-delimited, 100000 bytes.
  const std::string padded = batch + "\xfa\x7c\xa0\x8d\x06" + std::string(100000, 'x');
  EXPECT_FALSE(
      DecodeBatch(padded, (*setup)->map(), (*setup)->params(), (*setup)->layout(), &out, &reason));
  EXPECT_EQ(reason, DropReason::kDecode);
}

// Issue 11: two batches of blocked_s = 1e308 summed to infinity in the learner's stats.
TEST(DecodeBatchTest, RefusesBlockedTimesNoProcessCouldHaveWaited) {
  const proto::RunConfig config = Config();
  auto setup = RunSetup::FromConfig(config);
  ASSERT_TRUE(setup.ok());
  Transition t;
  t.next_cell = 10;
  t.action = kSouth;
  DecodedBatch out;
  DropReason reason = DropReason::kDecode;
  EXPECT_TRUE(DecodeBatch(EncodeBatch(1, 2, 3, {t}, {}, kMaxBlockedSeconds), (*setup)->map(),
                          (*setup)->params(), (*setup)->layout(), &out, &reason));
  for (double absurd : {1e308, 2 * kMaxBlockedSeconds}) {
    EXPECT_FALSE(DecodeBatch(EncodeBatch(1, 2, 3, {t}, {}, absurd), (*setup)->map(),
                             (*setup)->params(), (*setup)->layout(), &out, &reason));
    EXPECT_EQ(reason, DropReason::kRange) << absurd;
  }
}

// --max_steps near INT_MAX: the episode counts are checked in 64 bits.
std::unique_ptr<RunSetup> RunWithMaxSteps(int max_steps) {
  absl::StatusOr<GridMap> map = ParseMap("R.a\n..E\n", "wire_test");
  EXPECT_TRUE(map.ok()) << map.status();
  Params p;
  p.max_steps = max_steps;
  absl::StatusOr<std::unique_ptr<RunSetup>> setup = RunSetup::Create(*map, p, "mndq");
  EXPECT_TRUE(setup.ok()) << setup.status();
  return std::move(*setup);
}

std::optional<DropReason> DecodeEpisode(const RunSetup& setup, int steps, int collisions) {
  EpisodeSummary s;
  s.steps = steps;
  s.collisions = collisions;
  DecodedBatch out;
  DropReason reason = DropReason::kDecode;
  if (DecodeBatch(EncodeBatch(7, 1, 0, {}, {s}), setup.map(), setup.params(), setup.layout(), &out,
                  &reason)) {
    return std::nullopt;
  }
  return reason;
}

// With --max_steps near INT_MAX, 2·steps overflowed int (UBSan) before the check was made in
// 64 bits; a learner must refuse, not misjudge, an episode with impossible counts.
TEST(DecodeBatchTest, EpisodeCountsNearIntMaxAreCheckedWithoutOverflow) {
  const int kMax = std::numeric_limits<int>::max();
  const std::unique_ptr<RunSetup> setup = RunWithMaxSteps(kMax);
  EXPECT_EQ(DecodeEpisode(*setup, kMax, kMax), std::nullopt);
  EXPECT_EQ(DecodeEpisode(*setup, kMax / 2 + 1, kMax), std::nullopt);
  EXPECT_EQ(DecodeEpisode(*setup, 10, 21), DropReason::kRange);
  EXPECT_EQ(DecodeEpisode(*setup, 10, 20), std::nullopt);
  EXPECT_EQ(DecodeEpisode(*setup, 0, 0), DropReason::kRange);
}

}  // namespace
}  // namespace mndq
