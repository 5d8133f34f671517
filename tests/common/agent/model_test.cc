#include "common/agent/model.h"

#include <set>

#include "gtest/gtest.h"

namespace mndq {
namespace {

TableLayout Layout() {
  TableLayout l;
  l.num_cells = 6;
  l.num_targets = 2;
  l.num_risk_states = 4;
  l.num_actions = 5;
  return l;
}

Transition At(int cell, int risk, int action, int next_cell) {
  Transition t;
  t.cell = cell;
  t.risk = risk;
  t.action = action;
  t.next_cell = next_cell;
  t.next_risk = risk;
  t.layer = 1;
  return t;
}

TEST(ModelTest, KeepsTheLastOutcomeOfEachObservedTriple) {
  Model model(Layout());
  EXPECT_TRUE(model.empty());
  model.Insert(At(2, 3, kEast, 3));
  Transition again = At(2, 3, kEast, 4);
  again.events.caught = true;
  model.Insert(again);
  const Model::Entry* e = model.Find(2, 3);
  ASSERT_NE(e, nullptr);
  ASSERT_NE(e->Find(kEast), nullptr);
  EXPECT_EQ(e->Find(kEast)->next_cell, 4);
  EXPECT_TRUE(e->Find(kEast)->events.caught);
  EXPECT_EQ(e->Find(kWest), nullptr);
  EXPECT_EQ(model.Find(2, 2), nullptr);  // another S_e
  EXPECT_EQ(model.observed_states(), 1u);
  EXPECT_EQ(e->layer, 1);
  EXPECT_EQ(model.KeyState(e->key), 2);
  EXPECT_EQ(model.KeyRisk(e->key), 3);
}

TEST(ModelTest, RandomObservedActionPicksOnlyObservedOnesAndAllOfThem) {
  Model model(Layout());
  model.Insert(At(1, 0, kNorth, 0));
  model.Insert(At(1, 0, kStay, 1));
  Rng rng(1, 0, Stream::kPlanning);
  std::set<int> seen;
  for (int i = 0; i < 200; ++i) seen.insert(model.Find(1, 0)->RandomObservedAction(rng));
  EXPECT_EQ(seen, (std::set<int>{kNorth, kStay}));
}

TEST(ModelTest, SamplesObservedStatesUniformly) {
  Model model(Layout());
  model.Insert(At(0, 0, kNorth, 0));
  model.Insert(At(0, 0, kSouth, 1));  // same (S, S_e): must not count twice
  model.Insert(At(5, 2, kEast, 5));
  Rng rng(3, 0, Stream::kPlanning);
  int first = 0;
  const int n = 20000;
  for (int i = 0; i < n; ++i) first += model.Sample(rng).key == 0;
  // Binomial(20000, 1/2): σ ≈ 71; 5σ leaves a false failure once in millions of runs.
  EXPECT_NEAR(first, n / 2, 5 * 71);
}

}  // namespace
}  // namespace mndq
