// A standby learner follows the active one's deltas (learner/standby.cc), as an actor does:
// between the keyframes (those that welcome it, then one a second while it is alive) its
// tables stay those of the active learner's newest broadcast, value for value, also when it
// writes checkpoints (a version that applied the waiting batches to its own tables at each
// checkpoint followed 12 deltas here, against about 60). The multi-process behaviour
// (take-over, resume, pause) is tests/deploy/standby_test.sh's.
#include <atomic>
#include <filesystem>
#include <memory>
#include <thread>
#include <vector>

#include "absl/time/clock.h"
#include "actor/actor.h"
#include "common/transport/inproc_transport.h"
#include "gtest/gtest.h"
#include "learner/learner.h"
#include "tests/common/test_config.h"

namespace mndq {
namespace {

std::vector<double> All(const AgentTables& t) {
  std::vector<double> all = t.main.values();
  for (const QTable* q : {&t.risk, &t.risk_by_behaviour, &t.patrol}) {
    all.insert(all.end(), q->values().begin(), q->values().end());
  }
  return all;
}

TEST(StandbyFollowTest, FollowsTheDeltasAndHoldsTheActiveLearnersTables) {
  const proto::RunConfig config = TestConfig("scene2_20x20.txt", 7, 1000000000);
  InprocBus bus;
  InprocTransport active_side(&bus, "follow"), standby_side(&bus, "follow"),
      actor_side(&bus, "follow");
  LearnerOptions lo;
  lo.run_id = "follow";
  lo.max_episodes = 1000000000;
  lo.keyframe_interval = absl::Minutes(10);  // keyframes only for the standby
  lo.wire_float32 = false;                   // so that the tables compare exactly
  auto active = Learner::Create(config, &active_side, lo);
  ASSERT_TRUE(active.ok()) << active.status();
  lo.standby = true;
  // Its checkpoints hold the batches still waiting, and its tables stay a delta's base.
  lo.checkpoint_path = testing::TempDir() + "/standby_follow.ckpt";
  lo.checkpoint_interval = absl::Milliseconds(300);
  auto standby = Learner::Create(config, &standby_side, lo);
  ASSERT_TRUE(standby.ok()) << standby.status();

  std::atomic<bool> stop_active{false}, stop_standby{false}, stop_actor{false};
  std::thread active_thread([&] { EXPECT_TRUE((*active)->Run(stop_active).ok()); });
  std::thread standby_thread([&] { EXPECT_TRUE((*standby)->Run(stop_standby).ok()); });
  std::thread actor_thread([&] {
    ActorOptions ao;
    ao.run_id = "follow";
    ao.batch_size = 256;
    auto actor = Actor::Connect(&actor_side, ao, stop_actor);
    ASSERT_TRUE(actor.ok()) << actor.status();
    EXPECT_TRUE((*actor)->Run(stop_actor).ok());
  });
  // Past the 2 s of keyframes that welcome a new standby, then seconds of deltas only.
  absl::SleepFor(absl::Seconds(5));
  stop_actor = true;
  actor_thread.join();
  // The actor's last batches applied and broadcast, and the standby's role checks (every
  // 100 ms) have taken the deltas.
  absl::SleepFor(absl::Seconds(1));
  stop_standby = true;
  standby_thread.join();
  stop_active = true;
  active_thread.join();

  const Learner& a = **active;
  const Learner& s = **standby;
  EXPECT_FALSE(s.active());
  EXPECT_GE(s.keyframes_followed(), 1u);
  EXPECT_GE(s.deltas_followed(), 20u) << "keyframes followed: " << s.keyframes_followed();
  // Its tables are the active learner's newest (the broadcasts after the actor stopped hold
  // the same tables: no transitions came).
  EXPECT_LE(s.table_version(), a.table_version());
  EXPECT_EQ(All(s.tables()), All(a.tables()));
  EXPECT_GT(a.transitions_total(), 10000u);
  EXPECT_TRUE(std::filesystem::exists(testing::TempDir() + "/standby_follow.ckpt"));
}

}  // namespace
}  // namespace mndq
