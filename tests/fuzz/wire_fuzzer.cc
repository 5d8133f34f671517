// libFuzzer target: every topic's decode and validation path (common/wire/wire.h, proto/README.md)
// on any payload. The first byte picks the topic (FuzzTopic), the rest is the payload:
//   config       DecodeConfig, then RunSetup::FromConfig and the tables it sizes (an actor)
//   transitions  DecodeBatch against the fuzz run, then Learner::Ingest of it twice (a
//                learner: validation, sequence accounting, update, model, planning)
//   tables       DecodeSnapshot into the fuzz run's tables, then the same bytes as a delta:
//                DecodeDelta and ApplyDelta onto them (an actor)
//   stats        DecodeStats (a monitor)
#include <cmath>
#include <cstddef>
#include <cstdint>
#include <cstring>
#include <memory>
#include <string>

#include "common/agent/agent_tables.h"
#include "common/run/run_setup.h"
#include "common/transport/inproc_transport.h"
#include "common/wire/table_delta.h"
#include "common/wire/wire.h"
#include "glog/logging.h"
#include "learner/learner.h"
#include "tests/fuzz/fuzz_run.h"

namespace mndq {
namespace {

// Not a DropReason: a check that refuses must replace it with one.
constexpr DropReason kUnset = static_cast<DropReason>(0xFF);

struct FuzzRun {
  proto::RunConfig config = FuzzRunConfig();
  std::unique_ptr<RunSetup> setup = *RunSetup::FromConfig(config);
};

const FuzzRun& Run() {
  static const FuzzRun* run = new FuzzRun;
  return *run;
}

void FuzzTransitions(const std::string& payload) {
  const FuzzRun& run = Run();
  DecodedBatch batch;
  DropReason reason = kUnset;
  if (!DecodeBatch(payload, run.setup->map(), run.setup->params(), run.setup->layout(), &batch,
                   &reason)) {
    CHECK(reason != kUnset) << "dropped without a reason";
    return;
  }
  InprocBus bus;
  InprocTransport transport(&bus, kFuzzRunId);
  LearnerOptions options;
  options.run_id = kFuzzRunId;
  absl::StatusOr<std::unique_ptr<Learner>> learner =
      Learner::Create(run.config, &transport, options);
  CHECK(learner.ok()) << learner.status();
  const Envelope e{kFuzzRunId, batch.actor_id, 1, payload};
  (*learner)->Ingest(e);
  // Taken whole, or refused whole (the audit against the map: learner/transition_audit.h) and
  // counted under one reason.
  const uint64_t taken = (*learner)->transitions_total();
  uint64_t dropped = 0;
  for (const auto& [reason_name, n] : (*learner)->dropped()) dropped += n;
  CHECK(taken == batch.transitions.size() || (taken == 0 && dropped == 1))
      << taken << " of " << batch.transitions.size() << " taken, " << dropped << " dropped";
  (*learner)->Ingest(e);  // a duplicate, or refused again: never taken twice
  CHECK_EQ((*learner)->transitions_total(), taken);
}

}  // namespace
}  // namespace mndq

extern "C" int LLVMFuzzerInitialize(int*, char***) {
  mndq::QuietLogs();
  mndq::Run();
  return 0;
}

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  using namespace mndq;
  if (size == 0) return 0;
  const auto topic = static_cast<FuzzTopic>(data[0] % kFuzzTopics);
  const std::string payload(reinterpret_cast<const char*>(data) + 1, size - 1);
  DropReason reason = kUnset;
  switch (topic) {
    case FuzzTopic::kConfig: {
      proto::RunConfig config;
      // DecodeConfig builds the RunSetup itself to check the map and parameters.
      if (!DecodeConfig(payload, &config, &reason)) return 0;
      absl::StatusOr<std::unique_ptr<RunSetup>> setup = RunSetup::FromConfig(config);
      if (setup.ok()) AgentTables tables((*setup)->layout());
      return 0;
    }
    case FuzzTopic::kTransitions:
      FuzzTransitions(payload);
      return 0;
    case FuzzTopic::kTables: {
      AgentTables tables(Run().setup->layout());
      SnapshotInfo info;
      if (!DecodeSnapshot(payload, &tables, &info, &reason)) {
        // Not a snapshot: tables of values of every sign and size, for the steps of a delta.
        for (QTable* q : {&tables.main, &tables.risk, &tables.risk_by_behaviour, &tables.patrol}) {
          for (size_t i = 0; i < q->values().size(); ++i) {
            q->values()[i] = std::ldexp(i % 3 == 0 ? -1.0 : 1.0, static_cast<int>(i % 41) - 30);
          }
        }
      }
      // The same bytes as a delta: accepted, it must apply to these tables without a fault.
      proto::TableDelta delta;
      uint64_t base = 0;
      if (DecodeDelta(payload, tables, &delta, &info, &base, &reason)) {
        // Applied, every value is finite; refused (steps that lead to a value that is not),
        // nothing is written.
        const AgentTables before = tables;
        const bool applied = ApplyDelta(delta, &tables);
        for (auto [now, then] :
             {std::pair(&tables.main, &before.main), std::pair(&tables.risk, &before.risk),
              std::pair(&tables.risk_by_behaviour, &before.risk_by_behaviour),
              std::pair(&tables.patrol, &before.patrol)}) {
          // By their bytes: an undo that left -0 for +0 is a change.
          if (!applied && std::memcmp(now->values().data(), then->values().data(),
                                      now->values().size() * sizeof(double)) != 0) {
            __builtin_trap();
          }
          for (double v : now->values()) {
            if (!std::isfinite(v)) __builtin_trap();
          }
        }
      }
      return 0;
    }
    case FuzzTopic::kStats: {
      proto::Stats stats;
      DecodeStats(payload, kFuzzRunId, &stats, &reason);
      return 0;
    }
  }
  return 0;
}
