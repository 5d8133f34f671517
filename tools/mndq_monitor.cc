// mndq_monitor: watches a run's stats topic. A live one-screen view that refreshes with each
// stats message; --json prints one JSON object a line; --once prints one and exits.
#include <unistd.h>

#include <cstdio>
#include <map>
#include <optional>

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

DEFINE_bool(json, false, "print each stats message as one JSON object on one line");
DEFINE_bool(once, false, "print the first stats message and exit");
DEFINE_double(timeout_s, 10, "give up when no stats come for this many seconds");

namespace mndq {
namespace {

// Stats messages this monitor dropped, by reason (proto/README.md "Validation").
std::string DroppedHere(const DropCounts& dropped) {
  uint64_t total = 0;
  std::string out;
  for (const auto& [reason, n] : dropped) {
    if (__builtin_add_overflow(total, n, &total)) total = ~uint64_t{0};
    absl::StrAppend(&out, " ", reason, " ", n);
  }
  return absl::StrCat(total, out);
}

std::string Screen(const proto::Stats& s, const DropCounts& dropped_here, uint64_t foreign) {
  std::string out = absl::StrFormat(
      "run %s%s   %.1f s\n"
      "table version       %d  (learner epoch %d)\n"
      "transitions         %d  (%.0f/s)\n"
      "planning updates    %.0f/s\n"
      "episodes            %d\n"
      "last %3d episodes   reward %.2f  steps %.1f  collisions %.3f  success %.1f%%\n"
      "actors alive        %d\n"
      "dropped             %d  lost %d  (stats messages dropped here: %s)\n",
      s.run_id(), s.done() ? "  (done)" : "", s.elapsed_s(), s.table_version(), s.epoch(),
      s.transitions_total(), s.transitions_per_s(), s.planning_updates_per_s(), s.episodes_total(),
      s.window_episodes(), s.mean_reward(), s.mean_steps(), s.mean_collisions(),
      100 * s.success_rate(), s.actors_alive(), s.dropped_total(), s.lost_total(),
      DroppedHere(dropped_here));
  for (const auto& [reason, count] : s.dropped()) {
    absl::StrAppendFormat(&out, "  %-12s %d\n", reason, count);
  }
  if (s.has_eval()) {
    const proto::GreedyEval& g = s.eval();
    absl::StrAppendFormat(&out,
                          "greedy policy       success %.1f%%  collisions %.3f  steps %.1f  (%d "
                          "episodes on version %d, taken at %.1f s)\n",
                          100 * g.success_rate(), g.mean_collisions(), g.mean_steps(), g.episodes(),
                          g.table_version(), g.elapsed_s());
  }
  if (s.sends_refused() > 0) {
    absl::StrAppendFormat(&out,
                          "not sent            %d  (snapshots and stats larger than their limit)\n",
                          s.sends_refused());
  }
  if (s.episodes_unverified() > 0) {
    absl::StrAppendFormat(&out,
                          "unverified          %d  (episode records not counted: their start was "
                          "not seen)\n",
                          s.episodes_unverified());
  }
  if (s.quarantined_size() > 0) {
    absl::StrAppendFormat(&out,
                          "quarantined         %d process(es): 20 of their batches refused "
                          "within 1 s; their batches are dropped unread for 30 s\n",
                          s.quarantined_size());
  }
  for (const proto::ActorStats& a : s.actors()) {
    if (a.foreign_readers() == 0) continue;
    absl::StrAppendFormat(&out,
                          "WARNING             actor %d: %d reader(s) of its transitions are not "
                          "the learner's (without DDS Security one that never reads holds its "
                          "writes: see blocked)\n",
                          a.actor_id(), a.foreign_readers());
  }
  if (s.other_learners() > 0) {
    absl::StrAppendFormat(&out,
                          "WARNING             the learner sees %d other learner(s) of this run "
                          "(a second one started by mistake, or a rogue): actors follow one\n",
                          s.other_learners());
  }
  if (const auto it = dropped_here.find(std::string(DropReasonName(DropReason::kForeign)));
      it != dropped_here.end()) {
    absl::StrAppendFormat(&out,
                          "WARNING             %d stats messages of another process (DDS "
                          "participant %d) dropped: a second learner, or forged\n",
                          it->second, foreign);
  }
  out += "actor  alive  last seen  lag  transitions  episodes  lost  blocked  dropped\n";
  for (const proto::ActorStats& a : s.actors()) {
    absl::StrAppendFormat(&out, "%5d  %-5s  %7.1f s  %3d  %11d  %8d  %4d  %6.1f s  %s%s\n",
                          a.actor_id(), a.alive() ? "yes" : "no", a.last_seen_s(), a.policy_lag(),
                          a.transitions(), a.episodes(), a.lost(), a.blocked_s(),
                          DroppedHere(DropCounts(a.dropped().begin(), a.dropped().end())),
                          a.processes() > 1 ? "  (id used by several processes)" : "");
  }
  return out;
}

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

// One stats message on stdout: a JSON line (--json), or the screen (cleared first on a tty).
void PrintStats(const proto::Stats& s, const StatsFilter& filter, bool tty) {
  if (FLAGS_json) {
    std::printf("%s\n", StatsJson(s).c_str());
  } else {
    std::printf("%s%s", tty ? "\033[H\033[2J" : "",
                Screen(s, filter.dropped(), filter.foreign()).c_str());
    if (!tty) std::printf("\n");
  }
  std::fflush(stdout);
}

int Main(int argc, char** argv) {
  FLAGS_logtostderr = true;
  SetFlagHelp("run_id", "the run to watch");
  ParseFlagsOrExit(argc, argv,
                   "watches the stats of a distributed MNDQ run.\n"
                   "  mndq_monitor --run_id=X [--json] [--once] [--timeout_s=10]");
  google::InitGoogleLogging(argv[0]);
  ValidateRunAddressFlagsOrExit();
  RequireFlag(FLAGS_timeout_s > 0, "timeout_s", FLAGS_timeout_s, "must be > 0");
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
  StatsFilter filter(reader->get());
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
      const std::optional<proto::Stats> s = filter.Take(e);
      if (!s) continue;
      last = absl::Now();
      PrintStats(*s, filter, tty);
      if (FLAGS_once) return 0;
      if (s->done()) {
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
