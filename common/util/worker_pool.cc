#include "common/util/worker_pool.h"

#include <chrono>
#include <cstdio>
#include <cstdlib>

namespace mndq {
namespace {

// How long a thread spins for its hand-over before it sleeps on a futex: longer than the gap
// between two batches of a busy learner (so that back-to-back Runs never sleep), short enough
// that an idle pool costs nothing for long.
constexpr std::chrono::microseconds kSpin(50);

void CpuRelax() {
#if defined(__x86_64__) || defined(__i386__)
  __builtin_ia32_pause();
#endif
}

// Spins until done() or kSpin has passed; returns done().
template <typename Done>
bool SpinUntil(Done done) {
  const auto deadline = std::chrono::steady_clock::now() + kSpin;
  for (int i = 1;; ++i) {
    if (done()) return true;
    if (i % 64 == 0 && std::chrono::steady_clock::now() >= deadline) return done();
    CpuRelax();
  }
}

}  // namespace

WorkerPool::WorkerPool(int workers) {
  if (workers < 1 || workers > kMaxWorkers) {
    std::fprintf(stderr, "WorkerPool of %d workers: must be in [1, %d]\n", workers, kMaxWorkers);
    std::abort();
  }
  for (int i = 1; i < workers; ++i) threads_.emplace_back([this, i] { Work(i); });
}

WorkerPool::~WorkerPool() {
  stop_.store(true, std::memory_order_relaxed);
  generation_.fetch_add(1, std::memory_order_seq_cst);
  generation_.notify_all();
  for (std::thread& t : threads_) t.join();
}

// The sleeps are Dekker-style: a thread announces that it sleeps (sleeping_ or
// caller_sleeping_) before its futex compares the value it waits on, and the other side changes
// that value before it reads the announcement, all sequentially consistent: either the sleeper
// sees the new value or the other side sees the sleeper and wakes it. No futex call while both
// spin.
void WorkerPool::Run(absl::FunctionRef<void(int)> fn) {
  if (threads_.empty()) return fn(0);
  fn_ = &fn;
  busy_.store(static_cast<int>(threads_.size()), std::memory_order_relaxed);
  generation_.fetch_add(1, std::memory_order_seq_cst);
  if (sleeping_.load(std::memory_order_seq_cst) > 0) generation_.notify_all();
  fn(0);
  if (!SpinUntil([this] { return busy_.load(std::memory_order_acquire) == 0; })) {
    caller_sleeping_.store(true, std::memory_order_seq_cst);
    for (int busy = busy_.load(std::memory_order_seq_cst); busy != 0;
         busy = busy_.load(std::memory_order_seq_cst)) {
      busy_.wait(busy, std::memory_order_seq_cst);
    }
    caller_sleeping_.store(false, std::memory_order_relaxed);
  }
  fn_ = nullptr;
}

void WorkerPool::Work(int index) {
  uint32_t seen = 0;
  for (;;) {
    if (!SpinUntil([&] { return generation_.load(std::memory_order_acquire) != seen; })) {
      sleeping_.fetch_add(1, std::memory_order_seq_cst);
      generation_.wait(seen, std::memory_order_seq_cst);
      sleeping_.fetch_sub(1, std::memory_order_relaxed);
    }
    seen = generation_.load(std::memory_order_acquire);
    if (stop_.load(std::memory_order_relaxed)) return;
    (*fn_)(index);
    if (busy_.fetch_sub(1, std::memory_order_seq_cst) == 1 &&
        caller_sleeping_.load(std::memory_order_seq_cst)) {
      busy_.notify_one();
    }
  }
}

}  // namespace mndq
