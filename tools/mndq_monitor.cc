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

DEFINE_bool(json, false, "print each stats message as one JSON object on one line");
DEFINE_bool(once, false, "print the first stats message and exit");
DEFINE_double(timeout_s, 10,
              "give up (exit 1) when no stats of the run come within this many seconds of the "
              "start; once they have, a learner gone silent is waited for");
DEFINE_bool(list, false, "list the runs on the DDS domain (their learners and actors) and exit");

namespace mndq {
namespace {

// A learner that comes back (resumed) starts its sequence again; it cannot do so sooner than
// DDS notices the old one is gone (deploy/cyclonedds.xml's lease is 3 s).
constexpr absl::Duration kRestartAfter = absl::Seconds(3);

// Takes the stats messages of the run's learner and drops, counting them by reason, those
// that are not its, do not decode, or come out of sequence. The learner is the process
// (Envelope::origin) whose stats it took first; another's are dropped as "foreign" while that
// one is alive, and followed when it is gone (a resumed learner).
class StatsFilter {
 public:
  explicit StatsFilter(Reader* reader) : reader_(reader) {}

  // The stats `e` carries, or none when it is dropped.
  std::optional<proto::Stats> Take(const Envelope& e) {
    proto::Stats s;
    DropReason reason = DropReason::kDecode;
    if (const std::optional<DropReason> why = CheckLearnerEnvelope(e, FLAGS_run_id)) {
      Drop(*why);
      return std::nullopt;
    }
    if (!DecodeStats(e.payload, FLAGS_run_id, &s, &reason)) {
      Drop(reason);
      return std::nullopt;
    }
    const absl::Time now = absl::Now();
    // Sequence numbers per process: another's cannot move the learner's.
    if (newest_.size() >= 64 && !newest_.contains(e.origin)) newest_.clear();
    auto [it, first] = newest_.try_emplace(e.origin, e.seq, now);
    if (e.seq == 0 || (!first && e.seq > it->second.first + kMaxSeqGap)) {
      Drop(DropReason::kSequence);
      return std::nullopt;
    }
    if (!first && e.seq <= it->second.first && now - it->second.second < kRestartAfter) {
      Drop(DropReason::kDuplicate);
      return std::nullopt;
    }
    it->second = {e.seq, now};
    if (e.origin != learner_ && (learner_ == 0 || !reader_->OriginAlive(learner_))) {
      if (learner_ != 0) {
        LOG(INFO) << "the learner followed (DDS participant " << learner_
                  << ") is gone; following participant " << e.origin;
      }
      learner_ = e.origin;
    }
    if (e.origin != learner_) {
      foreign_ = e.origin;
      Drop(DropReason::kForeign);
      return std::nullopt;
    }
    return s;
  }

  const DropCounts& dropped() const { return dropped_; }
  // The process followed as the learner (0: none yet).
  uint64_t learner() const { return learner_; }
  // The last process whose stats were dropped as foreign (0: none).
  uint64_t foreign() const { return foreign_; }

 private:
  void Drop(DropReason why) {
    const absl::string_view reason = DropReasonName(why);
    const uint64_t n = ++dropped_[std::string(reason)];
    LOG_EVERY_T(WARNING, 1) << "dropped a stats message: " << reason << " (" << n
                            << " for this reason so far)";
  }

  Reader* reader_;
  uint64_t learner_ = 0;  // the process followed
  uint64_t foreign_ = 0;
  DropCounts dropped_;
  // The newest sequence number taken from each process, and when: a replayed or older one is
  // dropped, unless nothing came for a while (a learner started again counts from 1).
  std::map<uint64_t, std::pair<uint64_t, absl::Time>> newest_;
};

// The learner's configuration, by the process that published it: the header and the limits
// of the screen.
class ConfigWatch {
 public:
  explicit ConfigWatch(Reader* reader) : reader_(reader) {}  // null: none
  void Poll() {
    std::vector<Envelope> got;
    if (reader_ == nullptr || !reader_->Take(&got, 16).ok()) return;
    for (const Envelope& e : got) {
      proto::RunConfig config;
      DropReason reason = DropReason::kDecode;
      if (CheckLearnerEnvelope(e, FLAGS_run_id) || !DecodeConfig(e.payload, &config, &reason)) {
        continue;
      }
      if (configs_.size() >= 16 && !configs_.contains(e.origin)) configs_.clear();
      configs_[e.origin] = std::move(config);
    }
  }
  std::optional<proto::RunConfig> Of(uint64_t origin) const {
    const auto it = configs_.find(origin);
    return it == configs_.end() ? std::nullopt : std::optional(it->second);
  }

 private:
  Reader* reader_;
  std::map<uint64_t, proto::RunConfig> configs_;
};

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
  StatsFilter filter(reader->get());
  ConfigWatch configs(config_reader.ok() ? config_reader->get() : nullptr);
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
    // Silent: three stats intervals without a message (at least 3 s, DDS's lease). Redrawn
    // every second on a terminal, said every 5 s otherwise.
    const double interval_ms =
        shown && shown->config ? shown->config->settings().stats_interval_ms() : 0;
    const absl::Duration quiet = now - last;
    if (shown && quiet > std::max(absl::Seconds(3), absl::Milliseconds(3 * interval_ms)) &&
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
