#include "common/model.h"

#include <bit>

namespace mndq {

Model::Model(const TableLayout& layout) : layout_(layout) {
  const size_t keys = static_cast<size_t>(layout.NumStates()) * layout.num_risk_states;
  outcomes_.resize(keys * layout.num_actions);
  actions_seen_.assign(keys, 0);
  layer_.assign(keys, 0);
}

void Model::Insert(const Transition& t) {
  const int key = layout_.State(t.cell, t.mask) * layout_.num_risk_states + t.risk;
  if (actions_seen_[key] == 0) observed_.push_back(key);
  actions_seen_[key] |= uint8_t(1u << t.action);
  layer_[key] = static_cast<int8_t>(t.layer);
  outcomes_[Slot(key, t.action)] = {t.events, t.next_cell, t.next_mask, t.next_risk};
}

int Model::RandomObservedAction(int key, Rng& rng) const {
  uint32_t bits = actions_seen_[key];
  int pick = static_cast<int>(rng.UniformInt(std::popcount(bits)));
  while (pick-- > 0) bits &= bits - 1;  // drop the lowest set bit
  return std::countr_zero(bits);
}

}  // namespace mndq
