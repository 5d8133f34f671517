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

// Every entry is owned by exactly one worker, the one whose contiguous range holds its state,
// and the ranges hold about as many entries each.
void ExpectOwnersPartition(const Model& model, int workers, int states) {
  std::vector<int> owner_of(model.observed_states(), -1);
  int previous = 0;
  for (int s = 0; s < states; ++s) {
    EXPECT_GE(model.Owner(s), previous) << "ranges are contiguous, in worker order";
    previous = model.Owner(s);
    EXPECT_LT(model.Owner(s), workers);
  }
  for (int w = 0; w < workers; ++w) {
    for (int32_t i : model.Owned(w)) {
      ASSERT_EQ(owner_of[i], -1) << "entry " << i << " owned twice";
      owner_of[i] = w;
      EXPECT_EQ(model.Owner(model.KeyState(model.entries()[i].key)), w);
    }
  }
  for (size_t i = 0; i < owner_of.size(); ++i) EXPECT_GE(owner_of[i], 0) << "entry " << i;
}

TEST(ModelTest, OwnersSplitTheStatesIntoRangesOfAboutEqualEntries) {
  TableLayout l = Layout();
  l.num_cells = 1000;
  l.num_risk_states = 1;
  l.layered = true;
  Model model(l);
  model.IndexOwners(2);  // no entries yet: halves of the states
  EXPECT_EQ(model.Owner(0), 0);
  EXPECT_EQ(model.Owner(999), 1);
  // Entries crowded into the last tenth of the map: the ranges follow them.
  for (int c = 900; c < 1000; ++c) model.Insert(At(c, 0, kNorth, c));
  model.IndexOwners(2);
  ExpectOwnersPartition(model, 2, 1000);
  EXPECT_NEAR(static_cast<double>(model.Owned(0).size()), 50, 2);
  EXPECT_EQ(model.Owner(100), 0);
  // A few more entries join the lists of the ranges drawn; many more draw them again.
  for (int c = 0; c < 10; ++c) model.Insert(At(c, 0, kNorth, c));
  model.IndexOwners(2);
  ExpectOwnersPartition(model, 2, 1000);
  EXPECT_EQ(model.Owned(0).size() + model.Owned(1).size(), 110u);
  for (int c = 10; c < 400; ++c) model.Insert(At(c, 0, kNorth, c));
  model.IndexOwners(3);
  ExpectOwnersPartition(model, 3, 1000);
  for (int w = 0; w < 3; ++w) EXPECT_NEAR(static_cast<double>(model.Owned(w).size()), 500 / 3.0, 3);
  // A restored model is indexed anew.
  std::vector<Model::Entry> kept(model.entries().begin(), model.entries().begin() + 5);
  ASSERT_TRUE(model.Restore(kept));
  model.IndexOwners(3);
  ExpectOwnersPartition(model, 3, 1000);
}

}  // namespace
}  // namespace mndq
