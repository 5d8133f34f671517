// RewardsFor (DESIGN.md §3): task, per-layer and risk rewards from a step's events.
#include "common/agent/rewards.h"

#include "gtest/gtest.h"

namespace mndq {
namespace {

constexpr int kTargets = 3;  // layers 0, 1, 2 for the targets, 3 for the exit

// Distinct values, no subset of which sums to another.
Params Distinct() {
  Params p;
  p.bump_reward = -3;
  p.collision_reward = -17;
  p.target_reward = 5.5;
  p.exit_reward = 41;
  p.step_reward = -0.125;
  return p;
}

TEST(RewardsForTest, PlainStep) {
  const Params p = Distinct();
  const StepRewards r = RewardsFor(StepEvents{}, p, kTargets);
  EXPECT_EQ(r.task, p.step_reward);
  EXPECT_EQ(r.risk, 0);
  EXPECT_EQ(r.goal_layer, -1);
  for (int layer = 0; layer <= kTargets; ++layer) {
    EXPECT_EQ(r.Layer(layer), p.step_reward) << layer;
    EXPECT_FALSE(r.LayerTerminal(layer)) << layer;
  }
}

TEST(RewardsForTest, CollectingATarget) {
  const Params p = Distinct();
  StepEvents e;
  e.entered_target = 1;
  e.collected = true;
  const StepRewards r = RewardsFor(e, p, kTargets);
  EXPECT_EQ(r.task, p.step_reward + p.target_reward);
  EXPECT_EQ(r.risk, 0);
  EXPECT_EQ(r.goal_layer, 1);
  EXPECT_EQ(r.Layer(1), p.target_reward);
  EXPECT_TRUE(r.LayerTerminal(1));
  for (int layer : {0, 2, 3}) {
    EXPECT_EQ(r.Layer(layer), p.step_reward) << layer;
    EXPECT_FALSE(r.LayerTerminal(layer)) << layer;
  }
}

TEST(RewardsForTest, ReenteringACollectedTarget) {
  // The environment pays nothing new, but layer 1 still reached its cell: R_1, terminal.
  const Params p = Distinct();
  StepEvents e;
  e.entered_target = 1;
  e.collected = false;
  const StepRewards r = RewardsFor(e, p, kTargets);
  EXPECT_EQ(r.task, p.step_reward);
  EXPECT_EQ(r.Layer(1), p.target_reward);
  EXPECT_TRUE(r.LayerTerminal(1));
  EXPECT_EQ(r.Layer(0), p.step_reward);
  EXPECT_FALSE(r.LayerTerminal(0));
  EXPECT_FALSE(r.LayerTerminal(kTargets));
}

TEST(RewardsForTest, EnteringTheExitTooEarly) {
  const Params p = Distinct();
  StepEvents e;
  e.entered_exit = true;
  const StepRewards r = RewardsFor(e, p, kTargets);
  EXPECT_EQ(r.task, p.step_reward) << "no exit reward without success";
  EXPECT_EQ(r.goal_layer, kTargets);
  EXPECT_EQ(r.Layer(kTargets), p.exit_reward);
  EXPECT_TRUE(r.LayerTerminal(kTargets));
  for (int layer = 0; layer < kTargets; ++layer) {
    EXPECT_EQ(r.Layer(layer), p.step_reward) << layer;
    EXPECT_FALSE(r.LayerTerminal(layer)) << layer;
  }
}

TEST(RewardsForTest, Success) {
  const Params p = Distinct();
  StepEvents e;
  e.entered_exit = true;
  e.success = true;
  const StepRewards r = RewardsFor(e, p, kTargets);
  EXPECT_EQ(r.task, p.step_reward + p.exit_reward);
  EXPECT_EQ(r.risk, 0);
  EXPECT_EQ(r.Layer(kTargets), p.exit_reward);
  EXPECT_TRUE(r.LayerTerminal(kTargets));
  EXPECT_EQ(r.Layer(0), p.step_reward);
}

TEST(RewardsForTest, ExitLayerIsLayerZeroWithoutTargets) {
  const Params p = Distinct();
  StepEvents e;
  e.entered_exit = true;
  e.success = true;
  const StepRewards r = RewardsFor(e, p, 0);
  EXPECT_EQ(r.goal_layer, 0);
  EXPECT_EQ(r.Layer(0), p.exit_reward);
  EXPECT_TRUE(r.LayerTerminal(0));
}

TEST(RewardsForTest, Bump) {
  const Params p = Distinct();
  StepEvents e;
  e.bump = true;
  const StepRewards r = RewardsFor(e, p, kTargets);
  EXPECT_EQ(r.task, p.step_reward + p.bump_reward);
  EXPECT_EQ(r.risk, 0) << "a bump is not a catch";
  EXPECT_EQ(r.goal_layer, -1);
  for (int layer = 0; layer <= kTargets; ++layer) {
    EXPECT_EQ(r.Layer(layer), p.bump_reward) << "bump_reward replaces step_reward";
    EXPECT_FALSE(r.LayerTerminal(layer));
  }
}

TEST(RewardsForTest, Caught) {
  const Params p = Distinct();
  StepEvents e;
  e.caught = true;
  const StepRewards r = RewardsFor(e, p, kTargets);
  EXPECT_EQ(r.risk, p.collision_reward);
  EXPECT_EQ(r.task, p.step_reward + p.collision_reward);
  for (int layer = 0; layer <= kTargets; ++layer) {
    EXPECT_EQ(r.Layer(layer), p.step_reward) << "the layers do not see the patrolman";
  }
}

TEST(RewardsForTest, CaughtWhileCollecting) {
  const Params p = Distinct();
  StepEvents e;
  e.caught = true;
  e.entered_target = 2;
  e.collected = true;
  const StepRewards r = RewardsFor(e, p, kTargets);
  EXPECT_EQ(r.risk, p.collision_reward);
  EXPECT_EQ(r.task, p.step_reward + p.collision_reward + p.target_reward);
  EXPECT_EQ(r.Layer(2), p.target_reward);
  EXPECT_TRUE(r.LayerTerminal(2));
}

TEST(RewardsForTest, TimeoutPaysNothingExtra) {
  const Params p = Distinct();
  StepEvents e;
  e.timeout = true;
  const StepRewards r = RewardsFor(e, p, kTargets);
  EXPECT_EQ(r.task, p.step_reward);
  EXPECT_EQ(r.risk, 0);
  EXPECT_EQ(r.goal_layer, -1);
}

TEST(RewardsForTest, DefaultRewards) {
  const Params p;
  StepEvents target;
  target.entered_target = 0;
  target.collected = true;
  EXPECT_EQ(RewardsFor(target, p, kTargets).task, 1);
  StepEvents bump;
  bump.bump = true;
  EXPECT_EQ(RewardsFor(bump, p, kTargets).task, -10);
  StepEvents caught;
  caught.caught = true;
  EXPECT_EQ(RewardsFor(caught, p, kTargets).risk, -10);
  EXPECT_EQ(RewardsFor(StepEvents{}, p, kTargets).task, 0);
}

TEST(RewardsForTest, TaskAndRiskSumOverEveryCombination) {
  const Params p = Distinct();
  for (int bits = 0; bits < 16; ++bits) {
    StepEvents e;
    e.bump = bits & 1;
    e.caught = bits & 2;
    e.collected = bits & 4;
    if (e.collected) e.entered_target = 0;
    e.success = bits & 8;
    e.entered_exit = e.success;
    const StepRewards r = RewardsFor(e, p, kTargets);
    EXPECT_EQ(r.task, p.step_reward + (e.bump ? p.bump_reward : 0) +
                          (e.caught ? p.collision_reward : 0) +
                          (e.collected ? p.target_reward : 0) + (e.success ? p.exit_reward : 0))
        << "bits " << bits;
    EXPECT_EQ(r.risk, e.caught ? p.collision_reward : 0) << "bits " << bits;
  }
}

}  // namespace
}  // namespace mndq
