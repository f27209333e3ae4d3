// ParallelFor: every index runs exactly once whatever the number of threads,
// no more threads than asked are used, one thread runs the jobs in order on
// the calling thread, and an exception from a job reaches the caller.
#include <gtest/gtest.h>

#include <atomic>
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
