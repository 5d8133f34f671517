// The quality bar of MNDQ (issue 2): on scene2_10x10, 300 episodes, default parameters, in at
// least 8 of 10 seeds the greedy evaluation (100 episodes) succeeds in >= 90% of episodes with
// at most 0.1 collisions per episode.
#include "common/env/map.h"
#include "common/run/tabular_trainer.h"
#include "gtest/gtest.h"

namespace mndq {
namespace {

TEST(MndqQualityTest, Scene2_10x10ReachesTheBarInEightOfTenSeeds) {
  absl::StatusOr<GridMap> map = LoadMapFile(MNDQ_SOURCE_DIR "/deploy/maps/scene2_10x10.txt");
  ASSERT_TRUE(map.ok()) << map.status();
  int passing = 0;
  for (uint64_t seed = 1; seed <= 10; ++seed) {
    auto trainer = TabularTrainer::Create(*map, Params{}, "mndq", seed);
    ASSERT_TRUE(trainer.ok()) << trainer.status();
    for (int e = 0; e < 300; ++e) (*trainer)->TrainEpisode();
    const EvalResult eval = (*trainer)->Evaluate(100, nullptr);
    const bool pass = eval.success_rate >= 0.9 && eval.mean_collisions <= 0.1;
    passing += pass;
    std::printf("seed %2d: success %.2f, collisions %.3f%s\n", static_cast<int>(seed),
                eval.success_rate, eval.mean_collisions, pass ? "" : "  (below the bar)");
  }
  EXPECT_GE(passing, 8);
}

}  // namespace
}  // namespace mndq
