// mndq_actor: one environment actor of a distributed run (docs/distributed.md).
#include "absl/strings/str_cat.h"
#include "actor/actor.h"
#include "common/cli/cli.h"
#include "common/cli/run_address_flags.h"
#include "common/transport/dds_transport.h"
#include "common/util/memory.h"
#include "common/util/signals.h"
#include "common/wire/wire.h"
#include "gflags/gflags.h"
#include "glog/logging.h"

DEFINE_int32(actor_id, 0, "this actor's id, unique in the run (0 to 65535)");
DEFINE_uint64(seed, 0, "seeds the environment and policy with (seed, actor id); 0: the run's seed");
DEFINE_int32(batch_size, 1024, "a batch goes out at this many transitions…");
DEFINE_int32(batch_ms, 20, "…or when its first transition is this old");
DEFINE_double(wait_s, 10, "give up when no learner answers within this many seconds");
DEFINE_double(orphan_timeout_s, 60,
              "when the learner is gone, wait this long for one, then exit 1");

namespace mndq {
namespace {

// "3 (decode 2, stale 1)", or "0".
std::string DropSummary(const DropCounts& dropped) {
  uint64_t total = 0;
  std::string by_reason;
  for (const auto& [reason, n] : dropped) {
    total += n;
    absl::StrAppend(&by_reason, by_reason.empty() ? "" : ", ", reason, " ", n);
  }
  return total == 0 ? "0" : absl::StrCat(total, " (", by_reason, ")");
}

int Main(int argc, char** argv) {
  FLAGS_logtostderr = true;
  SetFlagHelp("run_id", "the run to join (the learner's --run_id)");
  KeepFreedBuffers();  // deltas and keyframes of megabytes, parsed and freed every broadcast
  ParseFlagsOrExit(argc, argv,
                   "an environment actor of a distributed MNDQ run.\n"
                   "  mndq_actor --run_id=X --actor_id=N");
  google::InitGoogleLogging(argv[0]);
  ValidateRunAddressFlagsOrExit();
  RequireFlag(FLAGS_actor_id >= 0 && FLAGS_actor_id <= 65535, "actor_id", FLAGS_actor_id,
              "must be in [0, 65535]");
  RequireFlag(FLAGS_batch_size >= 1 && FLAGS_batch_size <= kMaxBatchTransitions, "batch_size",
              FLAGS_batch_size, absl::StrCat("must be in [1, ", kMaxBatchTransitions, "]"));
  RequireFlag(FLAGS_batch_ms >= 0, "batch_ms", FLAGS_batch_ms, "must be >= 0");
  RequireFlag(FLAGS_wait_s > 0, "wait_s", FLAGS_wait_s, "must be > 0");
  RequireFlag(FLAGS_orphan_timeout_s > 0, "orphan_timeout_s", FLAGS_orphan_timeout_s,
              "must be > 0");
  const std::atomic<bool>& stop = StopFlag();
  absl::StatusOr<std::unique_ptr<DdsTransport>> transport =
      DdsTransport::Create(FLAGS_dds_domain, FLAGS_run_id);
  if (!transport.ok()) {
    std::fprintf(stderr, "mndq_actor: %s\n", std::string(transport.status().message()).c_str());
    return 1;
  }
  const ShutdownWatchdog watchdog;  // after the transport: it goes first
  ActorOptions options;
  options.run_id = FLAGS_run_id;
  options.actor_id = FLAGS_actor_id;
  options.seed = FLAGS_seed;
  options.batch_size = FLAGS_batch_size;
  options.batch_interval = absl::Milliseconds(FLAGS_batch_ms);
  options.wait = absl::Seconds(FLAGS_wait_s);
  options.orphan_timeout = absl::Seconds(FLAGS_orphan_timeout_s);
  absl::StatusOr<std::unique_ptr<Actor>> actor = Actor::Connect(transport->get(), options, stop);
  if (!actor.ok()) {
    if (absl::IsCancelled(actor.status())) return 0;
    std::fprintf(stderr, "mndq_actor %d: %s\n", FLAGS_actor_id,
                 std::string(actor.status().message()).c_str());
    return 1;
  }
  LOG(INFO) << "actor " << FLAGS_actor_id << " joined run " << FLAGS_run_id << " ("
            << (*actor)->config().algo() << " on " << DescribeMap((*actor)->setup().map())
            << "), table version " << (*actor)->table_version();
  const absl::Status s = (*actor)->Run(stop);
  const ActorCounters& c = (*actor)->counters();
  LOG(INFO) << "actor " << FLAGS_actor_id << " stopped"
            << (!s.ok()       ? " (error)"
                : stop.load() ? " (signal)"
                              : " (run done)")
            << ": " << c.episodes << " episodes, " << c.transitions_published << " transitions in "
            << c.batches_published << " batches, " << c.table_swaps << " table swaps ("
            << c.keyframes << " keyframes, " << c.deltas << " deltas; " << c.deltas_unused
            << " deltas unused), " << c.write_retries << " blocked writes, " << c.unsent_transitions
            << " transitions not sent at the end, " << c.flow_waits << " flow-control waits ("
            << absl::FormatDuration(c.flow_wait_time) << "), " << c.learner_gone
            << " times without a learner (" << c.learner_calls
            << " calls for one); table latency p50 " << c.SwapLatencyQuantile(0.5) << " ms, p99 "
            << c.SwapLatencyQuantile(0.99) << " ms; dropped " << DropSummary(c.dropped);
  if (!s.ok()) {
    std::fprintf(stderr, "mndq_actor %d: %s\n", FLAGS_actor_id, std::string(s.message()).c_str());
    return 1;
  }
  return 0;
}

}  // namespace
}  // namespace mndq

int main(int argc, char** argv) { return mndq::Main(argc, argv); }
