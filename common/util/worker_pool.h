// A fixed set of threads that run one function on every worker index and wait for all of
// them: the learner's --learner_threads (common/agent/dyna_learner.h, LearnBatch). The caller
// is worker 0, so a pool of one has no thread and Run is a plain call.
//
// Run hands work over through one atomic generation counter that the workers wait on, and the
// caller waits on the count of workers still busy, no lock taken. Each wait spins first (50 us)
// and only then sleeps on a futex, and a futex is woken only when someone sleeps on it: a
// sleeping hand-over cost 10-30 us on this 2-core VM, a spinning one 0.15-0.9 us (mndq_bench
// BM_WorkerPoolHandOver; docs/performance.md "Learner threads").
#ifndef MNDQ_COMMON_UTIL_WORKER_POOL_H_
#define MNDQ_COMMON_UTIL_WORKER_POOL_H_

#include <atomic>
#include <cstdint>
#include <thread>
#include <vector>

#include "absl/functional/function_ref.h"

namespace mndq {

class WorkerPool {
 public:
  static constexpr int kMaxWorkers = 256;  // --learner_threads at most

  // 1 <= workers <= kMaxWorkers (else it aborts): workers - 1 threads are started.
  explicit WorkerPool(int workers);
  ~WorkerPool();
  WorkerPool(const WorkerPool&) = delete;
  WorkerPool& operator=(const WorkerPool&) = delete;

  int size() const { return static_cast<int>(threads_.size()) + 1; }
  // fn(i) for every i in [0, size()), fn(0) on the calling thread; returns when all returned.
  // What the calls wrote is visible to the caller afterwards. Not reentrant.
  void Run(absl::FunctionRef<void(int)> fn);

 private:
  void Work(int index);

  std::vector<std::thread> threads_;
  // What the workers spin on and read, on a cache line of its own...
  alignas(64) std::atomic<uint32_t> generation_{0};
  std::atomic<bool> stop_{false};
  std::atomic<int> sleeping_{0};                      // workers asleep on generation_
  const absl::FunctionRef<void(int)>* fn_ = nullptr;  // set before generation_ moves
  // ...and what each of them writes when it is done, on another.
  alignas(64) std::atomic<int> busy_{0};
  std::atomic<bool> caller_sleeping_{false};  // Run asleep on busy_
};

}  // namespace mndq

#endif  // MNDQ_COMMON_UTIL_WORKER_POOL_H_
