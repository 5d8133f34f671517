// The Dyna model (§3.2, Algorithm 2 line 12; DESIGN.md §5): for every observed
// (S, S_e, A) the last observed outcome (events, S', S'_e), and for every observed (S, S_e)
// the layer that was active there. Dense arrays: no allocation per insert.
#ifndef MNDQ_COMMON_MODEL_H_
#define MNDQ_COMMON_MODEL_H_

#include <cstdint>
#include <vector>

#include "common/agent_tables.h"
#include "common/random.h"
#include "common/transition.h"

namespace mndq {

class Model {
 public:
  struct Outcome {
    StepEvents events;
    int32_t next_cell = 0;
    uint32_t next_mask = 0;
    int32_t next_risk = 0;
  };

  explicit Model(const TableLayout& layout);

  void Insert(const Transition& t);
  bool empty() const { return observed_.empty(); }
  size_t observed_states() const { return observed_.size(); }

  // A previously observed (S, S_e), uniformly: key = state · num_risk_states + S_e.
  int SampleKey(Rng& rng) const { return observed_[rng.UniformInt(observed_.size())]; }
  int KeyState(int key) const { return key / layout_.num_risk_states; }
  int KeyRisk(int key) const { return key % layout_.num_risk_states; }
  int Layer(int key) const { return layer_[key]; }
  // Null when (S, S_e, A) was never observed.
  const Outcome* Find(int key, int action) const {
    return (actions_seen_[key] >> action & 1u) ? &outcomes_[Slot(key, action)] : nullptr;
  }
  // A uniformly random action observed at the key (it has at least one).
  int RandomObservedAction(int key, Rng& rng) const;

 private:
  size_t Slot(int key, int action) const {
    return static_cast<size_t>(key) * layout_.num_actions + action;
  }

  TableLayout layout_;
  std::vector<Outcome> outcomes_;
  std::vector<uint8_t> actions_seen_;  // bit a: action a observed at the key
  std::vector<int8_t> layer_;
  std::vector<int32_t> observed_;      // keys with at least one action
};

}  // namespace mndq

#endif  // MNDQ_COMMON_MODEL_H_
