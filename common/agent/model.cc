#include "common/agent/model.h"

#include <algorithm>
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
  owned_.clear();
  owned_entries_ = 0;
  return true;
}

void Model::IndexOwners(int workers) {
  const bool drawn =
      static_cast<int>(owned_.size()) == workers && owned_entries_ <= entries_.size();
  if (!drawn || entries_.size() >= drawn_entries_ + drawn_entries_ / 4 + 64) {
    // Ranges of about entries / workers entries each, from a histogram over at most 4096
    // blocks of states (a flat layout has millions of states).
    const int states = layout_.NumStates();
    const int blocks = std::min(states, 4096);
    const int64_t block = (int64_t{states} + blocks - 1) / blocks;
    std::vector<int64_t> count(blocks, 0);
    for (const Entry& e : entries_) ++count[KeyState(e.key) / block];
    owner_bounds_.assign(workers + 1, states);
    owner_bounds_[0] = 0;
    int64_t seen = 0;
    int w = 1;
    for (int b = 0; b < blocks && w < workers; ++b) {
      seen += count[b];
      // With no entries yet: equal ranges of states.
      const bool past = entries_.empty()
                            ? int64_t{b + 1} * workers >= int64_t{blocks} * w
                            : seen * workers >= static_cast<int64_t>(entries_.size()) * w;
      if (past) owner_bounds_[w++] = static_cast<int>(std::min<int64_t>((b + 1) * block, states));
    }
    owned_.assign(workers, {});
    owned_entries_ = 0;
    drawn_entries_ = entries_.size();
  }
  for (; owned_entries_ < entries_.size(); ++owned_entries_) {
    const int state = KeyState(entries_[owned_entries_].key);
    owned_[Owner(state)].push_back(static_cast<int32_t>(owned_entries_));
  }
}

int Model::Entry::RandomObservedAction(Rng& rng) const {
  // std::popcount of the 5 bits, looked up: without -mpopcnt it is a library call.
  static constexpr uint8_t kCount[32] = {0, 1, 1, 2, 1, 2, 2, 3, 1, 2, 2, 3, 2, 3, 3, 4,
                                         1, 2, 2, 3, 2, 3, 3, 4, 2, 3, 3, 4, 3, 4, 4, 5};
  static_assert(kNumActions <= 5);
  uint32_t bits = actions_seen;
  int pick = static_cast<int>(rng.UniformInt(kCount[bits & 31]));
  while (pick-- > 0) bits &= bits - 1;  // drop the lowest set bit
  return std::countr_zero(bits);
}

}  // namespace mndq
