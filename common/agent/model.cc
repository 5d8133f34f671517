#include "common/agent/model.h"

#include <bit>

#include "glog/logging.h"

namespace mndq {

Model::Model(const TableLayout& layout) : layout_(layout) {
  CHECK_LE(layout.num_actions, kNumActions);
  CHECK_LE(layout.num_cells, 1 << 16);        // Outcome::next_cell
  CHECK_LE(layout.num_risk_states, 1 << 16);  // Outcome::next_risk
  CHECK_LE(int64_t{layout.NumStates()} * layout.num_risk_states, kMaxTableValues);  // MakeLayout
  index_.assign(static_cast<size_t>(layout.NumStates()) * layout.num_risk_states, -1);
}

void Model::Insert(const Transition& t) {
  const int32_t key = layout_.State(t.cell, t.mask) * layout_.num_risk_states + t.risk;
  int32_t& i = index_[key];
  if (i < 0) {
    i = static_cast<int32_t>(entries_.size());
    entries_.emplace_back();
    entries_.back().key = key;
  }
  Entry& e = entries_[i];
  e.actions_seen |= uint8_t(1u << t.action);
  e.layer = static_cast<int8_t>(t.layer);
  e.outcomes[t.action] = {.events = t.events,
                          .next_cell = static_cast<uint16_t>(t.next_cell),
                          .next_risk = static_cast<uint16_t>(t.next_risk),
                          .next_mask = t.next_mask};
}

bool Model::Restore(std::vector<Entry> entries) {
  std::vector<int32_t> index(index_.size(), -1);
  for (size_t i = 0; i < entries.size(); ++i) {
    const Entry& e = entries[i];
    if (e.key < 0 || static_cast<size_t>(e.key) >= index.size() || index[e.key] >= 0 ||
        e.actions_seen == 0 || e.actions_seen >> layout_.num_actions != 0 || e.layer < 0 ||
        e.layer >= layout_.NumTables()) {
      return false;
    }
    index[e.key] = static_cast<int32_t>(i);
  }
  index_ = std::move(index);
  entries_ = std::move(entries);
  return true;
}

int Model::Entry::RandomObservedAction(Rng& rng) const {
  uint32_t bits = actions_seen;
  int pick = static_cast<int>(rng.UniformInt(std::popcount(bits)));
  while (pick-- > 0) bits &= bits - 1;  // drop the lowest set bit
  return std::countr_zero(bits);
}

}  // namespace mndq
