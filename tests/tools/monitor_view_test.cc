// mndq_monitor's screen (tools/monitor_view.h), issue 15: thousands separators, the run's map,
// algorithm and seed, progress and ETA towards its limits, blocked as a share of the last
// interval, columns that stay aligned past 5 digits, and a line when the learner is silent.
#include "tools/monitor_view.h"

#include <string>
#include <vector>

#include "absl/strings/str_split.h"
#include "gmock/gmock.h"
#include "gtest/gtest.h"
#include "tools/stats_watch.h"

namespace mndq {
namespace {

using ::testing::HasSubstr;
using ::testing::Not;

proto::Stats Stats(double elapsed, uint64_t episodes) {
  proto::Stats s;
  s.set_run_id("r1");
  s.set_elapsed_s(elapsed);
  s.set_episodes_total(episodes);
  s.set_transitions_total(8502265);
  s.set_transitions_per_s(1234567.8);
  return s;
}

proto::ActorStats* AddActor(proto::Stats* s, uint32_t id, double blocked_s, uint64_t lost) {
  proto::ActorStats* a = s->add_actors();
  a->set_actor_id(id);
  a->set_alive(true);
  a->set_blocked_s(blocked_s);
  a->set_lost(lost);
  a->set_transitions(123);
  return a;
}

std::vector<std::string> Lines(const std::string& text) {
  return absl::StrSplit(text, '\n', absl::SkipEmpty());
}

TEST(MonitorViewTest, NumbersHaveThousandsSeparators) {
  EXPECT_EQ(Thousands(0), "0");
  EXPECT_EQ(Thousands(999), "999");
  EXPECT_EQ(Thousands(1000), "1,000");
  EXPECT_EQ(Thousands(8502265), "8,502,265");
  EXPECT_EQ(Thousands(18446744073709551615ull), "18,446,744,073,709,551,615");
  const std::string screen = MonitorScreen({.stats = Stats(10, 5)});
  EXPECT_THAT(screen, HasSubstr("transitions         8,502,265  (1,234,567/s)"));
}

TEST(MonitorViewTest, TheHeaderNamesTheRunAndTheProgressHasAnEta) {
  MonitorInput in{.stats = Stats(20, 300), .previous = Stats(10, 100)};
  proto::RunConfig c;
  c.set_algo("mndq");
  c.set_map_path("deploy/maps/scene2_20x20.txt");
  c.set_seed(7);
  c.set_episodes(1000);
  c.set_max_seconds(600);
  c.mutable_params()->set_patrolman("learned");
  in.config = c;
  const std::string screen = MonitorScreen(in);
  EXPECT_THAT(screen, HasSubstr("mndq on deploy/maps/scene2_20x20.txt, seed 7, learned patrolman"));
  // 20 episodes/s over the last interval: 700 to go in 35 s.
  EXPECT_THAT(screen, HasSubstr("episodes            300 of 1,000 (30.0%, ETA 35 s)"));
  EXPECT_THAT(screen, HasSubstr("20 s of 600 s (3.3%, ETA 9 min 40 s)"));
  EXPECT_EQ(ShortDuration(absl::Seconds(7530)), "2 h 05 min");
}

TEST(MonitorViewTest, BlockedIsTheShareOfTheLastIntervalAndColumnsStayAligned) {
  MonitorInput in{.stats = Stats(20, 300), .previous = Stats(10, 100)};
  AddActor(&*in.previous, 0, 100.0, 0);
  AddActor(&*in.previous, 1, 0.0, 0);
  AddActor(&in.stats, 0, 102.5, 0);      // 2.5 s of the last 10 s
  AddActor(&in.stats, 1, 0.0, 1234567);  // many lost: a wide column
  AddActor(&in.stats, 123456, 3.0, 0);   // new: no interval yet
  const std::vector<std::string> lines = Lines(MonitorScreen(in));
  std::vector<std::string> table;
  for (size_t i = 0; i < lines.size(); ++i) {
    if (lines[i].find("alive  last seen") != std::string::npos) {
      table.assign(lines.begin() + i, lines.end());
    }
  }
  ASSERT_EQ(table.size(), 4u);
  EXPECT_THAT(table[1], HasSubstr(" 25% "));
  EXPECT_THAT(table[2], HasSubstr("1,234,567"));
  EXPECT_THAT(table[3], HasSubstr(" - "));
  // Every column ends where its header ends (numbers align right).
  for (const char* column : {"lost", "blocked", "transitions"}) {
    const size_t end = table[0].find(column) + std::string(column).size();
    for (size_t r = 1; r < table.size(); ++r) {
      EXPECT_EQ(table[r][end - 1] != ' ' && (end == table[r].size() || table[r][end] == ' '), true)
          << column << " in row " << r << ":\n"
          << table[0] << "\n"
          << table[r];
    }
  }
}

TEST(MonitorViewTest, ASilentLearnerIsSaidAndWhetherItIsGone) {
  MonitorInput in{.stats = Stats(20, 300)};
  EXPECT_THAT(MonitorScreen(in), Not(HasSubstr("SILENT")));
  in.silent = absl::Seconds(12);
  in.learner_gone = true;
  EXPECT_THAT(MonitorScreen(in), HasSubstr("LEARNER SILENT      no stats for 12 s"));
  EXPECT_THAT(MonitorScreen(in), HasSubstr("its DDS participant is gone"));
  in.learner_gone = false;
  EXPECT_THAT(MonitorScreen(in), HasSubstr("its DDS participant is still there"));
}

// The rule mndq_monitor and mndq_dashboard share (tools/stats_watch.h): three stats intervals
// without a message, and at least DDS's lease of 3 s.
TEST(SilentTest, ThreeStatsIntervalsAndAtLeastTheLease) {
  EXPECT_FALSE(Silent(absl::Seconds(3), nullptr));
  EXPECT_TRUE(Silent(absl::Milliseconds(3001), nullptr));
  proto::RunConfig c;
  c.mutable_settings()->set_stats_interval_ms(250);
  EXPECT_FALSE(Silent(absl::Milliseconds(2900), &c));  // 12 intervals, but within the lease
  EXPECT_TRUE(Silent(absl::Milliseconds(3100), &c));
  c.mutable_settings()->set_stats_interval_ms(2000);
  EXPECT_FALSE(Silent(absl::Seconds(5), &c));
  EXPECT_TRUE(Silent(absl::Milliseconds(6100), &c));
}

}  // namespace
}  // namespace mndq
