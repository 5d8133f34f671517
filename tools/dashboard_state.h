// What mndq_dashboard serves (docs/dashboard.md): a run's stats now and over time, its
// configuration, whether the learner is silent, and the greedy policy's episode, risk table and
// value maps on the newest tables it has seen; as one JSON document for the page, and in
// Prometheus's text exposition format for /metrics. The DDS thread (or the run folder's files)
// puts, the HTTP threads read: every member is safe to call from any thread.
#ifndef MNDQ_TOOLS_DASHBOARD_STATE_H_
#define MNDQ_TOOLS_DASHBOARD_STATE_H_

#include <cstdint>
#include <deque>
#include <optional>
#include <string>

#include "absl/strings/string_view.h"
#include "absl/synchronization/mutex.h"
#include "absl/time/time.h"
#include "proto/mndq.pb.h"

namespace mndq {

class DashboardState {
 public:
  // Rows of the history kept: past it, every other row of its older half goes.
  static constexpr size_t kMaxHistory = 4000;

  // The run's id before its first stats (the metrics' label).
  void SetRunId(const std::string& run_id);
  void AddStats(const proto::Stats& stats);
  void SetConfig(const proto::RunConfig& config);
  // The learner's silence (zero: none) and whether its DDS participant is gone.
  void SetSilent(absl::Duration silent, bool gone);
  // The greedy episode (trajectory.csv's text), risk.csv's and values.csv's, on the tables of
  // `table_version` (none: a finished run's final tables).
  void SetPolicy(std::optional<uint64_t> table_version, std::string trajectory_csv,
                 std::string risk_csv, std::string values_csv);

  // {"run_id", "config": {algo, map_path, map_text, seed, episodes, max_seconds, patrolman} or
  // null, "stats": StatsJson or null, "progress": {"episodes", "time"} (ProgressOf, as
  // mndq_monitor shows it; null until both the stats and the configuration came), "history":
  // {"columns": [...], "rows": [[...], ...]}, "silent_s", "learner_gone", "policy":
  // {table_version, trajectory_csv, risk_csv, values_csv} or null, "update"}.
  std::string Json() const;
  // Counters and gauges of the newest stats, labelled with the run id (docs/dashboard.md
  // "Prometheus").
  std::string Metrics() const;

  // Bumped with every change; WaitForUpdate returns once it passes `seen` or after `timeout`.
  uint64_t update() const;
  uint64_t WaitForUpdate(uint64_t seen, absl::Duration timeout) const;

 private:
  mutable absl::Mutex mu_;
  std::string run_id_ ABSL_GUARDED_BY(mu_);
  std::optional<proto::RunConfig> config_ ABSL_GUARDED_BY(mu_);
  std::optional<proto::Stats> stats_ ABSL_GUARDED_BY(mu_);
  std::optional<proto::Stats> previous_ ABSL_GUARDED_BY(mu_);  // before stats_, same epoch
  std::deque<std::string> history_ ABSL_GUARDED_BY(mu_);       // each row's JSON array
  absl::Duration silent_ ABSL_GUARDED_BY(mu_);
  bool gone_ ABSL_GUARDED_BY(mu_) = false;
  std::string policy_ ABSL_GUARDED_BY(mu_);  // its JSON object, or empty
  uint64_t update_ ABSL_GUARDED_BY(mu_) = 0;
};

// Whether an HTTP Host header names this machine's loopback: 127.0.0.1, localhost or [::1],
// with or without a port (empty: a client that sent none, which no browser is). On loopback the
// dashboard serves only these: a page of another site whose name has been made to resolve to
// 127.0.0.1 (DNS rebinding) sends its own name, and is refused.
bool LoopbackHost(absl::string_view host);

}  // namespace mndq

#endif  // MNDQ_TOOLS_DASHBOARD_STATE_H_
