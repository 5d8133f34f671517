// Table deltas (common/wire/table_delta.h): what a delta holds, that applying it to its base
// gives the learner's tables (exactly, or within the tolerance), and that a malformed one is
// refused whole, by reason, before any table is touched.
#include "common/wire/table_delta.h"

#include <bit>
#include <cmath>
#include <initializer_list>
#include <limits>
#include <memory>
#include <string>

#include "common/run/run_setup.h"
#include "gmock/gmock.h"
#include "gtest/gtest.h"
#include "tests/common/test_config.h"

namespace mndq {
namespace {

using ::testing::ElementsAre;

// The rows a delta table holds, from its sparse_rows (proto/mndq.proto).
std::vector<uint32_t> SentRows(const proto::DeltaRows& t, int width) {
  std::vector<uint32_t> rows;
  uint32_t next = 0;
  for (uint32_t entry : t.sparse_rows()) {
    rows.push_back(next + (entry >> width));
    next = rows.back() + 1;
  }
  return rows;
}

// Main-table rows `rows` whole (DeltaRows.rows), their values 10, 11, ... in order.
proto::DeltaRows WholeRows(std::initializer_list<size_t> rows, int width) {
  proto::DeltaRows t;
  t.set_table(0);
  for (size_t r : rows) {
    t.add_rows(static_cast<uint32_t>(r));
    for (int a = 0; a < width; ++a) t.add_values(10 + t.values_size());
  }
  return t;
}

class TableDeltaTest : public testing::Test {
 protected:
  TableDeltaTest() : setup_(std::move(*RunSetup::FromConfig(TestConfig()))) {}
  AgentTables Tables() const { return AgentTables(setup_->layout()); }
  // Every table's values, in one vector, to compare tables whole.
  static std::vector<double> All(const AgentTables& t) {
    std::vector<double> all = t.main.values();
    for (const QTable* q : {&t.risk, &t.risk_by_behaviour, &t.patrol}) {
      all.insert(all.end(), q->values().begin(), q->values().end());
    }
    return all;
  }
  // Decodes `payload` for the run's layout: the reason it is refused, or nullopt.
  std::optional<DropReason> Refusal(const std::string& payload) {
    proto::TableDelta d;
    SnapshotInfo info;
    uint64_t base = 0;
    DropReason reason = DropReason::kDecode;
    if (DecodeDelta(payload, Tables(), &d, &info, &base, &reason)) return std::nullopt;
    return reason;
  }
  // A valid delta of version 2 on base 1 with one main row.
  proto::TableDelta Valid() {
    AgentTables t = Tables();
    DeltaEncoder encoder(setup_->layout());
    encoder.Keyframe(t);
    t.main.values()[0] = 1;  // a row, two of its values
    t.main.values()[1] = 1;
    size_t rows = 0;
    proto::TableDelta d;
    EXPECT_TRUE(d.ParseFromString(encoder.Encode(t, {.version = 2}, &rows)));
    return d;
  }
  std::unique_ptr<RunSetup> setup_;
};

TEST_F(TableDeltaTest, AppliedToItsBaseItGivesTheTablesExactly) {
  AgentTables learner = Tables();
  DeltaEncoder encoder(setup_->layout());
  encoder.Keyframe(learner);
  AgentTables actor = learner;
  for (uint64_t version = 2; version < 6; ++version) {
    // A few rows of each table change, by amounts large and tiny.
    learner.main.values()[version * 7] += 1.5;
    learner.main.values()[learner.main.values().size() - version] -= 1e-12;
    learner.risk.values()[version] = 0.25 * version;
    learner.risk_by_behaviour.values()[version + 3] = -2;
    learner.patrol.values()[version] += 3;
    size_t rows = 0;
    const std::string payload = encoder.Encode(
        learner, {.version = version, .transitions_applied = 10 * version, .epoch = 3}, &rows);
    EXPECT_GE(rows, 4u);
    proto::TableDelta d;
    SnapshotInfo info;
    uint64_t base = 0;
    DropReason reason = DropReason::kDecode;
    ASSERT_TRUE(DecodeDelta(payload, actor, &d, &info, &base, &reason)) << reason;
    EXPECT_EQ(base, version - 1);
    EXPECT_EQ(info.version, version);
    EXPECT_EQ(info.epoch, 3u);
    EXPECT_EQ(info.transitions_applied, 10 * version);
    ASSERT_TRUE(ApplyDelta(d, &actor));
    EXPECT_EQ(All(actor), All(learner)) << "version " << version;
  }
}

TEST_F(TableDeltaTest, HoldsOnlyTheValuesThatChanged) {
  AgentTables t = Tables();
  DeltaEncoder encoder(setup_->layout());
  encoder.Keyframe(t);
  size_t rows = 1;
  proto::TableDelta d;
  ASSERT_TRUE(d.ParseFromString(encoder.Encode(t, {.version = 2}, &rows)));
  EXPECT_EQ(rows, 0u);
  EXPECT_EQ(d.tables_size(), 0);
  // Two values of one row are one row, with those two values; a value of another row, another
  // row with that value alone.
  const int actions = t.main.actions();
  t.main.values()[2 * actions] = 1;
  t.main.values()[2 * actions + 1] = 2;
  t.main.values()[5 * actions + 4] = 3;
  ASSERT_TRUE(d.ParseFromString(encoder.Encode(t, {.version = 3}, &rows)));
  EXPECT_EQ(rows, 2u);
  ASSERT_EQ(d.tables_size(), 1);
  EXPECT_EQ(d.tables(0).table(), 0u);
  // Row 2 (2 past row -1, minus 1: 2), actions 0 and 1; row 5 (2 past row 2), action 4.
  EXPECT_THAT(d.tables(0).sparse_rows(),
              ElementsAre(2u << actions | 0b11, 2u << actions | 0b10000));
  EXPECT_EQ(d.tables(0).rows_size(), 0);
  EXPECT_THAT(d.tables(0).values(), ElementsAre(1, 2, 3));
  // The next delta is from those tables: nothing changed since.
  ASSERT_TRUE(d.ParseFromString(encoder.Encode(t, {.version = 4}, &rows)));
  EXPECT_EQ(rows, 0u);
}

TEST_F(TableDeltaTest, WithDirtyStatesOnlyTheirRowsAreComparedAndTheMarksDrained) {
  AgentTables t = Tables();
  const int per_state = t.main.tables(), actions = t.main.actions();
  DeltaEncoder encoder(setup_->layout());
  encoder.Keyframe(t);
  DirtyStates dirty(t.layout.NumStates());
  // State 3's last layer changed and is marked; state 1's first changed unmarked (a broken
  // caller): only the marked one is seen. A marked state that did not change sends nothing.
  t.main.Row(3, per_state - 1)[0] = 2;
  dirty.Mark(3);
  dirty.Mark(9);
  t.main.Row(1, 0)[0] = 7;
  t.risk.values()[actions] = 1;  // the small tables are compared whole
  size_t rows = 0;
  proto::TableDelta d;
  ASSERT_TRUE(d.ParseFromString(encoder.Encode(t, {.version = 2}, &rows, &dirty)));
  EXPECT_EQ(rows, 2u);
  ASSERT_EQ(d.tables_size(), 2);
  EXPECT_THAT(SentRows(d.tables(0), actions), ElementsAre(3 * per_state + per_state - 1));
  EXPECT_EQ(d.tables(1).table(), 1u);
  EXPECT_FALSE(dirty.marked(3));
  EXPECT_FALSE(dirty.marked(9));
  // After MarkAll every row is compared: state 1's change goes out now.
  dirty.MarkAll();
  ASSERT_TRUE(d.ParseFromString(encoder.Encode(t, {.version = 3}, &rows, &dirty)));
  EXPECT_EQ(rows, 1u);
  EXPECT_THAT(SentRows(d.tables(0), actions), ElementsAre(1 * per_state));
  EXPECT_FALSE(dirty.all());
}

// Float32 deltas: the actor holds exactly the learner's values rounded to float32, and a
// change too small to move the rounded value sends nothing.
TEST_F(TableDeltaTest, Float32DeltasGiveTheRoundedTablesAndSkipChangesBelowFloatPrecision) {
  AgentTables learner = Tables();
  DeltaEncoder encoder(setup_->layout(), 0, ValuePrecision::kFloat32);
  learner.main.values()[1] = 1.0 / 3;
  encoder.Keyframe(learner);
  AgentTables actor = learner;
  actor.main.values()[1] = static_cast<float>(1.0 / 3);  // what a float32 keyframe gives
  learner.main.values()[1] += 1e-12;                     // below float32's precision
  size_t rows = 1;
  proto::TableDelta d;
  ASSERT_TRUE(d.ParseFromString(encoder.Encode(learner, {.version = 2}, &rows)));
  EXPECT_EQ(rows, 0u);
  learner.main.values()[1] = 2.0 / 3;
  learner.patrol.values()[0] = -1e-7;
  ASSERT_TRUE(d.ParseFromString(encoder.Encode(learner, {.version = 3}, &rows)));
  EXPECT_EQ(rows, 2u);
  ASSERT_EQ(d.tables(0).values_size(), 0);
  ASSERT_EQ(d.tables(0).values_f32_size(), 0);
  // The one value that changed, as a step from the float32 the actor holds.
  ASSERT_EQ(d.tables(0).steps_f32_size(), 1);
  EXPECT_EQ(d.tables(0).steps_f32(0), std::bit_cast<int32_t>(static_cast<float>(2.0 / 3)) -
                                          std::bit_cast<int32_t>(static_cast<float>(1.0 / 3)));
  EXPECT_EQ(Refusal(d.SerializeAsString()), std::nullopt);
  ASSERT_TRUE(ApplyDelta(d, &actor));
  std::vector<double> rounded = All(learner);
  for (double& v : rounded) v = static_cast<float>(v);
  EXPECT_EQ(All(actor), rounded);
  // Values in two of the fields, or a float that is not finite, are refused whole.
  proto::TableDelta both = d;
  both.mutable_tables(0)->add_values(0);
  EXPECT_EQ(Refusal(both.SerializeAsString()), DropReason::kDims);
  proto::TableDelta nan = d;
  nan.mutable_tables(0)->clear_steps_f32();
  nan.mutable_tables(0)->add_values_f32(std::numeric_limits<float>::quiet_NaN());
  EXPECT_EQ(Refusal(nan.SerializeAsString()), DropReason::kNonFinite);
  nan.mutable_tables(0)->set_values_f32(0, 0.5f);
  nan.mutable_tables(0)->add_steps_f32(1);
  EXPECT_EQ(Refusal(nan.SerializeAsString()), DropReason::kDims);
}

// Steps are from the values the receiver holds: every value a float32 delta brings stays exact
// through sign changes, zeros and the step's wrap-around; steps that would give a value that is
// not finite are refused by ApplyDelta whole, before any value is written.
TEST_F(TableDeltaTest, StepsGiveExactFloatsAndOnesThatLeadToNaNWriteNothing) {
  AgentTables learner = Tables();
  DeltaEncoder encoder(setup_->layout(), 0, ValuePrecision::kFloat32);
  encoder.Keyframe(learner);
  AgentTables actor = learner;
  const double values[] = {1e-30, -3.5, 0.0, 7e20, -0.0, 1.0 / 3, -1e-7, 0.25};
  uint64_t version = 2;
  for (double value : values) {
    for (size_t i = 0; i < 5; ++i) learner.main.values()[i * 3] = value * (i + 1);
    learner.risk.values()[1] = -value;
    size_t rows = 0;
    proto::TableDelta d;
    ASSERT_TRUE(d.ParseFromString(encoder.Encode(learner, {.version = version++}, &rows)));
    ASSERT_EQ(Refusal(d.SerializeAsString()), std::nullopt);
    ASSERT_TRUE(ApplyDelta(d, &actor));
    for (size_t i = 0; i < learner.main.values().size(); ++i) {
      ASSERT_EQ(actor.main.values()[i], static_cast<float>(learner.main.values()[i]))
          << "value " << i << " after " << value;
    }
    ASSERT_EQ(actor.risk.values()[1], static_cast<float>(-value));
  }
  // The risk table's row 0 holds 0 and -0.25 (and main's row 0 a finite value): a step of 1 from 0
  // is finite (the smallest subnormal), and the step from -0.25 to the bits of a NaN is not.
  ASSERT_EQ(actor.risk.values()[0], 0.0);
  ASSERT_EQ(actor.risk.values()[1], -0.25);
  proto::TableDelta d;
  d.set_schema(kWireSchema);
  d.set_version(version);
  d.set_base_version(version - 1);
  // First a main-table value (finite), then the risk table's two.
  proto::DeltaRows* main = d.add_tables();
  main->set_table(0);
  main->add_sparse_rows(0b100);  // row 0, its third value
  main->add_steps_f32(5);
  proto::DeltaRows* t = d.add_tables();
  t->set_table(1);
  t->add_sparse_rows(0b11);  // row 0, its first two values
  t->add_steps_f32(1);
  t->add_steps_f32(static_cast<int32_t>(0x7fc00000u - std::bit_cast<uint32_t>(-0.25f)));
  ASSERT_EQ(Refusal(d.SerializeAsString()), std::nullopt);  // finite or not depends on the base
  const std::vector<double> before = All(actor);
  EXPECT_FALSE(ApplyDelta(d, &actor));
  EXPECT_EQ(All(actor), before);
  // With a finite step in its place, all three values are written.
  t->set_steps_f32(1, 1);
  const float main_before = static_cast<float>(actor.main.values()[2]);
  EXPECT_TRUE(ApplyDelta(d, &actor));
  EXPECT_EQ(actor.main.values()[2],
            std::bit_cast<float>(std::bit_cast<uint32_t>(main_before) + 5u));
  EXPECT_EQ(actor.risk.values()[0], std::numeric_limits<float>::denorm_min());
  EXPECT_EQ(actor.risk.values()[1], std::nextafter(-0.25f, -1.0f));
}

TEST_F(TableDeltaTest, WithAToleranceTheActorsTablesStayWithinIt) {
  const double tolerance = 0.01;
  AgentTables learner = Tables();
  DeltaEncoder encoder(setup_->layout(), tolerance);
  encoder.Keyframe(learner);
  AgentTables actor = learner;
  size_t total_rows = 0;
  for (uint64_t version = 2; version < 50; ++version) {
    // Row 0 creeps by a thousandth of 1 per version, row 1 doubles; row 2 is a far-field
    // value, a millionth, that creeps by a thousandth of itself.
    learner.main.values()[0] = 1 + 0.001 * version;
    learner.main.values()[learner.main.actions()] = std::pow(2.0, version);
    learner.main.values()[2 * learner.main.actions()] = 1e-6 * (1 + 0.001 * version);
    size_t rows = 0;
    proto::TableDelta d;
    ASSERT_TRUE(d.ParseFromString(encoder.Encode(learner, {.version = version}, &rows)));
    total_rows += rows;
    ASSERT_TRUE(ApplyDelta(d, &actor));
    for (size_t i = 0; i < learner.main.values().size(); ++i) {
      ASSERT_LE(std::abs(actor.main.values()[i] - learner.main.values()[i]),
                tolerance * std::abs(actor.main.values()[i]))
          << "value " << i << " at version " << version;
    }
  }
  // Row 1 every time; rows 0 and 2 the first time (from zero), then about every tenth time.
  EXPECT_GE(total_rows, 48u + 2 * 4u);
  EXPECT_LE(total_rows, 48u + 2 * 7u);
}

// The learner's sequence with float32 steps and a tolerance: deltas, and every few versions a
// keyframe whose version also goes out as a delta (exact), after which the keyframe is the
// base. An actor that only follows the deltas stays within the tolerance at every version and
// holds the keyframe's tables exactly at each keyframe, so the steps after it are from values
// the learner and the actor both hold; a value that turns from +0 to -0 (or back) goes out.
TEST_F(TableDeltaTest, AFollowerOfTheDeltasHoldsEachKeyframeExactlyWithATolerance) {
  for (double tolerance : {0.0, 0.01}) {
    AgentTables learner = Tables();
    DeltaEncoder encoder(setup_->layout(), tolerance, ValuePrecision::kFloat32);
    encoder.Keyframe(learner);
    DirtyStates dirty(learner.layout.NumStates());
    AgentTables actor = learner;
    for (uint64_t version = 2; version < 60; ++version) {
      // Values creeping by less than the tolerance, one growing, one oscillating in sign, and
      // one that turns -0 at a keyframe; each change marked as the learner marks it.
      for (int s = 0; s < 4; ++s) {
        learner.main.Row(s, 0)[1] = (s + 1) * (1 + 0.002 * version);
        dirty.Mark(s);
      }
      learner.main.Row(5, 0)[0] = std::pow(1.5, static_cast<double>(version % 20));
      learner.main.Row(6, 0)[2] = (version % 2 ? -1 : 1) * 0.001 * version;
      learner.main.Row(7, 0)[3] = version >= 9 ? -0.0 : 0.0;
      for (int s : {5, 6, 7}) dirty.Mark(s);
      const bool keyframe = version % 3 == 0;
      size_t rows = 0;
      proto::TableDelta d;
      ASSERT_TRUE(d.ParseFromString(
          encoder.Encode(learner, {.version = version}, &rows, &dirty, keyframe)));
      ASSERT_EQ(Refusal(d.SerializeAsString()), std::nullopt);
      ASSERT_TRUE(ApplyDelta(d, &actor)) << "version " << version;
      if (keyframe) encoder.Keyframe(learner);
      for (size_t i = 0; i < learner.main.values().size(); ++i) {
        const double sent = static_cast<float>(learner.main.values()[i]);
        const double held = actor.main.values()[i];
        if (keyframe || tolerance == 0) {
          ASSERT_EQ(std::bit_cast<uint64_t>(held), std::bit_cast<uint64_t>(sent))
              << "value " << i << " at version " << version << ", tolerance " << tolerance;
        } else {
          ASSERT_LE(std::abs(held - sent), tolerance * std::abs(held) + 1e-7 * std::abs(sent))
              << "value " << i << " at version " << version;
        }
      }
      // Version 9, where it turns -0, is a keyframe: without a tolerance, or with one, the
      // actor holds -0 from then on.
      EXPECT_EQ(std::signbit(actor.main.Row(7, 0)[3]), version >= 9) << "version " << version;
    }
  }
}

// A delta's rows as `rows` (not `sparse_rows`) carry every value: taken and applied as such.
TEST_F(TableDeltaTest, WholeRowsCarryEveryValue) {
  AgentTables tables = Tables();
  const int actions = tables.main.actions();
  proto::TableDelta d = Valid();
  *d.mutable_tables(0) = WholeRows({0, 3}, actions);
  EXPECT_EQ(Refusal(d.SerializeAsString()), std::nullopt);
  ASSERT_TRUE(ApplyDelta(d, &tables));
  for (int a = 0; a < actions; ++a) {
    EXPECT_EQ(tables.main.values()[a], 10 + a);
    EXPECT_EQ(tables.main.values()[3 * actions + a], 10 + actions + a);
  }
}

TEST_F(TableDeltaTest, RefusesMalformedDeltasByReason) {
  EXPECT_EQ(Refusal(Valid().SerializeAsString()), std::nullopt);
  EXPECT_EQ(Refusal("\xff\xff\xff"), DropReason::kDecode);
  const int actions = Tables().main.actions();
  const size_t main_rows = Tables().main.values().size() / actions;
  struct Case {
    const char* what;
    std::function<void(proto::TableDelta*)> change;
    DropReason reason;
  };
  const Case cases[] = {
      {"schema", [](proto::TableDelta* d) { d->set_schema(2); }, DropReason::kSchema},
      {"unknown table", [](proto::TableDelta* d) { d->mutable_tables(0)->set_table(4); },
       DropReason::kDims},
      {"a table twice", [](proto::TableDelta* d) { *d->add_tables() = d->tables(0); },
       DropReason::kDims},
      {"row past the table",
       [&](proto::TableDelta* d) {
         d->mutable_tables(0)->set_sparse_rows(0, static_cast<uint32_t>(main_rows) << actions | 1);
       },
       DropReason::kDims},
      {"rows past the table by their distances",
       [&](proto::TableDelta* d) {
         proto::DeltaRows* t = d->mutable_tables(0);
         t->set_sparse_rows(0, static_cast<uint32_t>(main_rows / 2) << actions | 1);
         t->add_sparse_rows(static_cast<uint32_t>(main_rows / 2) << actions | 1);
       },
       DropReason::kDims},
      {"a mask of no values",
       [](proto::TableDelta* d) { d->mutable_tables(0)->set_sparse_rows(0, 0); },
       DropReason::kDims},
      {"fewer values than the mask's bits",
       [](proto::TableDelta* d) { d->mutable_tables(0)->set_sparse_rows(0, 0b111); },
       DropReason::kDims},
      {"too few values",
       [](proto::TableDelta* d) { d->mutable_tables(0)->mutable_values()->RemoveLast(); },
       DropReason::kDims},
      {"too many values", [](proto::TableDelta* d) { d->mutable_tables(0)->add_values(0); },
       DropReason::kDims},
      {"rows and sparse rows", [](proto::TableDelta* d) { d->mutable_tables(0)->add_rows(3); },
       DropReason::kDims},
      {"whole rows not the row width",
       [](proto::TableDelta* d) {
         d->mutable_tables(0)->clear_sparse_rows();
         d->mutable_tables(0)->add_rows(0);
       },
       DropReason::kDims},
      {"whole rows past the table",
       [&](proto::TableDelta* d) { *d->mutable_tables(0) = WholeRows({main_rows}, actions); },
       DropReason::kDims},
      {"whole rows not ascending",
       [&](proto::TableDelta* d) {
         *d->mutable_tables(0) = WholeRows({1, 1}, actions);
       },
       DropReason::kDims},
      {"NaN",
       [](proto::TableDelta* d) {
         d->mutable_tables(0)->set_values(0, std::numeric_limits<double>::quiet_NaN());
       },
       DropReason::kNonFinite},
      {"infinity",
       [](proto::TableDelta* d) {
         d->mutable_tables(0)->set_values(1, std::numeric_limits<double>::infinity());
       },
       DropReason::kNonFinite},
      {"base not below the version", [](proto::TableDelta* d) { d->set_base_version(2); },
       DropReason::kRange},
      {"an ack's actor id", [](proto::TableDelta* d) { d->add_acks()->set_actor_id(1u << 20); },
       DropReason::kRange},
  };
  for (const Case& c : cases) {
    proto::TableDelta d = Valid();
    c.change(&d);
    EXPECT_EQ(Refusal(d.SerializeAsString()), c.reason) << c.what;
  }
}

TEST_F(TableDeltaTest, TrafficSaysWhatWasSentAgainstFullSnapshots) {
  proto::TableTraffic t;
  t.set_keyframes(2);
  t.set_keyframe_bytes(2000000);
  t.set_deltas(10);
  t.set_delta_bytes(500000);
  t.set_delta_rows(300);
  t.set_full_bytes(12000000);
  EXPECT_EQ(DescribeTraffic(t),
            "tables sent: 2 keyframes (2.00 MB), 10 deltas (0.50 MB, 300 rows): 20.8% of the "
            "bytes of full snapshots");
}

}  // namespace
}  // namespace mndq
