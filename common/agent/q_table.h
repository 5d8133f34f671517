// Dense action-value tables. One QTable holds `tables` tables over the same states, laid out
// [state][table][action] so that updating all k layered tables at one state (Algorithm 2,
// lines 8–10) touches one contiguous block.
//
// How values are read and written: plainly (PlainAccess, every caller but one), or as relaxed
// atomics (SharedAccess, std::atomic_ref: a plain move on x86-64 but no data race) while the
// learner's worker threads update and read the same rows at once (--learner_threads,
// dyna_learner.h). Two updates of one value at once may lose one of them (as in Hogwild! SGD);
// nothing else can happen.
#ifndef MNDQ_COMMON_AGENT_Q_TABLE_H_
#define MNDQ_COMMON_AGENT_Q_TABLE_H_

#include <atomic>
#include <bit>
#include <cstdint>
#include <vector>

#include "common/util/memory.h"
#include "common/util/random.h"

namespace mndq {

struct PlainAccess {
  static constexpr bool kShared = false;
  static double Load(const double& v) { return v; }
  static void Store(double& v, double x) { v = x; }
};

struct SharedAccess {
  static constexpr bool kShared = true;
  static double Load(const double& v) {
    return std::atomic_ref<double>(const_cast<double&>(v)).load(std::memory_order_relaxed);
  }
  static void Store(double& v, double x) {
    std::atomic_ref<double>(v).store(x, std::memory_order_relaxed);
  }
};

class QTable {
 public:
  QTable() = default;
  QTable(int states, int tables, int actions)
      : states_(states),
        tables_(tables),
        actions_(actions),
        values_(HugePageZeros(static_cast<size_t>(states) * tables * actions)) {}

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

  template <typename Access = PlainAccess>
  static double MaxOf(const double* row, int n) {
    if (n == 5) {
      // The usual row (kNumActions), as a tree: two maxima in parallel, not a chain of four.
      const double a = Access::Load(row[0]), b = Access::Load(row[1]), c = Access::Load(row[2]),
                   d = Access::Load(row[3]), e = Access::Load(row[4]);
      // As the scan: the first of equal maxima. (Not as the scan with a NaN at row[2]: a NaN
      // never reaches a table, which the wire and checkpoints refuse; a NaN check here cost a
      // third of the real step.)
      const double ab = b > a ? b : a, cd = d > c ? d : c;
      const double abcd = cd > ab ? cd : ab;
      return e > abcd ? e : abcd;
    }
    double best = Access::Load(row[0]);
    for (int a = 1; a < n; ++a) {
      const double v = Access::Load(row[a]);
      best = v > best ? v : best;
    }
    return best;
  }
  // Ties broken uniformly at random (DESIGN.md §3); draws only when there is a tie. A shared
  // row is read once (another thread's update cannot make it two rows here).
  template <typename Access = PlainAccess>
  static int ArgMaxOf(const double* row, int n, Rng& rng) {
    if constexpr (Access::kShared) {
      double copy[kMaxRow];
      for (int a = 0; a < n; ++a) copy[a] = Access::Load(row[a]);
      return ArgMaxOf<PlainAccess>(copy, n, rng);
    }
    // Branch-free: the maximum, then the mask of the actions that reach it (the comparisons of
    // a scan mispredict on learned values).
    const double best = MaxOf(row, n);
    uint32_t ties = 0;
    for (int a = 0; a < n; ++a) ties |= uint32_t{row[a] == best} << a;
    ties |= uint32_t{ties == 0};  // a NaN in the row: action 0, never past the row
    if ((ties & (ties - 1)) != 0) {
      int count = 0;
      for (uint32_t t = ties; t != 0; t &= t - 1) ++count;
      for (int pick = static_cast<int>(rng.UniformInt(count)); pick > 0; --pick) ties &= ties - 1;
    }
    return std::countr_zero(ties);
  }

 private:
  int states_ = 0;
  int tables_ = 0;
  int actions_ = 0;
  std::vector<double> values_;
};

}  // namespace mndq

#endif  // MNDQ_COMMON_AGENT_Q_TABLE_H_
