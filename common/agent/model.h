// The Dyna model (§3.2, Algorithm 2 line 12; DESIGN.md §5): for every observed
// (S, S_e, A) the last observed outcome (events, S', S'_e), and for every observed (S, S_e)
// the layer that was active there.
//
// Layout: one compact entry per observed (S, S_e), holding all its actions' outcomes, so a
// planning step reads one entry (about one cache line); a dense index from (S, S_e) to its
// entry serves the inserts. No allocation per insert once an (S, S_e) has been seen.
#ifndef MNDQ_COMMON_AGENT_MODEL_H_
#define MNDQ_COMMON_AGENT_MODEL_H_

#include <cstdint>
#include <vector>

#include "common/agent/agent_tables.h"
#include "common/agent/transition.h"
#include "common/env/events.h"
#include "common/util/random.h"

namespace mndq {

class Model {
 public:
  struct Outcome {
    StepEvents events;
    uint16_t next_cell = 0;  // kMaxMapCells is 2^16
    uint16_t next_risk = 0;
    uint32_t next_mask = 0;
  };
  struct Entry {
    int32_t key = 0;           // state · num_risk_states + S_e
    uint8_t actions_seen = 0;  // bit a: action a observed
    int8_t layer = 0;          // the layer active when last observed
    Outcome outcomes[kNumActions];

    // Null when the action was never observed here.
    const Outcome* Find(int action) const {
      return (actions_seen >> action & 1u) ? &outcomes[action] : nullptr;
    }
    // A uniformly random action observed here (there is at least one).
    int RandomObservedAction(Rng& rng) const;
  };

  explicit Model(const TableLayout& layout);

  void Insert(const Transition& t);
  bool empty() const { return entries_.empty(); }
  size_t observed_states() const { return entries_.size(); }

  // A previously observed (S, S_e), uniformly.
  const Entry& Sample(Rng& rng) const { return entries_[SampleIndex(rng)]; }
  size_t SampleIndex(Rng& rng) const { return rng.UniformInt(entries_.size()); }
  // The entry of (state, S_e), or null when never observed.
  const Entry* Find(int state, int risk) const {
    const int32_t i = index_[static_cast<size_t>(state) * layout_.num_risk_states + risk];
    return i < 0 ? nullptr : &entries_[i];
  }
  // All entries, in insertion order (checkpoints), and putting them back.
  const std::vector<Entry>& entries() const { return entries_; }
  // False (the model unchanged) when an entry does not fit the layout.
  bool Restore(std::vector<Entry> entries);

  int KeyState(int key) const { return key / layout_.num_risk_states; }
  int KeyRisk(int key) const { return key % layout_.num_risk_states; }

  // Ownership of states among the learner's `workers` threads (DynaLearner::LearnBatch): each
  // worker owns one contiguous range of states, so that its writes and most of its reads (a
  // step's next state is a neighbour) stay in rows of its own, and the ranges hold about as
  // many entries each (drawn again when the model has grown by a quarter).
  // IndexOwners brings the ranges and the per-owner lists up to date with the entries (new
  // entries since the last call; all of them when drawn again, after a Restore, or for another
  // number of workers). Not while workers sample.
  void IndexOwners(int workers);
  // After IndexOwners: the worker that owns `state`, and the entries whose state it owns, as
  // indices into entries().
  int Owner(int state) const {
    int w = 0;
    while (state >= owner_bounds_[w + 1]) ++w;
    return w;
  }
  const std::vector<int32_t>& Owned(int worker) const { return owned_[worker]; }

 private:
  TableLayout layout_;
  std::vector<int32_t> index_;  // (state, S_e) → entry, −1 when not observed
  std::vector<Entry> entries_;
  // IndexOwners: worker w owns the states [owner_bounds_[w], owner_bounds_[w + 1]).
  std::vector<int> owner_bounds_;
  std::vector<std::vector<int32_t>> owned_;  // per worker, its entries
  size_t owned_entries_ = 0;                 // entries_[0, owned_entries_) are in owned_
  size_t drawn_entries_ = 0;                 // the entries when the ranges were drawn
};

}  // namespace mndq

#endif  // MNDQ_COMMON_AGENT_MODEL_H_
