#include "common/ddpg/ddpg.h"

#include <cstdio>

#include "common/agent/rewards.h"
#include "common/run/ddpg_trainer.h"
#include "common/run/trainer.h"
#include "gtest/gtest.h"

namespace mndq {
namespace {

TEST(GridActionTest, NearestDirectionOrStay) {
  EXPECT_EQ(GridAction({0.1f, 0.2f}, true), kStay);
  EXPECT_EQ(GridAction({0.1f, 0.2f}, false), kSouth);
  EXPECT_EQ(GridAction({0.9f, 0.2f}, true), kEast);
  EXPECT_EQ(GridAction({-0.9f, 0.5f}, true), kWest);
  EXPECT_EQ(GridAction({0.3f, -0.8f}, true), kNorth);
  EXPECT_EQ(GridAction({0.3f, 0.8f}, true), kSouth);
}

// A 1-D corridor of 8 cells: the agent starts at cell 0; a_x > 0 moves right, else left (a
// wall at 0); reaching cell 7 pays 1 and ends the episode; 30 steps at most. The feature is
// the normalised position. Learned: from every cell the greedy action moves right.
TEST(DdpgTest, LearnsADeterministicCorridor) {
  DdpgParams p;
  p.warmup = 200;
  p.train_every = 1;
  p.reward_scale = 1;
  Ddpg agent(1, p, 0.9, Rng(1, 0, Stream::kNetworkInit));
  Rng rng(1, 0, Stream::kPolicy);
  constexpr int kCells = 8;
  auto feature = [](int cell) { return Eigen::VectorXf::Constant(1, cell / float(kCells - 1)); };
  for (int episode = 0; episode < 150; ++episode) {
    int cell = 0;
    for (int t = 0; t < 30; ++t) {
      const Eigen::Vector2f a = agent.Explore(feature(cell), rng);
      const int next = a.x() > 0 ? cell + 1 : std::max(0, cell - 1);
      const bool goal = next == kCells - 1;
      agent.Remember(feature(cell), a, goal ? 1.0f : 0.0f, feature(next), goal);
      agent.Step(rng);
      cell = next;
      if (goal) break;
    }
  }
  EXPECT_GT(agent.updates(), 1000);
  // Decisively (an untrained actor's outputs are within ±0.01 of 0).
  for (int cell = 0; cell < kCells - 1; ++cell) {
    EXPECT_GT(agent.Act(feature(cell)).x(), 0.5f) << "cell " << cell;
  }
  // The critic values the goal's neighbour above the start (γ^0 vs γ^6).
  EXPECT_GT(agent.Q(feature(kCells - 2), {1, 0}), agent.Q(feature(0), {1, 0}));
}

TEST(DdpgFeaturesTest, PositionPatrolmanAndMaskInRange) {
  absl::StatusOr<GridMap> map = LoadMapFile(MNDQ_SOURCE_DIR "/deploy/maps/scene1_10x10.txt");
  ASSERT_TRUE(map.ok()) << map.status();
  const Params params = ResolveParams(Params{}, *map);
  GridWorld env(MakeTerrain(*map, params), params, Rng(1, 0, Stream::kEnvironment));
  env.Reset();
  Rng rng(2, 0, Stream::kPolicy);
  for (int t = 0; t < 300 && !env.Done(); ++t) {
    const Eigen::VectorXf f = DdpgFeatures(env, params.sensing_range);
    ASSERT_EQ(f.size(), 5 + map->NumTargets());
    EXPECT_LE(f.cwiseAbs().maxCoeff(), 1.0f);
    const Cell robot = map->CellAt(env.robot());
    EXPECT_FLOAT_EQ(f[0], robot.x / float(map->width - 1));
    int dx, dy;
    EXPECT_EQ(f[2] == 1, env.SensePatrol(&dx, &dy));
    env.Step(static_cast<int>(rng.UniformInt(5)));
  }
}

// The mean task reward of uniformly random actions, on the evaluation streams.
double RandomPolicyReward(const RunSetup& setup, uint64_t seed, int episodes) {
  return setup
      .EvaluateWith(seed, episodes, nullptr,
                    [&](GridWorld& env, Rng& rng, RunSetup::StepRecord) {
                      env.Reset();
                      EpisodeSummary s;
                      while (!env.Done()) {
                        const StepEvents e = env.Step(static_cast<int>(rng.UniformInt(5)));
                        AddStep(e, RewardsFor(e, setup.params(), setup.map().NumTargets()).task, s);
                      }
                      return s;
                    })
      .mean_reward;
}

// Issue 4's bar for the baseline: after 300 episodes on scene1_10x10 with the default
// parameters its greedy policy beats a random policy on reward, for each of 3 seeds.
TEST(DdpgTest, GreedyPolicyBeatsRandomOnScene1) {
  absl::StatusOr<GridMap> map = LoadMapFile(MNDQ_SOURCE_DIR "/deploy/maps/scene1_10x10.txt");
  ASSERT_TRUE(map.ok()) << map.status();
  for (uint64_t seed = 1; seed <= 3; ++seed) {
    auto trainer = MakeTrainer(*map, Params{}, "ddpg", seed);
    ASSERT_TRUE(trainer.ok()) << trainer.status();
    for (int e = 0; e < 300; ++e) (*trainer)->TrainEpisode();
    const double learned = (*trainer)->Evaluate(20, nullptr).mean_reward;
    const double random = RandomPolicyReward((*trainer)->setup(), seed, 20);
    std::printf("seed %d: greedy DDPG reward %.2f, random policy %.2f\n", int(seed), learned,
                random);
    EXPECT_GT(learned, random) << "seed " << seed;
    EXPECT_EQ((*trainer)->tables(), nullptr);
  }
}

}  // namespace
}  // namespace mndq
