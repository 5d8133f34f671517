// mndq_monitor: watches a run's stats topic. A live one-screen view that refreshes with each
// stats message (tools/monitor_view.h), and says when the learner has gone silent; --json
// prints one JSON object a line; --once prints one and exits; --list lists the runs on the
// DDS domain.
#include <unistd.h>

#include <cstdio>
#include <map>
#include <optional>
#include <vector>

#include "absl/strings/str_cat.h"
#include "absl/strings/str_format.h"
#include "common/cli/cli.h"
#include "common/cli/run_address_flags.h"
#include "common/run/run_files.h"
#include "common/transport/dds_transport.h"
#include "common/util/signals.h"
#include "common/wire/wire.h"
#include "gflags/gflags.h"
#include "glog/logging.h"
#include "tools/monitor_view.h"
#include "tools/stats_watch.h"

DEFINE_bool(json, false, "print each stats message as one JSON object on one line");
DEFINE_bool(once, false, "print the first stats message and exit");
DEFINE_double(timeout_s, 10,
              "give up (exit 1) when no stats of the run come within this many seconds of the "
              "start; once they have, a learner gone silent is waited for");
DEFINE_bool(list, false, "list the runs on the DDS domain (their learners and actors) and exit");

namespace mndq {
namespace {

// One screen on stdout (cleared first on a tty), or the stats as a JSON line (--json).
void Print(const MonitorInput& in, bool tty) {
  if (FLAGS_json) {
    std::printf("%s\n", StatsJson(in.stats).c_str());
  } else {
    std::printf("%s%s", tty ? "\033[H\033[2J" : "", MonitorScreen(in).c_str());
    if (!tty) std::printf("\n");
  }
  std::fflush(stdout);
}

int List(DdsTransport* transport) {
  absl::StatusOr<std::vector<RunOnDomain>> runs = transport->ListRuns(absl::Seconds(2));
  if (!runs.ok()) {
    std::fprintf(stderr, "mndq_monitor: %s\n", std::string(runs.status().message()).c_str());
    return 1;
  }
  std::printf("runs on DDS domain %d: %zu\n", FLAGS_dds_domain, runs->size());
  for (const RunOnDomain& r : *runs) {
    std::printf("  %s  (%d learner process%s, %d actor%s)\n", r.run_id.c_str(), r.learners,
                r.learners == 1 ? "" : "es", r.actors, r.actors == 1 ? "" : "s");
  }
  return 0;
}

int Main(int argc, char** argv) {
  FLAGS_logtostderr = true;
  SetFlagHelp("run_id", "the run to watch");
  ParseFlagsOrExit(argc, argv,
                   "watches the stats of a distributed MNDQ run.\n"
                   "  mndq_monitor --run_id=X [--json] [--once] [--timeout_s=10]\n"
                   "  mndq_monitor --list [--dds_domain=N]");
  google::InitGoogleLogging(argv[0]);
  if (FLAGS_list) {
    ValidateDdsDomainFlagOrExit();
  } else {
    ValidateRunAddressFlagsOrExit();
  }
  RequireFlag(FLAGS_timeout_s > 0, "timeout_s", FLAGS_timeout_s, "must be > 0");
  const std::atomic<bool>& stop = StopFlag();
  absl::StatusOr<std::unique_ptr<DdsTransport>> transport =
      DdsTransport::Create(FLAGS_dds_domain, FLAGS_list ? "" : FLAGS_run_id);
  if (!transport.ok()) {
    std::fprintf(stderr, "mndq_monitor: %s\n", std::string(transport.status().message()).c_str());
    return 1;
  }
  const ShutdownWatchdog watchdog;  // after the transport: it goes first
  if (FLAGS_list) return List(transport->get());
  absl::StatusOr<std::unique_ptr<Reader>> reader = (*transport)->CreateReader(Topic::kStats);
  if (!reader.ok()) {
    std::fprintf(stderr, "mndq_monitor: %s\n", std::string(reader.status().message()).c_str());
    return 1;
  }
  // The configuration only makes the screen's header and limits: a monitor whose DDS Security
  // permissions predate it (stats only) goes on without.
  absl::StatusOr<std::unique_ptr<Reader>> config_reader =
      (*transport)->CreateReader(Topic::kConfig);
  if (!config_reader.ok()) {
    LOG(WARNING) << "no run configuration on the screen: " << config_reader.status().message();
  }
  const bool tty = isatty(fileno(stdout)) && !FLAGS_json;
  StatsFilter filter(reader->get(), FLAGS_run_id);
  ConfigWatch configs(config_reader.ok() ? config_reader->get() : nullptr, FLAGS_run_id);
  const absl::Time start = absl::Now();
  absl::Time last = start, said_silent = absl::InfinitePast();
  std::optional<MonitorInput> shown;  // the newest screen's input
  std::vector<Envelope> got;
  while (!stop.load()) {
    const absl::Time now = absl::Now();
    if (!shown && now - start > absl::Seconds(FLAGS_timeout_s)) {
      std::fprintf(stderr,
                   "mndq_monitor: no stats of run %s within %g s on %s: is the run id or the "
                   "domain mistyped? (mndq_monitor --list --dds_domain=%d lists the runs)\n",
                   FLAGS_run_id.c_str(), FLAGS_timeout_s, (*transport)->Describe().c_str(),
                   FLAGS_dds_domain);
      return 1;
    }
    // Silent (stats_watch.h): redrawn every second on a terminal, said every 5 s otherwise.
    const absl::Duration quiet = now - last;
    if (shown && Silent(quiet, shown->config ? &*shown->config : nullptr) &&
        now - said_silent >= (tty ? absl::Seconds(1) : absl::Seconds(5))) {
      said_silent = now;
      shown->silent = quiet;
      shown->learner_gone = !(*reader)->OriginAlive(filter.learner());
      if (FLAGS_json) {
        std::fprintf(stderr,
                     "mndq_monitor: the learner of run %s has sent no stats for %s (%s); "
                     "waiting\n",
                     FLAGS_run_id.c_str(), ShortDuration(quiet).c_str(),
                     shown->learner_gone ? "its DDS participant is gone" : "it is still there");
      } else {
        Print(*shown, tty);
      }
    }
    (*reader)->Wait(absl::Milliseconds(100));
    configs.Poll();
    got.clear();
    if (!(*reader)->Take(&got, 16).ok()) continue;
    for (const Envelope& e : got) {
      std::optional<proto::Stats> s = filter.Take(e);
      if (!s) continue;
      last = absl::Now();
      MonitorInput in;
      if (shown && shown->stats.epoch() == s->epoch() &&
          shown->stats.elapsed_s() < s->elapsed_s()) {
        in.previous = std::move(shown->stats);
      }
      in.stats = std::move(*s);
      in.config = configs.Of(filter.learner());
      in.dropped_here = filter.dropped();
      in.foreign = filter.foreign();
      shown = std::move(in);
      Print(*shown, tty);
      if (FLAGS_once) return 0;
      if (shown->stats.done()) {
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
