#include "app/jobs/scheduler.h"

#include <chrono>
#include <condition_variable>
#include <exception>
#include <mutex>

#include "common/parallel.h"
#include "common/stopwatch.h"
#include "app/jobs/scheduler_internal.h"

namespace fassmc {

ReadySet::ReadySet(const JobGraph& g) : g_(g), waiting_(g.size(), 0), dependents_(g.size()) {
  for (int i = 0; i < g.size(); ++i) {
    for (int d : g.deps[i]) {
      dependents_[d].push_back(i);
      if (!g.done[d]) ++waiting_[i];
    }
  }
  for (int i = 0; i < g.size(); ++i) {
    if (!g.done[i] && waiting_[i] == 0) ready_.insert({g.priority[i], i});
  }
}

int ReadySet::Take() {
  const int i = ready_.begin()->second;
  ready_.erase(ready_.begin());
  return i;
}

void ReadySet::Finished(int job, bool ok) {
  if (!ok) return;
  for (int k : dependents_[job]) {
    if (!g_.done[k] && --waiting_[k] == 0) ready_.insert({g_.priority[k], k});
  }
}

int JobsToRun(const JobGraph& g) {
  int n = 0;
  for (int i = 0; i < g.size(); ++i) n += g.done[i] ? 0 : 1;
  return n;
}

int Cluster::Workers(int threads) const { return threads > 0 ? threads : DefaultThreads(); }

// The local workers: ThreadsFor(threads, jobs) threads of the one pool
// (common/parallel.h), each taking the ready job of highest priority.
JobsOutcome Cluster::Run(const JobGraph& g, const JobHooks& hooks, int threads, const std::atomic<bool>* interrupt) {
  std::mutex mu;
  std::condition_variable cv;
  ReadySet ready(g);
  JobsOutcome out;
  int running = 0;
  std::exception_ptr error;
  auto stopped = [&] { return (interrupt && interrupt->load()) || error; };
  // One job, taken under the lock and run without it; its result recorded under it again.
  auto run_one = [&](std::unique_lock<std::mutex>& lock) {
    const int job = ready.Take();
    const std::string request = hooks.request(job);
    ++running;
    lock.unlock();
    const Stopwatch watch;
    std::string result;
    std::exception_ptr failed;
    try {
      result = hooks.run(request);
    } catch (...) {
      failed = std::current_exception();
    }
    const double seconds = watch.Seconds();
    lock.lock();
    --running;
    if (failed) {
      if (!error) error = failed;
    } else {
      ready.Finished(job, !result.empty());
      if (!result.empty()) ++out.finished;
      hooks.finished(job, result, seconds, 0);
    }
    cv.notify_all();
  };
  auto work = [&](int /*worker*/) {
    std::unique_lock<std::mutex> lock(mu);
    while (!stopped()) {
      if (!ready.Empty()) {
        run_one(lock);
        continue;
      }
      if (running == 0) break;  // nothing runs, so nothing can become ready
      cv.wait_for(lock, std::chrono::milliseconds(100));
    }
    cv.notify_all();
  };
  const int n = JobsToRun(g);
  RunOnThreads(ThreadsFor(threads, n), work);
  if (error) std::rethrow_exception(error);
  out.interrupted = interrupt && interrupt->load();
  out.unfinished = n - out.finished;
  return out;
}

#ifndef FASSMC_WITH_MPI
std::unique_ptr<Cluster> JoinCluster() { return std::make_unique<Cluster>(); }
bool BuiltWithMpi() { return false; }
#endif

}  // namespace fassmc
