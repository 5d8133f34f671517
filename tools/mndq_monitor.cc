// mndq_monitor: watches a run's stats topic. A live one-screen view that refreshes with each
// stats message; --json prints one JSON object a line; --once prints one and exits.
#include <unistd.h>

#include <cstdio>

#include "absl/strings/str_cat.h"
#include "absl/strings/str_format.h"
#include "common/cli/cli.h"
#include "common/transport/run_address.h"
#include "common/transport/dds_transport.h"
#include "common/run/run_files.h"
#include "common/util/signals.h"
#include "common/wire/wire.h"
#include "gflags/gflags.h"
#include "glog/logging.h"

DEFINE_string(run_id, "", "the run to watch");
DEFINE_bool(json, false, "print each stats message as one JSON object on one line");
DEFINE_bool(once, false, "print the first stats message and exit");
DEFINE_double(timeout_s, 10, "give up when no stats come for this many seconds");
DEFINE_int32(dds_domain, 0, "DDS domain id (0 to 232)");

namespace mndq {
namespace {

// Stats messages this monitor dropped, by reason (proto/README.md "Validation").
std::string DroppedHere(const DropCounts& dropped) {
  uint64_t total = 0;
  std::string out;
  for (const auto& [reason, n] : dropped) {
    total += n;
    absl::StrAppend(&out, " ", reason, " ", n);
  }
  return absl::StrCat(total, out);
}

std::string Screen(const proto::Stats& s, const DropCounts& dropped_here) {
  std::string out = absl::StrFormat(
      "run %s%s   %.1f s\n"
      "table version       %d\n"
      "transitions         %d  (%.0f/s)\n"
      "planning updates    %.0f/s\n"
      "episodes            %d\n"
      "last %3d episodes   reward %.2f  steps %.1f  collisions %.3f  success %.1f%%\n"
      "actors alive        %d\n"
      "dropped             %d  lost %d  (stats messages dropped here: %s)\n",
      s.run_id(), s.done() ? "  (done)" : "", s.elapsed_s(), s.table_version(),
      s.transitions_total(), s.transitions_per_s(), s.planning_updates_per_s(), s.episodes_total(),
      s.window_episodes(), s.mean_reward(), s.mean_steps(), s.mean_collisions(),
      100 * s.success_rate(), s.actors_alive(), s.dropped_total(), s.lost_total(),
      DroppedHere(dropped_here));
  for (const auto& [reason, count] : s.dropped()) {
    absl::StrAppendFormat(&out, "  %-12s %d\n", reason, count);
  }
  out += "actor  alive  last seen  lag  transitions  episodes  lost  blocked  dropped\n";
  for (const proto::ActorStats& a : s.actors()) {
    absl::StrAppendFormat(&out, "%5d  %-5s  %7.1f s  %3d  %11d  %8d  %4d  %6.1f s  %s%s\n",
                          a.actor_id(), a.alive() ? "yes" : "no", a.last_seen_s(),
                          a.policy_lag(), a.transitions(), a.episodes(), a.lost(), a.blocked_s(),
                          DroppedHere(DropCounts(a.dropped().begin(), a.dropped().end())),
                          a.processes() > 1 ? "  (id used by several processes)" : "");
  }
  return out;
}

// A learner that comes back (resumed) starts its sequence again; it cannot do so sooner than
// DDS notices the old one is gone (deploy/cyclonedds.xml's lease is 3 s).
constexpr absl::Duration kRestartAfter = absl::Seconds(3);

int Main(int argc, char** argv) {
  FLAGS_logtostderr = true;
  ParseFlagsOrExit(argc, argv,
                   "watches the stats of a distributed MNDQ run.\n"
                   "  mndq_monitor --run_id=X [--json] [--once] [--timeout_s=10]");
  google::InitGoogleLogging(argv[0]);
  if (absl::Status s = ValidateRunId(FLAGS_run_id); !s.ok()) ExitBadInput(s);
  RequireFlag(FLAGS_timeout_s > 0, "timeout_s", FLAGS_timeout_s, "must be > 0");
  if (absl::Status s = ValidateDdsDomain(FLAGS_dds_domain); !s.ok()) ExitBadInput(s);
  const std::atomic<bool>& stop = StopFlag();
  absl::StatusOr<std::unique_ptr<DdsTransport>> transport =
      DdsTransport::Create(FLAGS_dds_domain, FLAGS_run_id);
  if (!transport.ok()) {
    std::fprintf(stderr, "mndq_monitor: %s\n", std::string(transport.status().message()).c_str());
    return 1;
  }
  const ShutdownWatchdog watchdog;  // after the transport: it goes first
  absl::StatusOr<std::unique_ptr<Reader>> reader = (*transport)->CreateReader(Topic::kStats);
  if (!reader.ok()) {
    std::fprintf(stderr, "mndq_monitor: %s\n", std::string(reader.status().message()).c_str());
    return 1;
  }
  const bool tty = isatty(fileno(stdout)) && !FLAGS_json;
  DropCounts dropped;
  // The newest sequence number taken from each sender, and when: a replayed or older one is
  // dropped, unless nothing came for a while (a learner started again counts from 1).
  std::map<uint32_t, std::pair<uint64_t, absl::Time>> newest;
  auto drop = [&](const char* reason) {
    const uint64_t n = ++dropped[reason];
    LOG_EVERY_T(WARNING, 1) << "dropped a stats message: " << reason << " (" << n
                            << " for this reason so far)";
  };
  absl::Time last = absl::Now();
  std::vector<Envelope> got;
  while (!stop.load()) {
    if (absl::Now() - last > absl::Seconds(FLAGS_timeout_s)) {
      std::fprintf(stderr, "mndq_monitor: no stats within %g s on %s\n", FLAGS_timeout_s,
                   (*transport)->Describe().c_str());
      return 1;
    }
    (*reader)->Wait(absl::Milliseconds(100));
    got.clear();
    if (!(*reader)->Take(&got, 16).ok()) continue;
    for (const Envelope& e : got) {
      proto::Stats s;
      const char* reason = nullptr;
      if (const char* why = CheckLearnerEnvelope(e, FLAGS_run_id); why != nullptr) {
        drop(why);
        continue;
      }
      if (!DecodeStats(e.payload, FLAGS_run_id, &s, &reason)) {
        drop(reason);
        continue;
      }
      const absl::Time now = absl::Now();
      auto [it, first] = newest.try_emplace(e.sender, e.seq, now);
      if (e.seq == 0 || (!first && e.seq > it->second.first + kMaxSeqGap)) {
        drop(kDropSequence);
        continue;
      }
      if (!first && e.seq <= it->second.first && now - it->second.second < kRestartAfter) {
        drop(kDropDuplicate);
        continue;
      }
      it->second = {e.seq, now};
      last = now;
      if (FLAGS_json) {
        std::printf("%s\n", StatsJson(s).c_str());
      } else {
        std::printf("%s%s", tty ? "\033[H\033[2J" : "", Screen(s, dropped).c_str());
        if (!tty) std::printf("\n");
      }
      std::fflush(stdout);
      if (FLAGS_once) return 0;
      if (s.done()) {
        if (!FLAGS_json) std::printf("run %s is done.\n", FLAGS_run_id.c_str());
        return 0;
      }
    }
  }
  return 0;
}

}  // namespace
}  // namespace mndq

int main(int argc, char** argv) { return mndq::Main(argc, argv); }
