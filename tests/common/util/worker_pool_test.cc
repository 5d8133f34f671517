#include "common/util/worker_pool.h"

#include <atomic>
#include <thread>
#include <vector>

#include "gtest/gtest.h"

namespace mndq {
namespace {

TEST(WorkerPoolTest, OneWorkerRunsOnTheCaller) {
  WorkerPool pool(1);
  EXPECT_EQ(pool.size(), 1);
  std::thread::id ran;
  int index = -1;
  pool.Run([&](int i) {
    ran = std::this_thread::get_id();
    index = i;
  });
  EXPECT_EQ(ran, std::this_thread::get_id());
  EXPECT_EQ(index, 0);
}

TEST(WorkerPoolTest, EveryIndexOncePerRunAndItsWritesAreVisible) {
  for (int workers : {2, 3, 5}) {
    WorkerPool pool(workers);
    ASSERT_EQ(pool.size(), workers);
    // Plain (non-atomic) slots: the pool's hand-over must order them (TSan checks it).
    std::vector<int> calls(workers, 0);
    for (int round = 0; round < 2000; ++round) {
      pool.Run([&](int i) { ++calls[i]; });
    }
    for (int i = 0; i < workers; ++i) EXPECT_EQ(calls[i], 2000) << "worker " << i;
  }
}

TEST(WorkerPoolTest, WorkersRunAtOnce) {
  // Each worker waits until all have started: returns only if they run concurrently.
  WorkerPool pool(3);
  std::atomic<int> started{0};
  pool.Run([&](int) {
    started.fetch_add(1);
    while (started.load() < 3) std::this_thread::yield();
  });
  EXPECT_EQ(started.load(), 3);
}

TEST(WorkerPoolTest, DestroyedIdleAndRightAfterWork) {
  { WorkerPool idle(4); }
  WorkerPool pool(2);
  int sum = 0;
  pool.Run([&](int i) {
    if (i == 1) sum += 1;
  });
  EXPECT_EQ(sum, 1);
}

}  // namespace
}  // namespace mndq
