// The local scheduler on the one pool of threads: one thread takes the
// ready jobs in priority order (ties by index), a dependent runs only after
// its dependencies finished, every job runs once on any number of threads,
// a job that did not finish holds back its dependents, and an interrupt
// lets no new job start.
#include <gtest/gtest.h>

#include <atomic>
#include <functional>
#include <mutex>
#include <string>
#include <vector>

#include "app/jobs/scheduler.h"

namespace fassmc {
namespace {

struct Recorded {
  std::mutex m;
  std::vector<int> order;  // jobs in the order they finished
};

JobHooks Hooks(Recorded* rec, const std::function<std::string(int)>& run) {
  JobHooks h;
  h.request = [](int job) { return std::to_string(job); };
  h.run = [run](const std::string& request) { return run(std::stoi(request)); };
  h.finished = [rec](int job, const std::string& result, double, int) {
    const std::lock_guard<std::mutex> lock(rec->m);
    if (!result.empty()) rec->order.push_back(job);
  };
  return h;
}

TEST(SchedulerTest, OneThreadTakesTheReadyJobsInPriorityOrder) {
  JobGraph g{{{}, {}, {}, {0}, {}}, {2, 0, 1, 0, 1}, std::vector<bool>(5, false)};
  Recorded rec;
  Cluster cluster;
  const JobsOutcome out = cluster.Run(g, Hooks(&rec, [](int) { return "ok"; }), 1, nullptr);
  // Ready at first: 1 (0), 2 and 4 (1, ties by index), 0 (2); 3 waits for 0
  // and, ready then, comes before nothing else.
  EXPECT_EQ(rec.order, (std::vector<int>{1, 2, 4, 0, 3}));
  EXPECT_EQ(out.finished, 5);
  EXPECT_EQ(out.unfinished, 0);
  EXPECT_FALSE(out.interrupted);
}

TEST(SchedulerTest, EveryJobRunsOnceAndAfterItsDependencies) {
  const int n = 60;
  JobGraph g{std::vector<std::vector<int>>(n), std::vector<int>(n, 0), std::vector<bool>(n, false)};
  for (int i = 10; i < n; ++i) g.deps[i] = {i - 10, i % 10};
  for (int threads : {1, 3, 8}) {
    std::vector<std::atomic<int>> runs(n);
    Recorded rec;
    Cluster cluster;
    const JobsOutcome out = cluster.Run(g, Hooks(&rec, [&](int job) {
      ++runs[job];
      return std::string("ok");
    }), threads, nullptr);
    EXPECT_EQ(out.finished, n);
    for (int i = 0; i < n; ++i) EXPECT_EQ(runs[i].load(), 1) << "job " << i << ", " << threads << " threads";
    std::vector<int> at(n, -1);
    for (size_t k = 0; k < rec.order.size(); ++k) at[rec.order[k]] = static_cast<int>(k);
    for (int i = 0; i < n; ++i) {
      for (int d : g.deps[i]) EXPECT_LT(at[d], at[i]) << i << " before its dependency " << d;
    }
  }
}

TEST(SchedulerTest, AJobThatDidNotFinishHoldsBackItsDependents) {
  JobGraph g{{{}, {0}, {1}, {}}, {0, 0, 0, 0}, {false, false, false, true}};
  Recorded rec;
  Cluster cluster;
  const JobsOutcome out = cluster.Run(g, Hooks(&rec, [](int job) { return job == 0 ? "" : "ok"; }), 2, nullptr);
  EXPECT_TRUE(rec.order.empty()) << "1 and 2 never run; 3 was done before";
  EXPECT_EQ(out.finished, 0);
  EXPECT_EQ(out.unfinished, 3);
}

TEST(SchedulerTest, AnInterruptLetsNoNewJobStart) {
  const int n = 20;
  JobGraph g{std::vector<std::vector<int>>(n), std::vector<int>(n, 0), std::vector<bool>(n, false)};
  std::atomic<bool> stop{false};
  std::atomic<int> started{0};
  Recorded rec;
  Cluster cluster;
  const JobsOutcome out = cluster.Run(g, Hooks(&rec, [&](int) {
    ++started;
    stop = true;
    return std::string("ok");
  }), 1, &stop);
  EXPECT_EQ(started.load(), 1);
  EXPECT_TRUE(out.interrupted);
  EXPECT_EQ(out.finished, 1);
  EXPECT_EQ(out.unfinished, n - 1);
}

}  // namespace
}  // namespace fassmc
