// The project's one pool of local threads. RunOnThreads(workers, work) runs
// work(0), ..., work(workers - 1) at once, work(0) on the calling thread;
// ParallelFor(n, threads, body) runs independent jobs body(0), ...,
// body(n - 1) on it, each exactly once, and the job scheduler's local
// workers (app/jobs/scheduler.h) run on it too. Each job should write only
// its own slot of the output, so the result does not depend on the number of
// threads or on the order in which the jobs finish.
#pragma once

#include <functional>

namespace fassmc {

// The hardware's threads (std::thread::hardware_concurrency), at least 1.
int DefaultThreads();

// The most threads a `threads` option may ask for: more is bad input (each
// thread costs its stack and a model's workspace; 100000 exhausted memory).
constexpr int kMaxThreads = 256;

// How many threads a `threads` option gives `jobs` jobs: threads <= 0 means
// DefaultThreads(); never more than the jobs, and at least 1.
int ThreadsFor(int threads, int jobs);

// Runs work(w) for every w in [0, workers) at once, w = 0 on the calling
// thread and each other on a thread of its own, and returns when every call
// has returned. The first exception a call throws is rethrown on the
// calling thread after all have returned; telling the others to stop is the
// work's own business.
void RunOnThreads(int workers, const std::function<void(int worker)>& work);

// Runs body(i) for every i in [0, n) on ThreadsFor(threads, n) threads of
// RunOnThreads, each taking the next index when it is free; with one thread
// the jobs run in order on the calling thread. Once a body throws, no new
// job starts; the first exception caught is rethrown on the calling thread
// after the others have finished.
void ParallelFor(int n, int threads, const std::function<void(int)>& body);

}  // namespace fassmc
