// Layer choice (eq. 6), the MNE game of Algorithm 1 (payoffs by hand), acting, and the
// patrolman's behaviour as the robot observes it.
#include "common/agent/policy.h"

#include <set>

#include "gtest/gtest.h"

namespace mndq {
namespace {

constexpr double kGamma = 0.9;

class PolicyTest : public testing::Test {
 protected:
  PolicyTest() : risk_(5, 8), tables_(Layout()) {
    params_.gamma = kGamma;
    params_.sensing_range = 5;
    params_.max_steps = 100;
  }
  TableLayout Layout() {
    TableLayout l;
    l.num_cells = 9;
    l.num_targets = 3;
    l.num_actions = 5;
    l.num_risk_states = RiskStates(5, 8).count();
    return l;
  }
  Policy MakePolicy(const char* algo) { return Policy(*VariantByName(algo), params_, risk_); }

  Params params_;
  RiskStates risk_;
  AgentTables tables_;
  Rng rng_{1, 0, Stream::kPolicy};
};

TEST_F(PolicyTest, ChoosesTheUncollectedLayerWithTheLargestValue) {
  const Policy policy = MakePolicy("mndq");
  tables_.main.Row(4, 0)[kNorth] = 0.3;
  tables_.main.Row(4, 1)[kEast] = 0.9;
  tables_.main.Row(4, 2)[kWest] = 0.5;
  tables_.main.Row(4, 3)[kSouth] = 5.0;  // the exit layer: not eligible before all targets
  EXPECT_EQ(policy.ChooseLayer(tables_, 4, 0b000, rng_), 1);
  EXPECT_EQ(policy.ChooseLayer(tables_, 4, 0b010, rng_), 2);
  EXPECT_EQ(policy.ChooseLayer(tables_, 4, 0b110, rng_), 0);
  EXPECT_EQ(policy.ChooseLayer(tables_, 4, 0b111, rng_), 3);
}

TEST_F(PolicyTest, BreaksLayerTiesAtRandom) {
  const Policy policy = MakePolicy("mndq");
  std::set<int> chosen;
  for (int i = 0; i < 200; ++i) chosen.insert(policy.ChooseLayer(tables_, 0, 0, rng_));
  EXPECT_EQ(chosen, (std::set<int>{0, 1, 2}));
}

TEST_F(PolicyTest, LayerCompletesOnlyOnItsOwnCell) {
  const TableLayout& l = tables_.layout;
  StepEvents e;
  e.entered_target = 1;
  EXPECT_TRUE(Policy::LayerCompleted(l, 1, e));
  EXPECT_FALSE(Policy::LayerCompleted(l, 0, e));
  EXPECT_FALSE(Policy::LayerCompleted(l, 3, e));
  StepEvents exit;
  exit.entered_exit = true;
  EXPECT_TRUE(Policy::LayerCompleted(l, 3, exit));
}

TEST_F(PolicyTest, ActsGreedilyOnTheLayerWhenThePatrolmanIsNotSeen) {
  const Policy policy = MakePolicy("mndq");
  tables_.main.Row(4, 2)[kWest] = 1.0;
  Observation obs;
  obs.cell = 4;
  for (int i = 0; i < 50; ++i) EXPECT_EQ(policy.Act(tables_, obs, 2, 0.0, rng_), kWest);
}

// The game of DESIGN §4, worked by hand. The patrolman is 2 cells east.
// Explore = E (Q_m), avoid = W (Q_m + Q_e: Q_e(S_e, W) = 5). The conditioned risk table:
//   Q_e^patrol(S_e, W) = −2, Q_e^track(S_e, W) = −1, Q_e^patrol(S_e, E) = 0, Q_e^track(S_e, E) =
//   −9.
// r11 = 0 − 2 = −2     r12 = 0 − 1 = −1
// r21 = 1 + 0 = 1      r22 = 1 − 9 = −8
// No saddle point (maximin −2, minimax −1): p1 = (r22 − r21)/(r11 − r12 − r21 + r22) = −9/−10.
class MneGameTest : public PolicyTest {
 protected:
  void SetUp() override {
    obs_.cell = 4;
    obs_.seen = true;
    obs_.offset = {2, 0};
    obs_.risk = risk_.Encode(2, 0);
    tables_.main.Row(4, 0)[kEast] = 1.0;
    tables_.risk.Row(obs_.risk, 0)[kWest] = 5.0;
    tables_.risk_by_behaviour.Row(obs_.risk, kPatrol)[kWest] = -2.0;
    tables_.risk_by_behaviour.Row(obs_.risk, kTrack)[kWest] = -1.0;
    tables_.risk_by_behaviour.Row(obs_.risk, kTrack)[kEast] = -9.0;
  }
  Observation obs_;
};

TEST_F(MneGameTest, PayoffsAreTheLearnedValues) {
  const Policy policy = MakePolicy("mndq");
  ASSERT_TRUE(policy.ThreatActive(obs_));
  const RiskGame game = policy.BuildGame(tables_, obs_, 0, rng_);
  EXPECT_EQ(game.avoid_action, kWest);
  EXPECT_EQ(game.explore_action, kEast);
  EXPECT_DOUBLE_EQ(game.payoff.r[0][0], -2.0);
  EXPECT_DOUBLE_EQ(game.payoff.r[0][1], -1.0);
  EXPECT_DOUBLE_EQ(game.payoff.r[1][0], 1.0);
  EXPECT_DOUBLE_EQ(game.payoff.r[1][1], -8.0);
  const MixedEquilibrium eq = SolveZeroSum2x2(game.payoff);
  EXPECT_FALSE(eq.pure);
  EXPECT_NEAR(eq.p[0], 0.9, 1e-12);
}

TEST_F(MneGameTest, ActsAvoidWithProbabilityP1AndCountsTheDecisions) {
  const Policy policy = MakePolicy("mndq");
  const int n = 20000;
  int avoid = 0;
  GameTally tally;
  for (int i = 0; i < n; ++i) {
    const int a = policy.Act(tables_, obs_, 0, 0.0, rng_, &tally);
    ASSERT_TRUE(a == kWest || a == kEast);
    avoid += a == kWest;
  }
  // Binomial(20000, 0.9): σ ≈ 0.0021 in rate; 5σ.
  EXPECT_NEAR(static_cast<double>(avoid) / n, 0.9, 5 * 0.0021);
  EXPECT_EQ(tally.games, n);
  EXPECT_EQ(tally.mixed, n);
  EXPECT_EQ(tally.same_action, 0);
  EXPECT_EQ(tally.avoid, avoid);
}

TEST_F(MneGameTest, APureGameIsCountedAsPure) {
  // A track that costs explore little: explore dominates (saddle at explore, track).
  tables_.risk_by_behaviour.Row(obs_.risk, kTrack)[kEast] = -1.5;
  const Policy policy = MakePolicy("mndq");
  GameTally tally;
  for (int i = 0; i < 100; ++i) EXPECT_EQ(policy.Act(tables_, obs_, 0, 0.0, rng_, &tally), kEast);
  EXPECT_EQ(tally.games, 100);
  EXPECT_EQ(tally.mixed, 0);
  EXPECT_EQ(tally.avoid, 0);
}

TEST_F(MneGameTest, Exp1PlaysNoGame) {
  const Policy policy = MakePolicy("exp1");
  GameTally tally;
  policy.Act(tables_, obs_, 0, 0.0, rng_, &tally);
  EXPECT_EQ(tally.games, 0);
}

// Observer::Approached: the patrolman's behaviour as the robot sees it.
TEST(ObserverTest, ApproachedMeansNearerTheRobotsOldCell) {
  Observation before;
  before.at = {3, 3};  // the robot
  before.seen = true;
  before.offset = {3, 0};  // patrolman at (6, 3)
  Observation after = before;
  after.at = {2, 3};      // the robot went west
  after.offset = {3, 0};  // patrolman at (5, 3): 2 from (3, 3), was 3
  EXPECT_TRUE(Observer::Approached(before, after));
  after.offset = {4, 0};  // patrolman stayed at (6, 3)
  EXPECT_FALSE(Observer::Approached(before, after));
  after.offset = {4, 1};  // patrolman went south to (6, 4): farther
  EXPECT_FALSE(Observer::Approached(before, after));
  after.seen = false;  // out of sight after the step: not seen to come nearer
  EXPECT_FALSE(Observer::Approached(before, after));
}

TEST_F(MneGameTest, Exp1ActsOnTheSumWithoutAGame) {
  const Policy policy = MakePolicy("exp1");
  for (int i = 0; i < 50; ++i) EXPECT_EQ(policy.Act(tables_, obs_, 0, 0.0, rng_), kWest);
}

TEST_F(MneGameTest, Exp2NeverSeesThePatrolman) {
  const Policy policy = MakePolicy("exp2");
  EXPECT_FALSE(policy.ThreatActive(obs_));
  for (int i = 0; i < 50; ++i) EXPECT_EQ(policy.Act(tables_, obs_, 0, 0.0, rng_), kEast);
}

TEST_F(MneGameTest, OutsideTheObservationRadiusTheGameIsOff) {
  params_.observation_radius = 1.5;
  const Policy policy = MakePolicy("mndq");
  EXPECT_FALSE(policy.ThreatActive(obs_));  // 2 cells away
  obs_.offset = {1, 1};
  EXPECT_TRUE(policy.ThreatActive(obs_));  // √2 ≤ 1.5
}

TEST(EpsilonGreedyTest, ExploresAtRateEpsilon) {
  Rng rng(5, 0, Stream::kPolicy);
  const double row[5] = {0, 0, 1, 0, 0};
  int greedy = 0;
  const int n = 20000;
  for (int i = 0; i < n; ++i) greedy += Policy::EpsilonGreedy(row, 5, 0.5, rng) == 2;
  // P(greedy) = 0.5 + 0.5/5 = 0.6; σ ≈ 0.0035; 5σ.
  EXPECT_NEAR(static_cast<double>(greedy) / n, 0.6, 5 * 0.0035);
}

}  // namespace
}  // namespace mndq
