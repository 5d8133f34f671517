// The states whose main-table rows changed since the tables last went out (the rows a table
// delta may need, common/wire/table_delta.h): DynaLearner::Update marks the state it writes,
// so that a broadcast compares those rows only, not the whole table (34 MB on a 256x256 map,
// 20 times a second). MarkShared's marks are relaxed atomic byte stores, so that the learner's
// worker threads may mark at once (dyna_learner.h).
#ifndef MNDQ_COMMON_AGENT_DIRTY_STATES_H_
#define MNDQ_COMMON_AGENT_DIRTY_STATES_H_

#include <algorithm>
#include <atomic>
#include <cstdint>
#include <cstring>
#include <vector>

namespace mndq {

class DirtyStates {
 public:
  explicit DirtyStates(int states) : marks_(static_cast<size_t>(states), 0) {}

  void Mark(int state) { marks_[static_cast<size_t>(state)] = 1; }
  // Mark while other threads mark too (the learner's workers).
  void MarkShared(int state) {
    uint8_t& m = marks_[static_cast<size_t>(state)];
    if (std::atomic_ref<uint8_t>(m).load(std::memory_order_relaxed) == 0) {
      std::atomic_ref<uint8_t>(m).store(1, std::memory_order_relaxed);
    }
  }
  // Anything may have changed (the tables were replaced whole): every state is a candidate.
  void MarkAll() { all_ = true; }
  bool all() const { return all_; }
  bool marked(int state) const { return all_ || marks_[static_cast<size_t>(state)] != 0; }
  void Clear() {
    std::fill(marks_.begin(), marks_.end(), 0);
    all_ = false;
  }
  // fn(state) for every marked state in ascending order (every state after MarkAll); the marks
  // are cleared. Not while the learner's workers run.
  template <typename Fn>
  void Drain(Fn fn) {
    const size_t n = marks_.size();
    for (size_t s = 0; s < n; ++s) {
      // Eight marks at a time: on big maps most states are clean.
      if (!all_ && s % 8 == 0 && s + 8 <= n) {
        uint64_t word;
        std::memcpy(&word, &marks_[s], sizeof word);
        if (word == 0) {
          s += 7;
          continue;
        }
      }
      if (all_ || marks_[s] != 0) fn(static_cast<int>(s));
    }
    Clear();
  }

 private:
  std::vector<uint8_t> marks_;
  bool all_ = false;
};

}  // namespace mndq

#endif  // MNDQ_COMMON_AGENT_DIRTY_STATES_H_
