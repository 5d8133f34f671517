// mndq_dashboard's state (tools/dashboard_state.h): the page's JSON, Prometheus's text format,
// a history that keeps its whole span within its bound, and the update number the server-sent
// events wait on.
#include "tools/dashboard_state.h"

#include <thread>

#include "absl/strings/match.h"
#include "absl/strings/str_format.h"
#include "absl/strings/str_split.h"
#include "gmock/gmock.h"
#include "google/protobuf/struct.pb.h"
#include "google/protobuf/util/json_util.h"
#include "gtest/gtest.h"

namespace mndq {
namespace {

using ::testing::HasSubstr;

proto::Stats Stats(double elapsed) {
  proto::Stats s;
  s.set_run_id("r\"1");
  s.set_elapsed_s(elapsed);
  s.set_transitions_total(1000);
  s.set_planning_updates_total(5000);
  (*s.mutable_dropped())["decode"] = 3;
  proto::ActorStats* a = s.add_actors();
  a->set_actor_id(7);
  a->set_alive(true);
  a->set_transitions(1000);
  return s;
}

TEST(DashboardStateTest, TheJsonHoldsWhatThePageShows) {
  DashboardState state;
  EXPECT_THAT(state.Json(), HasSubstr("\"stats\": null"));
  proto::RunConfig c;
  c.set_algo("mndq");
  c.set_map_text("R.a\n..E\n");
  state.SetConfig(c);
  state.AddStats(Stats(1));
  state.SetSilent(absl::Seconds(4), true);
  state.SetPolicy(12, "step,robot_x\n0,0\n", "dx,dy\n", "");
  const std::string json = state.Json();
  EXPECT_THAT(json, HasSubstr("\"run_id\": \"r\\\"1\""));  // escaped
  EXPECT_THAT(json, HasSubstr("\"map_text\": \"R.a\\n..E\\n\""));
  EXPECT_THAT(json, HasSubstr("\"silent_s\": 4.0, \"learner_gone\": true"));
  EXPECT_THAT(json, HasSubstr("\"trajectory_csv\": \"step,robot_x\\n0,0\\n\""));
  EXPECT_THAT(json, HasSubstr("\"transitions_total\": 1000"));
}

// The progress and ETA are the monitor's (ProgressOf), from the last interval of one epoch.
TEST(DashboardStateTest, TheProgressIsTheMonitorsOverTheLastInterval) {
  DashboardState state;
  proto::RunConfig c;
  c.set_episodes(1000);
  c.set_max_seconds(600);
  state.AddStats(Stats(10));
  EXPECT_THAT(state.Json(), HasSubstr("\"progress\": null"));  // no configuration yet
  state.SetConfig(c);
  proto::Stats s = Stats(20);
  s.set_episodes_total(300);
  state.AddStats(s);  // 300 episodes in 10 s: 30/s, 700 to go
  EXPECT_THAT(state.Json(),
              HasSubstr("\"progress\": {\"episodes\": \"300 of 1,000 (30.0%, ETA 23 s)\", "
                        "\"time\": \"20 s of 600 s (3.3%, ETA 9 min 40 s)\"}"));
  // A learner that took over (another epoch): no interval to take a rate over but its own run.
  s.set_epoch(1);
  s.set_elapsed_s(100);
  state.AddStats(s);  // 3 episodes a second
  EXPECT_THAT(state.Json(), HasSubstr("\"episodes\": \"300 of 1,000 (30.0%, ETA 3 min 53 s)\""));
}

TEST(DashboardStateTest, MetricsAreInPrometheusTextFormat) {
  DashboardState state;
  state.AddStats(Stats(1));
  const std::string text = state.Metrics();
  EXPECT_THAT(text, HasSubstr("# TYPE mndq_transitions_total counter\n"
                              "mndq_transitions_total{run_id=\"r\\\"1\"} 1000\n"));
  EXPECT_THAT(text, HasSubstr("mndq_planning_updates_total{run_id=\"r\\\"1\"} 5000\n"));
  EXPECT_THAT(text, HasSubstr("mndq_dropped_total{run_id=\"r\\\"1\",reason=\"decode\"} 3\n"));
  EXPECT_THAT(text, HasSubstr("mndq_actor_alive{run_id=\"r\\\"1\",actor=\"7\"} 1\n"));
  // Every line a comment or "name{labels} value".
  for (absl::string_view line : absl::StrSplit(text, '\n', absl::SkipEmpty())) {
    if (absl::StartsWith(line, "#")) continue;
    EXPECT_NE(line.find("} "), absl::string_view::npos) << line;
  }
}

TEST(DashboardStateTest, TheHistoryStaysBoundedAndKeepsItsSpan) {
  DashboardState state;
  for (int i = 0; i < 3 * static_cast<int>(DashboardState::kMaxHistory); ++i)
    state.AddStats(Stats(i));
  const std::string json = state.Json();
  google::protobuf::Struct parsed;
  ASSERT_TRUE(google::protobuf::util::JsonStringToMessage(json, &parsed).ok());
  const size_t rows =
      parsed.fields().at("history").struct_value().fields().at("rows").list_value().values_size();
  EXPECT_GT(rows, DashboardState::kMaxHistory / 2);
  EXPECT_LE(rows, DashboardState::kMaxHistory);
  EXPECT_THAT(json, HasSubstr("[0.000, "));  // the first row is still there
  EXPECT_THAT(json, HasSubstr(absl::StrFormat("[%d.000, ", 3 * DashboardState::kMaxHistory - 1)));
}

TEST(DashboardStateTest, WaitForUpdateReturnsAtAChange) {
  DashboardState state;
  const uint64_t seen = state.update();
  EXPECT_EQ(state.WaitForUpdate(seen, absl::Milliseconds(10)), seen);  // nothing: the timeout
  std::thread t([&] {
    absl::SleepFor(absl::Milliseconds(50));
    state.AddStats(Stats(1));
  });
  const absl::Time start = absl::Now();
  EXPECT_NE(state.WaitForUpdate(seen, absl::Seconds(10)), seen);
  EXPECT_LT(absl::Now() - start, absl::Seconds(5));
  t.join();
}

// DNS rebinding: a page of another site whose name resolves to 127.0.0.1 sends its own name.
TEST(LoopbackHostTest, OnlyLoopbackNamesWithOrWithoutAPort) {
  for (const char* host :
       {"127.0.0.1", "127.0.0.1:8080", "localhost", "LocalHost:80", "[::1]", "[::1]:8080", ""}) {
    EXPECT_TRUE(LoopbackHost(host)) << host;
  }
  for (const char* host :
       {"evil.example", "evil.example:8080", "127.0.0.1.evil.example", "localhost.evil.example",
        "127.0.0.2", "127.0.0.1:", "127.0.0.1:80x", "127.0.0.1:1234567", "[::1", "[::1]x",
        "[::2]:80", "0.0.0.0:8080", "localhost:8080:80"}) {
    EXPECT_FALSE(LoopbackHost(host)) << host;
  }
}

}  // namespace
}  // namespace mndq
