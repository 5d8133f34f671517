// The receiving side of tables as deltas (table_delta.h): deltas that came before the tables
// they apply to (a keyframe still on its way, or the delta before them), kept by (epoch, base
// version) until the tables of their base are held, then applied in turn. The tables are
// never a mix of versions: a delta goes only onto exactly its base. The actors follow the
// learner's tables with it, and so does a standby learner (learner/standby.cc).
#ifndef MNDQ_COMMON_WIRE_DELTA_CHAIN_H_
#define MNDQ_COMMON_WIRE_DELTA_CHAIN_H_

#include <cstddef>
#include <cstdint>
#include <map>
#include <utility>

#include "absl/functional/function_ref.h"
#include "common/agent/agent_tables.h"
#include "common/wire/wire.h"
#include "mndq.pb.h"

namespace mndq {

class DeltaChain {
 public:
  // At most this many wait (each at most the tables' size); the oldest go first.
  static constexpr size_t kMaxKept = 32;

  // Keeps a delta that DecodeDelta accepted, from version `base` to info.version of
  // info.epoch.
  void Keep(proto::TableDelta delta, const SnapshotInfo& info, uint64_t base);
  // `tables` hold `version` of `epoch`: applies each kept delta that follows them, in turn,
  // calling `took` with its metadata after each, and drops the kept deltas of older tables
  // (of no use now). Returns how many it applied. A delta that ApplyDelta refuses is dropped,
  // counted in refused(), and the tables stay at the version before it.
  size_t Advance(uint64_t epoch, uint64_t version, AgentTables* tables,
                 absl::FunctionRef<void(const SnapshotInfo&)> took);
  // Drops every kept delta, counting them unused (the tables they would follow are gone).
  void Clear();

  size_t size() const { return kept_.size(); }
  // Deltas never applied: dropped past kMaxKept, or passed by the tables held (one before
  // them was missed).
  uint64_t unused() const { return unused_; }
  // Deltas whose values were not finite on the tables held (ApplyDelta).
  uint64_t refused() const { return refused_; }

 private:
  struct Kept {
    proto::TableDelta delta;
    SnapshotInfo info;
  };
  std::map<std::pair<uint64_t, uint64_t>, Kept> kept_;
  uint64_t unused_ = 0;
  uint64_t refused_ = 0;
};

}  // namespace mndq

#endif  // MNDQ_COMMON_WIRE_DELTA_CHAIN_H_
