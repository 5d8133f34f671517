// The payload checks of common/wire.h that have no receiver state: run configurations, stats
// messages (as the monitor checks them), snapshots' sequence sanity, reported drop counts.
#include "common/wire/wire.h"

#include <cmath>
#include <limits>
#include <memory>

#include "common/run/run_setup.h"
#include "gtest/gtest.h"
#include "tests/common/test_config.h"

namespace mndq {
namespace {

proto::RunConfig Config() { return TestConfig(); }

const char* ConfigReason(const proto::RunConfig& c) {
  proto::RunConfig out;
  const char* reason = "accepted";
  DecodeConfig(c.SerializeAsString(), &out, &reason);
  return reason;
}

TEST(DecodeConfigTest, AcceptsTheRunsConfiguration) {
  proto::RunConfig out;
  const char* reason = nullptr;
  ASSERT_TRUE(DecodeConfig(Config().SerializeAsString(), &out, &reason));
  EXPECT_EQ(out.map_hash(), Config().map_hash());
}

TEST(DecodeConfigTest, DropsEachKindOfBadConfiguration) {
  proto::RunConfig out;
  const char* reason = nullptr;
  EXPECT_FALSE(DecodeConfig("\xff\xff\xff\xff", &out, &reason));
  EXPECT_STREQ(reason, kDropDecode);
  const std::string whole = Config().SerializeAsString();
  EXPECT_FALSE(DecodeConfig(whole.substr(0, whole.size() / 2), &out, &reason));
  EXPECT_STREQ(reason, kDropDecode);

  proto::RunConfig c = Config();
  c.set_schema_version(kWireSchema + 1);
  EXPECT_STREQ(ConfigReason(c), kDropSchema);
  c = Config();
  c.mutable_params()->set_alpha(std::nan(""));
  EXPECT_STREQ(ConfigReason(c), kDropRange);
  c = Config();
  c.mutable_params()->set_gamma(std::numeric_limits<double>::infinity());
  EXPECT_STREQ(ConfigReason(c), kDropRange);
  c = Config();
  c.set_map_text("R.#\n..");  // ragged, no exit
  EXPECT_STREQ(ConfigReason(c), kDropRange);
  c = Config();
  c.set_algo("ddpg-from-the-network");
  EXPECT_STREQ(ConfigReason(c), kDropRange);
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
  (*s.mutable_dropped())[kDropDecode] = 3;
  s.set_dropped_total(3);
  proto::ActorStats* a = s.add_actors();
  a->set_actor_id(4);
  a->set_lost(2);
  (*a->mutable_dropped())[kDropStale] = 1;
  s.set_lost_total(2);
  return s;
}

const char* StatsReason(const proto::Stats& s) {
  proto::Stats out;
  const char* reason = "accepted";
  DecodeStats(s.SerializeAsString(), "r", &out, &reason);
  return reason;
}

TEST(DecodeStatsTest, AcceptsTheLearnersStats) { EXPECT_STREQ(StatsReason(GoodStats()), "accepted"); }

TEST(DecodeStatsTest, DropsEachKindOfBadStats) {
  proto::Stats out;
  const char* reason = nullptr;
  EXPECT_FALSE(DecodeStats("\x0a\xff\xff\xff\xff\x0f", "r", &out, &reason));  // length too long
  EXPECT_STREQ(reason, kDropDecode);

  using Edit = void (*)(proto::Stats&);
  const std::vector<std::pair<Edit, const char*>> cases = {
      {[](proto::Stats& s) { s.set_schema(kWireSchema + 7); }, kDropSchema},
      {[](proto::Stats& s) { s.set_run_id("other"); }, kDropRunId},
      {[](proto::Stats& s) { s.set_mean_reward(std::nan("")); }, kDropNonFinite},
      {[](proto::Stats& s) { s.set_transitions_per_s(-std::numeric_limits<double>::infinity()); },
       kDropNonFinite},
      {[](proto::Stats& s) { s.mutable_actors(0)->set_blocked_s(std::nan("")); }, kDropNonFinite},
      {[](proto::Stats& s) { s.set_success_rate(1.5); }, kDropRange},
      {[](proto::Stats& s) { s.set_elapsed_s(-1); }, kDropRange},
      {[](proto::Stats& s) { s.set_window_episodes(11); }, kDropRange},
      {[](proto::Stats& s) { s.set_actors_alive(2); }, kDropRange},
      {[](proto::Stats& s) { s.set_dropped_total(4); }, kDropRange},
      {[](proto::Stats& s) { s.set_lost_total(0); }, kDropRange},
      {[](proto::Stats& s) { s.mutable_actors(0)->set_actor_id(kMaxActorId + 1); }, kDropRange},
      {[](proto::Stats& s) {  // two counts that overflow and wrap to the total
         (*s.mutable_dropped())["a"] = std::numeric_limits<uint64_t>::max();
         (*s.mutable_dropped())["b"] = 2;
         s.set_dropped_total(4);
       },
       kDropRange},
      {[](proto::Stats& s) {
         for (int i = 0; i <= kMaxReasons; ++i) (*s.mutable_dropped())[std::to_string(i)] = 0;
       },
       kDropDims},
      {[](proto::Stats& s) { (*s.mutable_dropped())[std::string(kMaxReasonLength + 1, 'x')] = 0; },
       kDropDims},
      {[](proto::Stats& s) {
         for (uint32_t i = 0; i <= kMaxActorId + 1; ++i) s.add_actors();
       },
       kDropDims},
  };
  for (const auto& [edit, want] : cases) {
    proto::Stats s = GoodStats();
    edit(s);
    EXPECT_STREQ(StatsReason(s), want) << s.ShortDebugString().substr(0, 200);
  }
}

TEST(SnapshotFollowsTest, OrdersByEpochThenVersionAndRefusesAbsurdJumps) {
  const char* reason = nullptr;
  auto follows = [&](uint64_t held_epoch, uint64_t held_version, uint64_t epoch,
                     uint64_t version) {
    reason = "accepted";
    return SnapshotFollows({held_version, 0, false, 0, {}, held_epoch},
                           {version, 0, false, 0, {}, epoch}, &reason);
  };
  EXPECT_TRUE(follows(0, 0, 0, 1));   // the first table
  EXPECT_TRUE(follows(0, 5, 0, 6));
  EXPECT_TRUE(follows(0, 5, 1, 2));   // a resumed learner
  EXPECT_FALSE(follows(0, 0, 0, 0));  // no learner sends version 0
  EXPECT_STREQ(reason, kDropStale);
  EXPECT_FALSE(follows(0, 5, 0, 5));
  EXPECT_STREQ(reason, kDropStale);
  EXPECT_FALSE(follows(2, 5, 1, 900));
  EXPECT_STREQ(reason, kDropStale);
  EXPECT_TRUE(follows(0, 5, 0, 5 + kMaxVersionJump));
  EXPECT_FALSE(follows(0, 5, 0, 6 + kMaxVersionJump));
  EXPECT_STREQ(reason, kDropSequence);
  EXPECT_FALSE(follows(0, 5, 0, std::numeric_limits<uint64_t>::max()));
  EXPECT_STREQ(reason, kDropSequence);
  EXPECT_FALSE(follows(3, 5, 4 + kMaxEpochJump, 1));
  EXPECT_STREQ(reason, kDropSequence);
}

TEST(DecodeSnapshotTest, RefusesTooManyAcknowledgementsAndForeignActorIds) {
  const TableLayout layout = (*RunSetup::FromConfig(Config()))->layout();
  AgentTables tables(layout);
  SnapshotInfo info{1, 0, false, 0, {}, 0};
  info.acks.push_back({kMaxActorId + 1, 1, 1});
  const char* reason = nullptr;
  SnapshotInfo out;
  EXPECT_FALSE(DecodeSnapshot(EncodeSnapshot(tables, info), &tables, &out, &reason));
  EXPECT_STREQ(reason, kDropRange);
  info.acks.assign(kMaxAcks + 1, {1, 1, 1});
  EXPECT_FALSE(DecodeSnapshot(EncodeSnapshot(tables, info), &tables, &out, &reason));
  EXPECT_STREQ(reason, kDropDims);
  info.acks.resize(kMaxAcks);
  EXPECT_TRUE(DecodeSnapshot(EncodeSnapshot(tables, info), &tables, &out, &reason));
}

TEST(DecodeBatchTest, CarriesTheActorsDropCountsWithinLimits) {
  const proto::RunConfig config = Config();
  auto setup = RunSetup::FromConfig(config);
  ASSERT_TRUE(setup.ok());
  Transition t;
  t.next_cell = 10;
  t.action = kSouth;
  DecodedBatch out;
  const char* reason = nullptr;
  ASSERT_TRUE(DecodeBatch(EncodeBatch(1, 2, 3, {t}, {}, 0, {{kDropStale, 4}}), (*setup)->map(),
                          (*setup)->params(), (*setup)->layout(), &out, &reason));
  EXPECT_EQ(out.dropped.at(kDropStale), 4u);
  DropCounts many;
  for (int i = 0; i <= kMaxReasons; ++i) many[std::to_string(i)] = 1;
  EXPECT_FALSE(DecodeBatch(EncodeBatch(1, 2, 3, {t}, {}, 0, many), (*setup)->map(),
                           (*setup)->params(), (*setup)->layout(), &out, &reason));
  EXPECT_STREQ(reason, kDropDims);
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

const char* DecodeEpisode(const RunSetup& setup, int steps, int collisions) {
  EpisodeSummary s;
  s.steps = steps;
  s.collisions = collisions;
  DecodedBatch out;
  const char* reason = nullptr;
  const bool ok = DecodeBatch(EncodeBatch(7, 1, 0, {}, {s}), setup.map(), setup.params(),
                              setup.layout(), &out, &reason);
  return ok ? "ok" : reason;
}

// With --max_steps near INT_MAX, 2·steps overflowed int (UBSan) before the check was made in
// 64 bits; a learner must refuse, not misjudge, an episode with impossible counts.
TEST(DecodeBatchTest, EpisodeCountsNearIntMaxAreCheckedWithoutOverflow) {
  const int kMax = std::numeric_limits<int>::max();
  const std::unique_ptr<RunSetup> setup = RunWithMaxSteps(kMax);
  EXPECT_STREQ(DecodeEpisode(*setup, kMax, kMax), "ok");
  EXPECT_STREQ(DecodeEpisode(*setup, kMax / 2 + 1, kMax), "ok");
  EXPECT_STREQ(DecodeEpisode(*setup, 10, 21), kDropRange);
  EXPECT_STREQ(DecodeEpisode(*setup, 10, 20), "ok");
  EXPECT_STREQ(DecodeEpisode(*setup, 0, 0), kDropRange);
}

}  // namespace
}  // namespace mndq
