// The quality bar of MNDQ (issue 2): on scene2_10x10, 300 episodes, default parameters, in at
// least 8 of 10 seeds the greedy evaluation (100 episodes) succeeds in >= 90% of episodes with
// at most 0.1 collisions per episode; against the scripted patrolman (the rules the bar was set
// for) and against the learned one (the default since issue 13). Measured: 10 and 9 of 10.
#include "common/env/map.h"
#include "common/run/tabular_trainer.h"
#include "gtest/gtest.h"

namespace mndq {
namespace {

int SeedsAtTheBar(const std::string& map_name, const Params& params) {
  absl::StatusOr<GridMap> map = LoadMapFile(MNDQ_SOURCE_DIR "/deploy/maps/" + map_name);
  EXPECT_TRUE(map.ok()) << map.status();
  if (!map.ok()) return 0;
  int passing = 0;
  for (uint64_t seed = 1; seed <= 10; ++seed) {
    auto trainer = TabularTrainer::Create(*map, params, "mndq", seed);
    EXPECT_TRUE(trainer.ok()) << trainer.status();
    if (!trainer.ok()) return 0;
    for (int e = 0; e < 300; ++e) (*trainer)->TrainEpisode();
    const EvalResult eval = (*trainer)->Evaluate(100, nullptr);
    const bool pass = eval.success_rate >= 0.9 && eval.mean_collisions <= 0.1;
    passing += pass;
    std::printf("%s seed %2d: success %.2f, collisions %.3f%s\n", map_name.c_str(),
                static_cast<int>(seed), eval.success_rate, eval.mean_collisions,
                pass ? "" : "  (below the bar)");
  }
  return passing;
}

TEST(MndqQualityTest, Scene2_10x10ReachesTheBarInEightOfTenSeeds) {
  Params scripted;
  scripted.patrolman = PatrolMode::kScripted;
  EXPECT_GE(SeedsAtTheBar("scene2_10x10.txt", scripted), 8);
}

TEST(MndqQualityTest, AgainstTheLearnedPatrolmanScene2_10x10ReachesTheBarInEightOfTenSeeds) {
  EXPECT_GE(SeedsAtTheBar("scene2_10x10.txt", Params{}), 8);
}

}  // namespace
}  // namespace mndq
