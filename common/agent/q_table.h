// Dense action-value tables. One QTable holds `tables` tables over the same states, laid out
// [state][table][action] so that updating all k layered tables at one state (Algorithm 2,
// lines 8–10) touches one contiguous block.
//
// Values are read and written through Load and Store: relaxed atomics (std::atomic_ref), a
// plain move on x86-64, so that the learner's worker threads (--learner_threads,
// dyna_learner.h) may update and read the same rows at once without a data race. Two updates
// of one value at once may lose one of them (as in Hogwild! SGD); nothing else can happen.
#ifndef MNDQ_COMMON_AGENT_Q_TABLE_H_
#define MNDQ_COMMON_AGENT_Q_TABLE_H_

#include <atomic>
#include <vector>

#include "common/util/random.h"

namespace mndq {

class QTable {
 public:
  QTable() = default;
  QTable(int states, int tables, int actions)
      : states_(states),
        tables_(tables),
        actions_(actions),
        values_(static_cast<size_t>(states) * tables * actions, 0.0) {}

  int states() const { return states_; }
  int tables() const { return tables_; }
  int actions() const { return actions_; }
  std::vector<double>& values() { return values_; }
  const std::vector<double>& values() const { return values_; }

  double* Row(int state, int table) {
    return &values_[(static_cast<size_t>(state) * tables_ + table) * actions_];
  }
  const double* Row(int state, int table) const {
    return &values_[(static_cast<size_t>(state) * tables_ + table) * actions_];
  }
  double Max(int state, int table) const { return MaxOf(Row(state, table), actions_); }
  int ArgMax(int state, int table, Rng& rng) const {
    return ArgMaxOf(Row(state, table), actions_, rng);
  }

  static constexpr int kMaxRow = 8;  // actions per row at most (kNumActions is 5)

  static double Load(const double& v) {
    return std::atomic_ref<double>(const_cast<double&>(v)).load(std::memory_order_relaxed);
  }
  static void Store(double& v, double x) {
    std::atomic_ref<double>(v).store(x, std::memory_order_relaxed);
  }

  static double MaxOf(const double* row, int n) {
    double best = Load(row[0]);
    for (int a = 1; a < n; ++a) {
      const double v = Load(row[a]);
      best = v > best ? v : best;
    }
    return best;
  }
  // Ties broken uniformly at random (DESIGN.md §3); draws only when there is a tie. Reads
  // each value once (a row another thread updates stays one row here).
  static int ArgMaxOf(const double* shared_row, int n, Rng& rng) {
    double row[kMaxRow];
    for (int a = 0; a < n; ++a) row[a] = Load(shared_row[a]);
    int best = 0, ties = 1;
    for (int a = 1; a < n; ++a) {
      if (row[a] > row[best]) {
        best = a;
        ties = 1;
      } else if (row[a] == row[best]) {
        ++ties;
      }
    }
    if (ties == 1) return best;
    int pick = static_cast<int>(rng.UniformInt(ties));
    for (int a = 0; a < n; ++a) {
      if (row[a] == row[best] && pick-- == 0) return a;
    }
    return best;
  }

 private:
  int states_ = 0;
  int tables_ = 0;
  int actions_ = 0;
  std::vector<double> values_;
};

}  // namespace mndq

#endif  // MNDQ_COMMON_AGENT_Q_TABLE_H_
