// Q updates of all tables (eq. 5, eq. 10, Algorithm 2 lines 8–11) against numbers worked out by
// hand, and planning (lines 12–25) replaying the model.
#include "common/agent/dyna_learner.h"

#include "gtest/gtest.h"

namespace mndq {
namespace {

constexpr double kAlpha = 0.5;
constexpr double kGamma = 0.9;

Params HandParams() {
  Params p;
  p.alpha = kAlpha;
  p.gamma = kGamma;
  p.planning_steps = 0;
  p.sensing_range = 2;
  p.max_steps = 100;
  return p;
}

// 4 cells, 1 target: layer 0 is the target, layer 1 the exit.
TableLayout HandLayout(bool layered, const RiskStates& risk) {
  TableLayout l;
  l.layered = layered;
  l.risk = layered;
  l.num_cells = 4;
  l.num_targets = 1;
  l.num_actions = 5;
  l.num_risk_states = layered ? risk.count() : 1;
  l.num_patrol_states = 10;
  return l;
}

class DynaLearnerTest : public testing::Test {
 protected:
  DynaLearnerTest()
      : risk_(2, 8),
        learner_(*VariantByName("mndq"), HandParams(), risk_, HandLayout(true, risk_),
                 Rng(1, Rng::kLearnerOwner, Stream::kPlanning)) {}

  double& Q(int cell, int layer, int action) {
    return learner_.mutable_tables().main.Row(cell, layer)[action];
  }
  double& Qe(int risk, int action) { return learner_.mutable_tables().risk.Row(risk, 0)[action]; }

  RiskStates risk_;
  DynaLearner learner_;
};

TEST_F(DynaLearnerTest, BumpUpdatesEveryLayerWithBootstrap) {
  Q(0, 0, kWest) = 1.0;
  Q(0, 0, kNorth) = 2.0;  // max of layer 0 at S' = S (a bump stays)
  Transition t;
  t.cell = t.next_cell = 0;
  t.action = kWest;
  t.events.bump = true;
  learner_.Update(t);
  // Layer 0: 1 + 0.5·(−10 + 0.9·2 − 1) = −3.6. Layer 1: 0 + 0.5·(−10 + 0.9·0 − 0) = −5.
  EXPECT_DOUBLE_EQ(Q(0, 0, kWest), -3.6);
  EXPECT_DOUBLE_EQ(Q(0, 1, kWest), -5.0);
  // Q_e: not caught, reward 0, S_e = S'_e = 0: stays 0.
  EXPECT_DOUBLE_EQ(Qe(0, kWest), 0.0);
}

TEST_F(DynaLearnerTest, EnteringATargetIsTerminalForItsLayerOnly) {
  Q(1, 0, kNorth) = 3.0;  // would be bootstrapped if layer 0 were not terminal
  Q(1, 1, kNorth) = 2.0;
  Transition t;
  t.cell = 0;
  t.next_cell = 1;
  t.action = kEast;
  t.events.entered_target = 0;
  t.events.collected = true;
  learner_.Update(t);
  EXPECT_DOUBLE_EQ(Q(0, 0, kEast), 0.5 * 1.0);              // R_0 = +1, no bootstrap
  EXPECT_DOUBLE_EQ(Q(0, 1, kEast), 0.5 * (0 + 0.9 * 2.0));  // exit layer: step 0, bootstrap
}

TEST_F(DynaLearnerTest, RiskTableLearnsTheCollisionReward) {
  const int s_e = risk_.Encode(1, 0), s_e_next = risk_.Encode(0, 1);
  Qe(s_e_next, kStay) = 4.0;
  Transition t;
  t.cell = 0;
  t.next_cell = 1;
  t.action = kEast;
  t.risk = s_e;
  t.next_risk = s_e_next;
  t.events.caught = true;
  learner_.Update(t);
  EXPECT_DOUBLE_EQ(Qe(s_e, kEast), 0.5 * (-10 + 0.9 * 4.0));  // −3.2
  // A catch is no bump: the layers see the step reward only.
  EXPECT_DOUBLE_EQ(Q(0, 0, kEast), 0.0);
}

// Q_e^j: the row of the behaviour the robot observed learns the same target as Q_e; the other
// row, and the rows of S_e = 0, stay.
TEST_F(DynaLearnerTest, ConditionedRiskTableLearnsTheObservedBehavioursRow) {
  const int s_e = risk_.Encode(1, 0), s_e_next = risk_.Encode(0, 1);
  Qe(s_e_next, kStay) = 4.0;
  Transition t;
  t.cell = 0;
  t.next_cell = 1;
  t.action = kEast;
  t.risk = s_e;
  t.next_risk = s_e_next;
  t.events.caught = true;
  t.events.approached = true;
  learner_.Update(t);
  const QTable& by = learner_.tables().risk_by_behaviour;
  EXPECT_DOUBLE_EQ(by.Row(s_e, kTrack)[kEast], 0.5 * (-10 + 0.9 * 4.0));
  EXPECT_DOUBLE_EQ(by.Row(s_e, kPatrol)[kEast], 0.0);
  t.events = {};  // not seen to approach: the patrol row, bootstrapping on Q_e
  learner_.Update(t);
  EXPECT_DOUBLE_EQ(by.Row(s_e, kPatrol)[kEast], 0.5 * (0 + 0.9 * 4.0));
  t.risk = 0;  // not seen: Q_e^j is not played there, not learned
  learner_.Update(t);
  EXPECT_DOUBLE_EQ(by.Row(0, kPatrol)[kEast], 0.0);
}

// The learned patrolman's Q_p learns from the real transitions (Learn), never from planning.
TEST_F(DynaLearnerTest, LearnsThePatrolmansTableFromRealTransitionsOnly) {
  Transition t;
  t.next_cell = 1;
  t.action = kEast;
  t.events.caught = true;
  t.patrol = {.state = 3, .behaviour = kTrack, .next_state = 0};
  learner_.Learn(t);
  EXPECT_DOUBLE_EQ(learner_.tables().patrol.Row(3, 0)[kTrack], 0.5 * 10.0);
  learner_.Update(t);  // the update planning uses: Q_p untouched
  EXPECT_DOUBLE_EQ(learner_.tables().patrol.Row(3, 0)[kTrack], 0.5 * 10.0);
}

TEST(DynaLearnerFlatTest, FlatTableLearnsTheTaskRewardAndStopsAtSuccess) {
  RiskStates risk(2, 8);
  Params p = HandParams();
  DynaLearner learner(*VariantByName("qlearning"), p, risk, HandLayout(false, risk),
                      Rng(1, Rng::kLearnerOwner, Stream::kPlanning));
  const TableLayout& l = learner.tables().layout;
  learner.mutable_tables().main.Row(l.State(3, 1), 0)[kNorth] = 5.0;
  Transition t;
  t.cell = 2;
  t.mask = 1;
  t.next_cell = 3;
  t.next_mask = 1;
  t.action = kEast;
  t.events.entered_exit = t.events.success = true;
  t.events.caught = true;
  learner.Update(t);
  // Task reward: caught −10 + exit +1 = −9; success is terminal, so no bootstrap.
  EXPECT_DOUBLE_EQ(learner.tables().main.Row(l.State(2, 1), 0)[kEast], 0.5 * -9.0);
  // Another mask is another state.
  EXPECT_DOUBLE_EQ(learner.tables().main.Row(l.State(2, 0), 0)[kEast], 0.0);
}

TEST(DynaLearnerPlanningTest, PlanningReplaysTheModel) {
  RiskStates risk(2, 8);
  Params p = HandParams();
  p.planning_steps = 3;
  DynaLearner learner(*VariantByName("mndq"), p, risk, HandLayout(true, risk),
                      Rng(1, Rng::kLearnerOwner, Stream::kPlanning));
  Transition t;
  t.cell = 0;
  t.next_cell = 1;
  t.action = kEast;
  t.layer = 0;
  t.events.entered_target = 0;
  t.events.collected = true;
  learner.Learn(t);
  // One observed (S, S_e, A): every planning step replays it. Q ← Q + ½(1 − Q), four times.
  EXPECT_DOUBLE_EQ(learner.tables().main.Row(0, 0)[kEast], 1 - 0.5 * 0.5 * 0.5 * 0.5);
  EXPECT_EQ(learner.planning_updates(), 3u);
  EXPECT_EQ(learner.model().observed_states(), 1u);
}

TEST(DynaLearnerPlanningTest, QLearningVariantsDoNotPlan) {
  RiskStates risk(2, 8);
  Params p = HandParams();
  p.planning_steps = 5;
  DynaLearner learner(*VariantByName("qlearning_mne"), p, risk, HandLayout(true, risk),
                      Rng(1, Rng::kLearnerOwner, Stream::kPlanning));
  Transition t;
  t.next_cell = 1;
  learner.Learn(t);
  EXPECT_EQ(learner.planning_steps(), 0);
  EXPECT_EQ(learner.planning_updates(), 0u);
  EXPECT_TRUE(learner.model().empty());
}

}  // namespace
}  // namespace mndq

namespace mndq {
namespace {

std::vector<Transition> HandBatch(int n) {
  std::vector<Transition> batch(n);
  for (int i = 0; i < n; ++i) {
    Transition& t = batch[i];
    t.cell = i % 4;
    t.next_cell = (i * 7 + 1) % 4;
    t.action = i % kNumActions;
    t.layer = i % 2;
    t.events.bump = i % 3 == 0;
  }
  return batch;
}

DynaLearner PlanningLearner(const RiskStates& risk) {
  Params p = HandParams();
  p.planning_steps = 3;
  return DynaLearner(*VariantByName("mndq"), p, risk, HandLayout(true, risk),
                     Rng(4, Rng::kLearnerOwner, Stream::kPlanning));
}

TEST(DynaLearnerBatchTest, WithoutThreadsABatchIsLearnOfEachInTurn) {
  RiskStates risk(2, 8);
  const std::vector<Transition> batch = HandBatch(50);
  DynaLearner in_turn = PlanningLearner(risk), no_pool = PlanningLearner(risk),
              pool_of_one = PlanningLearner(risk);
  for (const Transition& t : batch) in_turn.Learn(t);
  no_pool.LearnBatch(batch, nullptr);
  WorkerPool one(1);
  pool_of_one.LearnBatch(batch, &one);
  for (const DynaLearner* l : {&no_pool, &pool_of_one}) {
    EXPECT_EQ(l->tables().main.values(), in_turn.tables().main.values());
    EXPECT_EQ(l->tables().risk.values(), in_turn.tables().risk.values());
    EXPECT_EQ(l->planning_updates(), in_turn.planning_updates());
    EXPECT_EQ(l->planning_rng().GetState(), in_turn.planning_rng().GetState());
  }
}

TEST(DynaLearnerBatchTest, TwoWorkersApplyEveryTransitionAndItsPlanningSteps) {
  RiskStates risk(2, 8);
  std::vector<Transition> batch = HandBatch(101);  // does not divide by 2
  // Some with the patrolman seen and catching: their risk updates are kept by the workers
  // and applied after them.
  for (int i = 0; i < 101; i += 10) {
    batch[i].risk = batch[i].next_risk = 1 + i % (risk.count() - 1);
    batch[i].events.caught = true;
  }
  DynaLearner in_turn = PlanningLearner(risk), threaded = PlanningLearner(risk);
  for (const Transition& t : batch) in_turn.Learn(t);
  WorkerPool two(2);
  threaded.LearnBatch(batch, &two);
  EXPECT_EQ(threaded.planning_updates(), 3u * 101);
  EXPECT_EQ(threaded.model().observed_states(), in_turn.model().observed_states());
  // Every (S, A) a real step updated moved from zero in both (bumps only lower values).
  for (const Transition& t : batch) {
    const int s = in_turn.tables().layout.State(t.cell, t.mask);
    EXPECT_NE(threaded.tables().main.Row(s, 0)[t.action], 0.0) << "cell " << t.cell;
    if (t.events.caught) {
      EXPECT_LT(threaded.tables().risk.Row(t.risk, 0)[t.action], 0.0) << "S_e " << t.risk;
      EXPECT_LT(threaded.tables().risk_by_behaviour.Row(t.risk, kPatrol)[t.action], 0.0);
    }
  }
  // A second batch with the same pool: the workers' streams and kept updates carry on.
  threaded.LearnBatch(batch, &two);
  EXPECT_EQ(threaded.planning_updates(), 2 * 3u * 101);
}

}  // namespace
}  // namespace mndq
