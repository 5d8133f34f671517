// A learner and an actor over Cyclone DDS on loopback (threads of this process, one DDS
// participant each) while a third participant publishes garbage on every topic: training goes
// on, the garbage is counted, nothing crashes, the tables stay finite.
#include <cmath>
#include <random>
#include <thread>

#include "absl/strings/str_cat.h"
#include "actor/actor.h"
#include "common/run/run_files.h"
#include "common/transport/dds_transport.h"
#include "common/util/files.h"
#include "common/wire/wire.h"
#include "gtest/gtest.h"
#include "learner/learner.h"

namespace mndq {
namespace {

proto::RunConfig Config(int episodes) {
  const std::string path = MNDQ_SOURCE_DIR "/deploy/maps/scene2_10x10.txt";
  absl::StatusOr<std::string> text = ReadFile(path);
  absl::StatusOr<GridMap> map = ParseMap(*text, path);
  // The scripted patrolman: the bar below is the one it was set for (the learned one's:
  // mndq_quality_test).
  Params params;
  params.patrolman = PatrolMode::kScripted;
  return MakeRunConfig("mndq", 1, episodes, 20, path, *text, ResolveParams(params, *map));
}

std::unique_ptr<DdsTransport> Dds(const std::string& run) {
  auto t = DdsTransport::Create(0, run);
  EXPECT_TRUE(t.ok()) << t.status();
  return std::move(*t);
}

TEST(DdsRunTest, TrainsThroughGarbageOnEveryTopicAndCountsIt) {
  const std::string run = absl::StrCat("dds-run-", getpid(), "-", absl::ToUnixNanos(absl::Now()));
  auto learner_side = Dds(run), actor_side = Dds(run), rogue_side = Dds(run);
  LearnerOptions lo;
  lo.run_id = run;
  lo.max_episodes = 3000;
  lo.max_time = absl::Seconds(20);
  auto learner = Learner::Create(Config(3000), learner_side.get(), lo);
  ASSERT_TRUE(learner.ok()) << learner.status();

  std::atomic<bool> stop{false}, actor_joined{false};
  ActorCounters actor_counters;
  uint64_t actor_version = 0;
  std::thread actor_thread([&] {
    ActorOptions ao;
    ao.run_id = run;
    ao.actor_id = 1;
    auto actor = Actor::Connect(actor_side.get(), ao, stop);
    ASSERT_TRUE(actor.ok()) << actor.status();
    actor_joined = true;
    EXPECT_TRUE((*actor)->Run(stop).ok());
    actor_counters = (*actor)->counters();
    actor_version = (*actor)->table_version();
  });
  std::thread rogue([&] {
    while (!actor_joined && !stop) absl::SleepFor(absl::Milliseconds(10));
    std::vector<std::unique_ptr<Writer>> writers;
    for (Topic t : kAllTopics) {
      writers.push_back(
          std::move(*(t == Topic::kTransitions ? rogue_side->CreateTransitionsWriter(1)
                                               : rogue_side->CreateWriter(t))));
    }
    std::mt19937_64 bytes(7);
    for (int i = 0; i < 100 && !stop; ++i) {
      std::string garbage(1 + bytes() % 2000, '\0');
      for (char& c : garbage) c = static_cast<char>(bytes());
      for (auto& w : writers) {
        // Sender 1 claims to be the actor; sequence numbers far ahead.
        (void)w->Write({run, 1, 1000000 + static_cast<uint64_t>(i), garbage}, absl::Seconds(1));
      }
      absl::SleepFor(absl::Milliseconds(5));
    }
  });
  ASSERT_TRUE((*learner)->Run(stop).ok());
  stop = true;
  actor_thread.join();
  rogue.join();

  EXPECT_GE((*learner)->episodes().size(), 3000u);
  EXPECT_GT((*learner)->dropped().at(std::string(DropReasonName(DropReason::kDecode))), 0u);
  uint64_t actor_dropped = 0;
  for (const auto& [reason, n] : actor_counters.dropped) actor_dropped += n;
  EXPECT_GT(actor_dropped, 0u);
  EXPECT_GT(actor_version, 1u);
  for (double v : (*learner)->tables().main.values()) ASSERT_TRUE(std::isfinite(v));
  for (double v : (*learner)->tables().risk.values()) ASSERT_TRUE(std::isfinite(v));
  const EvalResult eval = (*learner)->setup().Evaluate((*learner)->tables(), 1, 20, nullptr);
  EXPECT_GE(eval.success_rate, 0.9);
}

}  // namespace
}  // namespace mndq
