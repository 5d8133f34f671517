#include "common/wire/delta_chain.h"

#include "common/wire/table_delta.h"

namespace mndq {

void DeltaChain::Keep(proto::TableDelta delta, const SnapshotInfo& info, uint64_t base) {
  kept_[{info.epoch, base}] = {.delta = std::move(delta), .info = info};
  if (kept_.size() > kMaxKept) {
    kept_.erase(kept_.begin());
    ++unused_;
  }
}

size_t DeltaChain::Advance(uint64_t epoch, uint64_t version, AgentTables* tables,
                           absl::FunctionRef<void(const SnapshotInfo&)> took) {
  size_t applied = 0;
  for (auto next = kept_.find({epoch, version}); next != kept_.end();
       next = kept_.find({epoch, version})) {
    if (!ApplyDelta(next->second.delta, tables)) {
      // Steps that do not fit the tables held: they stay as they are, for the next keyframe.
      kept_.erase(next);
      ++refused_;
      break;
    }
    version = next->second.info.version;
    took(next->second.info);
    kept_.erase(next);
    ++applied;
  }
  while (!kept_.empty() && kept_.begin()->first < std::pair(epoch, version)) {
    kept_.erase(kept_.begin());
    ++unused_;
  }
  return applied;
}

void DeltaChain::Clear() {
  unused_ += kept_.size();
  kept_.clear();
}

}  // namespace mndq
