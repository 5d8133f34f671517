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

}  // namespace mndq

#endif  // MNDQ_TOOLS_MONITOR_VIEW_H_
