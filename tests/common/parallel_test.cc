// ParallelFor: every index runs exactly once whatever the number of threads,
// no more threads than asked are used, one thread runs the jobs in order on
// the calling thread, and an exception from a job reaches the caller;
// RunOnThreads, the pool beneath it and the scheduler, runs every worker at
// once, worker 0 on the calling thread.
#include <gtest/gtest.h>

#include <algorithm>
#include <atomic>
#include <chrono>
#include <mutex>
#include <set>
#include <stdexcept>
#include <thread>
#include <vector>

#include "common/parallel.h"

namespace fassmc {
namespace {

TEST(ParallelTest, DefaultThreadsIsAtLeastOne) { EXPECT_GE(DefaultThreads(), 1); }

TEST(ParallelTest, EveryIndexRunsExactlyOnce) {
  for (int threads : {0, 1, 2, 4, 16}) {
    for (int n : {0, 1, 3, 1000}) {
      std::vector<std::atomic<int>> runs(n);
      ParallelFor(n, threads, [&](int i) { ++runs[i]; });
      for (int i = 0; i < n; ++i) ASSERT_EQ(runs[i].load(), 1) << "index " << i << ", n " << n << ", threads " << threads;
    }
  }
}

TEST(ParallelTest, NoMoreThreadsThanAskedFor) {
  std::mutex m;
  std::set<std::thread::id> ids;
  ParallelFor(200, 3, [&](int) {
    std::this_thread::yield();
    const std::lock_guard<std::mutex> lock(m);
    ids.insert(std::this_thread::get_id());
  });
  EXPECT_GE(ids.size(), 1u);
  EXPECT_LE(ids.size(), 3u);
}

TEST(ParallelTest, OneThreadRunsInOrderOnTheCallingThread) {
  std::vector<int> order;
  std::vector<std::thread::id> ids;
  ParallelFor(50, 1, [&](int i) {
    order.push_back(i);
    ids.push_back(std::this_thread::get_id());
  });
  ASSERT_EQ(order.size(), 50u);
  for (int i = 0; i < 50; ++i) {
    EXPECT_EQ(order[i], i);
    EXPECT_EQ(ids[i], std::this_thread::get_id());
  }
}

TEST(ParallelTest, AnExceptionFromAJobReachesTheCaller) {
  for (int threads : {1, 4}) {
    std::atomic<int> ran{0};
    try {
      ParallelFor(100, threads, [&](int i) {
        ++ran;
        if (i == 37) throw std::runtime_error("job 37 failed");
      });
      ADD_FAILURE() << "no exception with " << threads << " threads";
    } catch (const std::runtime_error& e) {
      EXPECT_STREQ(e.what(), "job 37 failed");
    }
    EXPECT_GE(ran.load(), 1);
    if (threads == 1) {
      EXPECT_EQ(ran.load(), 38) << "in order, nothing after the failure";
    }
  }
  // Without a throw nothing is thrown (the check above can fail).
  EXPECT_NO_THROW(ParallelFor(100, 4, [](int) {}));
}

}  // namespace
}  // namespace fassmc

namespace fassmc {
namespace {

// RunOnThreads: every worker runs once, worker 0 on the calling thread and
// each other on a thread of its own, all at once.
TEST(RunOnThreadsTest, EveryWorkerRunsOnceEachOnItsOwnThread) {
  for (int workers : {1, 2, 5}) {
    std::mutex m;
    std::vector<int> runs(workers, 0);
    std::set<std::thread::id> ids;
    std::thread::id of_zero;
    std::atomic<int> arrived{0};
    RunOnThreads(workers, [&](int w) {
      // Each waits for all: only workers that run at once get past this.
      ++arrived;
      while (arrived.load() < workers) std::this_thread::yield();
      const std::lock_guard<std::mutex> lock(m);
      ++runs[w];
      ids.insert(std::this_thread::get_id());
      if (w == 0) of_zero = std::this_thread::get_id();
    });
    for (int w = 0; w < workers; ++w) EXPECT_EQ(runs[w], 1) << "worker " << w << " of " << workers;
    EXPECT_EQ(ids.size(), static_cast<size_t>(workers));
    EXPECT_EQ(of_zero, std::this_thread::get_id());
  }
}

TEST(RunOnThreadsTest, AnExceptionComesOutAfterEveryWorkerHasReturned) {
  std::atomic<int> returned{0};
  try {
    RunOnThreads(3, [&](int w) {
      if (w == 1) throw std::runtime_error("worker 1 failed");
      std::this_thread::sleep_for(std::chrono::milliseconds(20));
      ++returned;
    });
    ADD_FAILURE() << "no exception";
  } catch (const std::runtime_error& e) {
    EXPECT_STREQ(e.what(), "worker 1 failed");
  }
  EXPECT_EQ(returned.load(), 2) << "the others finished before the rethrow";
}

TEST(RunOnThreadsTest, ThreadsForCountsTheJobs) {
  EXPECT_EQ(ThreadsFor(4, 10), 4);
  EXPECT_EQ(ThreadsFor(4, 2), 2);
  EXPECT_EQ(ThreadsFor(4, 0), 1);
  EXPECT_EQ(ThreadsFor(0, 1000), std::min(1000, DefaultThreads()));
  EXPECT_EQ(ThreadsFor(-1, 1), 1);
}

}  // namespace
}  // namespace fassmc
