// Sutton & Barto, Figure 8.2: Dyna-Q on the Dyna maze (Example 8.1) learns faster the more it
// plans. 10 seeds per n; the bars come from the book's figure (first episode: hundreds to
// thousands of steps; near-optimal after about 25, 5 and 3 episodes for n = 0, 5, 50).
#include <algorithm>
#include <vector>

#include "common/env/map.h"
#include "common/run/tabular_trainer.h"
#include "gtest/gtest.h"

namespace mndq {
namespace {

constexpr int kOptimalSteps = 14;
constexpr int kEpisodes = 50;
constexpr int kSeeds = 10;

struct SeedRun {
  int first_episode_steps = 0;
  int episodes_to_near_optimal = kEpisodes + 1;  // greedy path within 2 steps of 14
  int episodes_to_optimal = kEpisodes + 1;       // greedy path exactly 14
};

SeedRun RunSeed(const GridMap& map, int n, uint64_t seed) {
  Params p;
  p.bump_reward = 0;
  p.stay_action = false;
  p.planning_steps = n;
  p.max_steps = 20000;  // the first episode must run to the goal, as in the book
  auto trainer = TabularTrainer::Create(map, p, "dynaq", seed);
  EXPECT_TRUE(trainer.ok()) << trainer.status();
  SeedRun run;
  for (int e = 1; e <= kEpisodes; ++e) {
    const EpisodeSummary s = (*trainer)->TrainEpisode();
    if (e == 1) run.first_episode_steps = s.steps;
    const EvalResult greedy = (*trainer)->Evaluate(1, nullptr);
    if (greedy.success_rate == 1 && greedy.mean_steps <= kOptimalSteps + 2) {
      run.episodes_to_near_optimal = std::min(run.episodes_to_near_optimal, e);
    }
    if (greedy.success_rate == 1 && greedy.mean_steps == kOptimalSteps) {
      run.episodes_to_optimal = std::min(run.episodes_to_optimal, e);
    }
  }
  return run;
}

double Median(std::vector<int> v) {
  std::sort(v.begin(), v.end());
  return (v[v.size() / 2 - 1] + v[v.size() / 2]) / 2.0;
}

TEST(DynaMazeTest, MorePlanningLearnsFasterAsInFigure8_2) {
  absl::StatusOr<GridMap> map = LoadMapFile(MNDQ_SOURCE_DIR "/deploy/maps/dyna_maze.txt");
  ASSERT_TRUE(map.ok()) << map.status();
  std::vector<double> medians;
  for (int n : {0, 5, 50}) {
    std::vector<int> near, first;
    int optimal_within_50 = 0;
    for (int seed = 1; seed <= kSeeds; ++seed) {
      const SeedRun run = RunSeed(*map, n, seed);
      first.push_back(run.first_episode_steps);
      near.push_back(run.episodes_to_near_optimal);
      optimal_within_50 += run.episodes_to_optimal <= kEpisodes;
    }
    // The first episode is a random walk (all values are 0 until the goal is found): the
    // book's runs take hundreds to a few thousand steps.
    EXPECT_GE(Median(first), 100) << "n=" << n;
    EXPECT_LE(Median(first), 5000) << "n=" << n;
    medians.push_back(Median(near));
    std::printf(
        "n=%2d: first episode median %.0f steps; median episodes to within 2 steps of "
        "optimal %.1f; seeds reaching 14 steps within %d episodes: %d/%d\n",
        n, Median(first), medians.back(), kEpisodes, optimal_within_50, kSeeds);
    if (n == 50) {
      EXPECT_GE(optimal_within_50, kSeeds / 2);
    }
  }
  EXPECT_GT(medians[0], medians[1]);
  EXPECT_GT(medians[1], medians[2]);
}

}  // namespace
}  // namespace mndq
