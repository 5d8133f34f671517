// The learner's background evaluation: what it reports is the greedy evaluation of the tables
// as they were when offered, and a running learner puts it into its stats.
#include "learner/background_eval.h"

#include <thread>

#include "actor/actor.h"
#include "common/run/tabular_trainer.h"
#include "common/transport/inproc_transport.h"
#include "gtest/gtest.h"
#include "learner/learner.h"
#include "tests/common/test_config.h"

namespace mndq {
namespace {

// The run set-up of scene2_10x10 (seed 3) and tables trained 200 episodes on it.
void Trained(std::unique_ptr<RunSetup>* setup, std::unique_ptr<AgentTables>* tables) {
  const proto::RunConfig config = TestConfig("scene2_10x10.txt", 3);
  absl::StatusOr<std::unique_ptr<RunSetup>> s = RunSetup::FromConfig(config);
  ASSERT_TRUE(s.ok()) << s.status();
  *setup = std::move(*s);
  absl::StatusOr<GridMap> map = ParseMap(config.map_text(), config.map_path());
  auto trainer = TabularTrainer::Create(*map, Params{}, "mndq", 3);
  ASSERT_TRUE(trainer.ok());
  for (int e = 0; e < 200; ++e) (*trainer)->TrainEpisode();
  *tables = std::make_unique<AgentTables>((*trainer)->learner().tables());
}

TEST(BackgroundEvalTest, EvaluatesTheTablesAsOfferedWithTheRunsSeed) {
  std::unique_ptr<RunSetup> setup;
  std::unique_ptr<AgentTables> trained;
  ASSERT_NO_FATAL_FAILURE(Trained(&setup, &trained));
  AgentTables& tables = *trained;
  const EvalResult direct = setup->Evaluate(tables, 3, 20, nullptr);
  ASSERT_GT(direct.success_rate, 0.5) << "trained tables, so a change would show";

  BackgroundEval eval(*setup, 20, 3);
  EXPECT_FALSE(eval.Latest().has_value());
  ASSERT_TRUE(eval.Offer(tables, 7, 1.5));
  // What happens to the learner's tables after the offer does not reach the evaluation.
  tables.main.values().assign(tables.main.values().size(), 0.0);
  eval.WaitIdle();
  const std::optional<BackgroundEvalResult> r = eval.Latest();
  ASSERT_TRUE(r.has_value());
  EXPECT_EQ(r->table_version, 7u);
  EXPECT_EQ(r->elapsed_s, 1.5);
  EXPECT_GE(r->eval_seconds, 0);
  EXPECT_EQ(r->eval.episodes, 20);
  EXPECT_EQ(r->eval.success_rate, direct.success_rate);
  EXPECT_EQ(r->eval.mean_collisions, direct.mean_collisions);
  EXPECT_EQ(r->eval.mean_steps, direct.mean_steps);
  EXPECT_EQ(r->eval.mean_reward, direct.mean_reward);

  // The zeroed tables, offered next, evaluate as zero tables do.
  ASSERT_TRUE(eval.Offer(tables, 8, 2.5));
  eval.WaitIdle();
  const EvalResult zero = setup->Evaluate(tables, 3, 20, nullptr);
  EXPECT_EQ(eval.Latest()->table_version, 8u);
  EXPECT_EQ(eval.Latest()->eval.mean_steps, zero.mean_steps);
}

TEST(BackgroundEvalTest, KeepsTheFirstEvaluationThatMetTheBar) {
  std::unique_ptr<RunSetup> setup;
  std::unique_ptr<AgentTables> trained;
  ASSERT_NO_FATAL_FAILURE(Trained(&setup, &trained));
  AgentTables& tables = *trained;
  const EvalResult good = setup->Evaluate(tables, 3, 20, nullptr);
  const QualityBar bar{.success = good.success_rate, .collisions = good.mean_collisions};
  BackgroundEval eval(*setup, 20, 3, bar);
  AgentTables zero(setup->layout());
  ASSERT_LT(setup->Evaluate(zero, 3, 20, nullptr).success_rate, bar.success);
  ASSERT_TRUE(eval.Offer(zero, 1, 0.5));
  eval.WaitIdle();
  EXPECT_FALSE(eval.FirstMeetingBar().has_value());
  ASSERT_TRUE(eval.Offer(tables, 2, 1.0));
  eval.WaitIdle();
  ASSERT_TRUE(eval.Offer(zero, 3, 1.5));
  eval.WaitIdle();
  // The newest is the zero tables', but the bar was met by version 2's.
  EXPECT_EQ(eval.Latest()->table_version, 3u);
  ASSERT_TRUE(eval.FirstMeetingBar().has_value());
  EXPECT_EQ(eval.FirstMeetingBar()->table_version, 2u);
  // Without a bar, none is kept.
  BackgroundEval no_bar(*setup, 20, 3);
  ASSERT_TRUE(no_bar.Offer(tables, 2, 1.0));
  no_bar.WaitIdle();
  EXPECT_FALSE(no_bar.FirstMeetingBar().has_value());
}

// Runs a learner with `lo` and one actor on `config` until the run ends; its stats messages.
std::vector<proto::Stats> RunWithOneActor(const proto::RunConfig& config, LearnerOptions lo) {
  InprocBus bus;
  InprocTransport learner_side(&bus, lo.run_id), actor_side(&bus, lo.run_id);
  std::vector<proto::Stats> stats;
  lo.on_stats = [&](const proto::Stats& s) { stats.push_back(s); };
  auto learner = Learner::Create(config, &learner_side, lo);
  EXPECT_TRUE(learner.ok()) << learner.status();
  if (!learner.ok()) return stats;
  std::atomic<bool> stop{false};
  std::thread actor_thread([&] {
    ActorOptions ao;
    ao.run_id = lo.run_id;
    auto actor = Actor::Connect(&actor_side, ao, stop);
    ASSERT_TRUE(actor.ok()) << actor.status();
    ASSERT_TRUE((*actor)->Run(stop).ok());
  });
  EXPECT_TRUE((*learner)->Run(stop).ok());
  stop = true;
  actor_thread.join();
  return stats;
}

TEST(BackgroundEvalTest, ARunningLearnerReportsItInItsStats) {
  LearnerOptions lo;
  lo.run_id = "bg";
  lo.max_episodes = 400;
  lo.stats_interval = absl::Milliseconds(5);
  lo.eval_interval = absl::Milliseconds(1);
  lo.eval_episodes = 3;
  const std::vector<proto::Stats> stats =
      RunWithOneActor(TestConfig("scene2_10x10.txt", 4, 400), lo);
  int with_eval = 0;
  for (const proto::Stats& s : stats) {
    if (!s.has_eval()) continue;
    ++with_eval;
    EXPECT_EQ(s.eval().episodes(), 3);
    EXPECT_LE(s.eval().table_version(), s.table_version());
    EXPECT_LE(s.eval().elapsed_s(), s.elapsed_s());
    EXPECT_GE(s.eval().success_rate(), 0);
    EXPECT_LE(s.eval().success_rate(), 1);
  }
  EXPECT_GT(with_eval, 0) << stats.size() << " stats messages, none with an evaluation";
  ASSERT_FALSE(stats.empty());
  EXPECT_TRUE(stats.back().has_eval()) << "the last message carries the newest one";
}

TEST(BackgroundEvalTest, NoneWhenTheIntervalIsZero) {
  LearnerOptions lo;
  lo.run_id = "none";
  lo.max_episodes = 30;
  const std::vector<proto::Stats> stats =
      RunWithOneActor(TestConfig("scene2_10x10.txt", 4, 30), lo);
  ASSERT_FALSE(stats.empty());
  for (const proto::Stats& s : stats) EXPECT_FALSE(s.has_eval());
}

TEST(BackgroundEvalTest, TheRunEndsWhenTheQualityBarIsReached) {
  LearnerOptions lo;
  lo.run_id = "until";
  lo.max_episodes = 100000;  // the bar, not the episodes, ends this run
  lo.stats_interval = absl::Milliseconds(5);
  lo.eval_interval = absl::Milliseconds(1);
  lo.eval_episodes = 10;
  lo.until_success = 0.9;
  lo.until_collisions = 0.1;
  const std::vector<proto::Stats> stats =
      RunWithOneActor(TestConfig("scene2_10x10.txt", 4, 100000), lo);
  ASSERT_FALSE(stats.empty());
  const proto::Stats& last = stats.back();
  ASSERT_TRUE(last.has_eval());
  EXPECT_GE(last.eval().success_rate(), 0.9);
  EXPECT_LE(last.eval().mean_collisions(), 0.1);
  EXPECT_LT(last.episodes_total(), 100000u);
  // Every evaluation of earlier tables was below the bar, or the run would have ended there.
  for (size_t i = 0; i + 1 < stats.size(); ++i) {
    if (!stats[i].has_eval() || stats[i].eval().table_version() >= last.eval().table_version()) {
      continue;
    }
    EXPECT_FALSE(stats[i].eval().success_rate() >= 0.9 && stats[i].eval().mean_collisions() <= 0.1)
        << "message " << i;
  }
}

TEST(QualityBarTest, ParsesSuccessAndCollisions) {
  absl::StatusOr<QualityBar> bar = ParseQualityBar("0.9,0.1");
  ASSERT_TRUE(bar.ok()) << bar.status();
  EXPECT_EQ(bar->success, 0.9);
  EXPECT_EQ(bar->collisions, 0.1);
  bar = ParseQualityBar("1,0");
  ASSERT_TRUE(bar.ok());
  EXPECT_EQ(bar->success, 1);
  EXPECT_EQ(bar->collisions, 0);
}

TEST(QualityBarTest, RefusesWhatIsNotABar) {
  for (const char* text : {"", "0.9", "0.9,", ",0.1", "0.9,0.1,2", "1.5,0.1", "-0.1,0.1", "0.9,-1",
                           "nan,0.1", "0.9,inf", "90%,0.1", "0.9;0.1"}) {
    const absl::StatusOr<QualityBar> bar = ParseQualityBar(text);
    EXPECT_FALSE(bar.ok()) << text;
    if (!bar.ok()) {
      EXPECT_NE(bar.status().message().find("S,C"), std::string::npos) << text;
    }
  }
}

}  // namespace
}  // namespace mndq
