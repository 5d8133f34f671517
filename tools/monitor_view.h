// What mndq_monitor shows of a run (docs/distributed.md "Stats and mndq_monitor"): the screen
// of one stats message, with the run's configuration when the learner's has come (its map,
// algorithm and seed, and the progress towards --max_episodes and --max_seconds), the rates
// of the last interval (the previous message's), and a line when the learner has gone silent.
#ifndef MNDQ_TOOLS_MONITOR_VIEW_H_
#define MNDQ_TOOLS_MONITOR_VIEW_H_

#include <cstdint>
#include <optional>
#include <string>

#include "absl/time/time.h"
#include "common/wire/drop_reason.h"
#include "common/wire/wire.h"
#include "proto/mndq.pb.h"

namespace mndq {

// 1234567 -> "1,234,567".
std::string Thousands(uint64_t n);

// "2 h 05 min", "3 min 20 s", "42 s".
std::string ShortDuration(absl::Duration d);

struct MonitorInput {
  proto::Stats stats = {};
  // The learner's message before it, of the same epoch (the blocked share and the episode
  // rate of the ETA are over the interval between the two).
  std::optional<proto::Stats> previous = std::nullopt;
  std::optional<proto::RunConfig> config = std::nullopt;  // the learner's, once it has come
  DropCounts dropped_here = {};  // stats messages this monitor dropped, by reason
  uint64_t foreign = 0;          // the last process whose stats were dropped as foreign
  // Since the last stats message, when the learner has gone silent (zero: it has not), and
  // whether its DDS participant is gone (its lease ran out) or only quiet.
  absl::Duration silent = absl::ZeroDuration();
  bool learner_gone = false;
};

// The screen, lines ending in '\n'.
std::string MonitorScreen(const MonitorInput& in);

// The progress of a run towards the limits of its configuration, as mndq_monitor and
// mndq_dashboard show it: "300 of 1,000 (30.0%, ETA 35 s)" towards --max_episodes and
// "20 s of 600 s (3.3%, ETA 9 min 40 s)" towards --max_seconds (each empty when the run has
// no such limit). The episode rate of the ETA is that of the interval since `previous` (of the
// same epoch; null: none), else of the learner's run so far.
struct RunProgress {
  std::string episodes;
  std::string time;
};
RunProgress ProgressOf(const proto::Stats& stats, const proto::Stats* previous,
                       const proto::RunConfig& config);

}  // namespace mndq

#endif  // MNDQ_TOOLS_MONITOR_VIEW_H_
