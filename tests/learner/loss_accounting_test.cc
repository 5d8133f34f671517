// No silent loss (issue 5): a learner and actors over Cyclone DDS on loopback, each actor
// counting what it published, the learner what it received. With no faults the two agree and
// nothing is lost or dropped. With the learner slower than the actors (8 actors, n_p = 50) the
// actors are held back by backpressure, their memory stays bounded, nothing is dropped, and the
// stats say how long they waited.
#include <sys/resource.h>

#include <thread>

#include "absl/strings/str_cat.h"
#include "actor/actor.h"
#include "common/run/run_files.h"
#include "common/transport/dds_transport.h"
#include "common/util/files.h"
#include "gtest/gtest.h"
#include "learner/learner.h"

namespace mndq {
namespace {

proto::RunConfig Config(int planning_steps) {
  const std::string path = MNDQ_SOURCE_DIR "/deploy/maps/scene2_20x20.txt";
  const std::string text = *ReadFile(path);
  Params p;
  p.planning_steps = planning_steps;
  return MakeRunConfig("mndq", 1, 1 << 30, 10, path, text, ResolveParams(p, *ParseMap(text, path)));
}

struct Outcome {
  uint64_t published = 0;  // transitions, all actors
  uint64_t received = 0;   // transitions, the learner
  proto::Stats last;
  uint64_t max_rss_kb = 0;
};

// Runs `actors` actor threads for `seconds`, stops them (they send what they hold), lets the
// learner take the rest, then stops it.
Outcome RunFor(int actors, int planning_steps, double seconds) {
  const std::string run = absl::StrCat("loss-", getpid(), "-", absl::ToUnixNanos(absl::Now()));
  auto learner_side = std::move(*DdsTransport::Create(0, run));
  LearnerOptions lo;
  lo.run_id = run;
  lo.max_episodes = 1 << 30;
  lo.stats_interval = absl::Milliseconds(200);
  auto learner = std::move(*Learner::Create(Config(planning_steps), learner_side.get(), lo));
  std::atomic<bool> learner_stop{false}, actors_stop{false};
  std::thread learner_thread([&] { EXPECT_TRUE(learner->Run(learner_stop).ok()); });
  std::vector<std::unique_ptr<DdsTransport>> sides;
  std::vector<std::thread> threads;
  std::vector<uint64_t> published(actors, 0);
  for (int i = 0; i < actors; ++i) {
    sides.push_back(std::move(*DdsTransport::Create(0, run)));
    threads.emplace_back([&, i, side = sides.back().get()] {
      ActorOptions ao;
      ao.run_id = run;
      ao.actor_id = i;
      auto actor = Actor::Connect(side, ao, actors_stop);
      ASSERT_TRUE(actor.ok()) << actor.status();
      EXPECT_TRUE((*actor)->Run(actors_stop).ok());
      published[i] = (*actor)->counters().transitions_published;
    });
  }
  Outcome out;
  const absl::Time end = absl::Now() + absl::Seconds(seconds);
  while (absl::Now() < end) {
    absl::SleepFor(absl::Milliseconds(200));
    struct rusage usage;
    getrusage(RUSAGE_SELF, &usage);
    out.max_rss_kb = std::max<uint64_t>(out.max_rss_kb, usage.ru_maxrss);
  }
  actors_stop = true;
  for (std::thread& t : threads) t.join();
  for (uint64_t p : published) out.published += p;
  // The learner takes what is still on its way, then stops.
  const absl::Time drain = absl::Now() + absl::Seconds(20);
  while (learner->transitions_total() < out.published && absl::Now() < drain) {
    absl::SleepFor(absl::Milliseconds(50));
  }
  absl::SleepFor(absl::Milliseconds(300));  // a stats message after the last batch
  learner_stop = true;
  learner_thread.join();
  out.received = learner->transitions_total();
  out.last = learner->stats_log().back();
  return out;
}

// The eight-actor test's memory bound. Measured: 30 MB in the Release build; 419 MB under ASan,
// which keeps freed memory in quarantine (256 MB by default) and adds shadow memory (the bound
// was 400 MB for every build until the transitions grew by the patrolman's decision).
#if defined(__SANITIZE_ADDRESS__) || defined(__SANITIZE_THREAD__)
constexpr uint64_t kMaxRssKb = 640u * 1024;
#else
constexpr uint64_t kMaxRssKb = 100u * 1024;
#endif

TEST(LossAccountingTest, WithNoFaultsBothSidesCountTheSameAndNothingIsLost) {
  const Outcome o = RunFor(2, 5, 3);
  EXPECT_GT(o.published, 100000u);
  EXPECT_EQ(o.received, o.published);
  EXPECT_EQ(o.last.lost_total(), 0u);
  EXPECT_EQ(o.last.dropped_total(), 0u);
}

TEST(LossAccountingTest, ASlowLearnerHoldsEightActorsBackWithoutLosingAnything) {
  const Outcome o = RunFor(8, 50, 4);
  EXPECT_EQ(o.received, o.published);
  EXPECT_EQ(o.last.lost_total(), 0u);
  EXPECT_EQ(o.last.dropped_total(), 0u);
  ASSERT_EQ(o.last.actors_size(), 8);
  double blocked = 0;
  for (const proto::ActorStats& a : o.last.actors()) blocked += a.blocked_s();
  EXPECT_GT(blocked, 1.0) << "the actors were never held back";
  // Learner, 8 actors and their DDS participants in this process: memory stays bounded.
  EXPECT_LT(o.max_rss_kb, kMaxRssKb);
  std::printf("published %llu, received %llu, actors blocked %.1f s in all, peak RSS %.0f MB\n",
              static_cast<unsigned long long>(o.published),
              static_cast<unsigned long long>(o.received), blocked, o.max_rss_kb / 1024.0);
}

}  // namespace
}  // namespace mndq
