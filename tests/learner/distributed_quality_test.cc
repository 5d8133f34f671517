// The distributed system learns as well as the single-process trainer (issue 3): a learner
// and 4 actors (in-process transport) on scene2_20x20, 300 episodes from all actors together;
// the same bar as the foundation's quality test, in 80% of seeds: the greedy evaluation
// succeeds in >= 90% of episodes with at most 0.1 collisions per episode.
// Threads make every run different, so the test takes 20 seeds (at a true pass rate of 95%,
// which we measured, fewer than 16 of 20 happens in 0.3% of runs) and runs alone in ctest.
#include <thread>

#include "actor/actor.h"
#include "common/run/run_files.h"
#include "common/transport/inproc_transport.h"
#include "common/util/files.h"
#include "gtest/gtest.h"
#include "learner/learner.h"

namespace mndq {
namespace {

// The scripted patrolman, for which the bar was set (the learned one: mndq_quality_test).
Params ScriptedParams() {
  Params p;
  p.patrolman = PatrolMode::kScripted;
  return p;
}

TEST(DistributedQualityTest, FourActorsOnScene2_20x20ReachTheBar) {
  const std::string path = MNDQ_SOURCE_DIR "/deploy/maps/scene2_20x20.txt";
  const std::string text = *ReadFile(path);
  const GridMap map = *ParseMap(text, path);
  int passing = 0;
  for (uint64_t seed = 1; seed <= 20; ++seed) {
    const proto::RunConfig config =
        MakeRunConfig("mndq", seed, 300, 100, path, text, ResolveParams(ScriptedParams(), map));
    InprocBus bus;
    InprocTransport learner_side(&bus, "q");
    LearnerOptions lo;
    lo.run_id = "q";
    lo.max_episodes = 300;
    auto learner = Learner::Create(config, &learner_side, lo);
    ASSERT_TRUE(learner.ok()) << learner.status();
    std::atomic<bool> stop{false};
    std::vector<std::unique_ptr<InprocTransport>> sides;
    std::vector<std::thread> actors;
    for (uint32_t id = 0; id < 4; ++id) {
      sides.push_back(std::make_unique<InprocTransport>(&bus, "q"));
      actors.emplace_back([&, id, side = sides.back().get()] {
        ActorOptions ao;
        ao.run_id = "q";
        ao.actor_id = id;
        auto actor = Actor::Connect(side, ao, stop);
        ASSERT_TRUE(actor.ok()) << actor.status();
        EXPECT_TRUE((*actor)->Run(stop).ok());
      });
    }
    ASSERT_TRUE((*learner)->Run(stop).ok());
    stop = true;
    for (std::thread& t : actors) t.join();
    const EvalResult eval = (*learner)->setup().Evaluate((*learner)->tables(), seed, 100, nullptr);
    const bool pass = eval.success_rate >= 0.9 && eval.mean_collisions <= 0.1;
    passing += pass;
    std::printf("seed %2d: success %.2f, collisions %.3f%s\n", static_cast<int>(seed),
                eval.success_rate, eval.mean_collisions, pass ? "" : "  (below the bar)");
  }
  EXPECT_GE(passing, 16);
}

}  // namespace
}  // namespace mndq
