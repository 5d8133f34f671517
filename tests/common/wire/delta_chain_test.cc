// DeltaChain (common/wire/delta_chain.h): deltas that come out of order wait for their base
// and are applied in turn; those of older tables, or past kMaxKept, are counted unused; the
// tables are never a mix of versions.
#include "common/wire/delta_chain.h"

#include <memory>
#include <string>
#include <vector>

#include "common/run/run_setup.h"
#include "common/wire/table_delta.h"
#include "gtest/gtest.h"
#include "tests/common/test_config.h"

namespace mndq {
namespace {

class DeltaChainTest : public testing::Test {
 protected:
  DeltaChainTest() : setup_(std::move(*RunSetup::FromConfig(TestConfig()))) {
    learner_.push_back(AgentTables(setup_->layout()));  // version 1, the keyframe
    DeltaEncoder encoder(setup_->layout());
    encoder.Keyframe(learner_[0]);
    // Versions 2..9 of epoch 1, each changing a few rows, and the delta to each.
    for (uint64_t version = 2; version <= 9; ++version) {
      AgentTables t = learner_.back();
      t.main.values()[version * 11] += version;
      t.risk.values()[version] -= 0.5;
      size_t rows = 0;
      const std::string payload = encoder.Encode(t, {.version = version, .epoch = 1}, &rows);
      Delta d;
      uint64_t base = 0;
      DropReason reason = DropReason::kDecode;
      EXPECT_TRUE(DecodeDelta(payload, t, &d.delta, &d.info, &base, &reason));
      EXPECT_EQ(base, version - 1);
      deltas_.push_back(std::move(d));
      learner_.push_back(std::move(t));
    }
  }
  struct Delta {
    proto::TableDelta delta;
    SnapshotInfo info;
  };
  // Keeps the delta to `version`.
  void Keep(DeltaChain* chain, uint64_t version) {
    const Delta& d = deltas_[version - 2];
    chain->Keep(d.delta, d.info, version - 1);
  }
  // The learner's tables of `version`.
  const AgentTables& At(uint64_t version) const { return learner_[version - 1]; }

  std::unique_ptr<RunSetup> setup_;
  std::vector<AgentTables> learner_;
  std::vector<Delta> deltas_;
};

TEST_F(DeltaChainTest, DeltasOutOfOrderAreAppliedInTurnOnceTheirBaseIsHeld) {
  DeltaChain chain;
  AgentTables held = At(1);
  uint64_t version = 1;
  std::vector<uint64_t> took;
  const auto advance = [&] {
    return chain.Advance(1, version, &held, [&](const SnapshotInfo& info) {
      version = info.version;
      took.push_back(info.version);
    });
  };
  Keep(&chain, 4);
  Keep(&chain, 3);
  EXPECT_EQ(advance(), 0u);  // 2 is missing: nothing moves
  EXPECT_EQ(version, 1u);
  EXPECT_EQ(held.main.values(), At(1).main.values());
  Keep(&chain, 2);
  EXPECT_EQ(advance(), 3u);
  EXPECT_EQ(took, (std::vector<uint64_t>{2, 3, 4}));
  EXPECT_EQ(held.main.values(), At(4).main.values());
  EXPECT_EQ(held.risk.values(), At(4).risk.values());
  EXPECT_EQ(chain.size(), 0u);
  EXPECT_EQ(chain.unused(), 0u);
}

TEST_F(DeltaChainTest, DeltasOfOlderTablesAreDroppedUnusedAndNeverApplied) {
  DeltaChain chain;
  // A keyframe of version 6 is held; the deltas to 3 and 5 came late, the one to 7 is next.
  AgentTables held = At(6);
  Keep(&chain, 3);
  Keep(&chain, 5);
  Keep(&chain, 7);
  uint64_t version = 6;
  EXPECT_EQ(chain.Advance(1, version, &held, [&](const SnapshotInfo& i) { version = i.version; }),
            1u);
  EXPECT_EQ(version, 7u);
  EXPECT_EQ(held.main.values(), At(7).main.values());
  EXPECT_EQ(chain.unused(), 2u);
  EXPECT_EQ(chain.size(), 0u);
}

TEST_F(DeltaChainTest, AnotherEpochsDeltasDoNotApply) {
  DeltaChain chain;
  AgentTables held = At(1);
  Keep(&chain, 2);
  // The tables held are version 1 of epoch 2 (a learner that took over): epoch 1's delta from
  // version 1 is not theirs, and it is of older tables.
  EXPECT_EQ(chain.Advance(2, 1, &held, [](const SnapshotInfo&) { FAIL(); }), 0u);
  EXPECT_EQ(held.main.values(), At(1).main.values());
  EXPECT_EQ(chain.unused(), 1u);
}

// A delta whose steps give a value that is not finite on the tables held (ApplyDelta) is
// refused: the tables stay at its base, and the deltas after it wait for a keyframe.
TEST_F(DeltaChainTest, ARefusedDeltaStopsTheChainAndLeavesTheTables) {
  DeltaChain chain;
  AgentTables held = At(1);
  Delta bad = deltas_[0];  // to version 2: main's one value and risk's one value
  proto::DeltaRows* main = bad.delta.mutable_tables(0);
  ASSERT_EQ(main->table(), 0u);
  ASSERT_EQ(main->values_size(), 1);
  main->clear_values();
  main->add_steps_f32(0x7fc00000);  // from the 0 held: a NaN
  chain.Keep(bad.delta, bad.info, 1);
  Keep(&chain, 3);
  uint64_t version = 1;
  EXPECT_EQ(chain.Advance(1, version, &held, [&](const SnapshotInfo& i) { version = i.version; }),
            0u);
  EXPECT_EQ(version, 1u);
  EXPECT_EQ(held.main.values(), At(1).main.values());
  EXPECT_EQ(held.risk.values(), At(1).risk.values());
  EXPECT_EQ(chain.refused(), 1u);
  EXPECT_EQ(chain.size(), 1u);  // the delta to 3, whose base was never reached
  // A keyframe of version 3 passes it.
  held = At(3);
  EXPECT_EQ(chain.Advance(1, 3, &held, [](const SnapshotInfo&) { FAIL(); }), 0u);
  EXPECT_EQ(chain.unused(), 1u);
}

TEST_F(DeltaChainTest, AtMostKMaxKeptWaitTheOldestGoFirst) {
  DeltaChain chain;
  for (size_t i = 0; i < DeltaChain::kMaxKept + 3; ++i) {
    // Deltas from bases 100 on, never reached.
    chain.Keep(deltas_[0].delta, {.version = 101 + i, .epoch = 1}, 100 + i);
  }
  EXPECT_EQ(chain.size(), DeltaChain::kMaxKept);
  EXPECT_EQ(chain.unused(), 3u);
  chain.Clear();
  EXPECT_EQ(chain.size(), 0u);
  EXPECT_EQ(chain.unused(), DeltaChain::kMaxKept + 3);
}

}  // namespace
}  // namespace mndq
