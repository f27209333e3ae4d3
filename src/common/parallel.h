// Independent jobs on several threads: ParallelFor(n, threads, body) runs
// body(0), ..., body(n - 1), each exactly once, on at most `threads` threads
// (the calling one among them). Each job should write only its own slot of
// the output, so the result does not depend on the number of threads or on
// the order in which the jobs finish.
#pragma once

#include <functional>

namespace fassmc {

// The hardware's threads (std::thread::hardware_concurrency), at least 1.
int DefaultThreads();

// The most threads a `threads` option may ask for: more is bad input (each
// thread costs its stack and a model's workspace; 100000 exhausted memory).
constexpr int kMaxThreads = 256;

// Runs body(i) for every i in [0, n). threads <= 0 means DefaultThreads();
// no more threads than jobs are used, and with one thread the jobs run in
// order on the calling thread. Once a body throws, no new job starts; the
// first exception caught is rethrown on the calling thread after the others
// have finished.
void ParallelFor(int n, int threads, const std::function<void(int)>& body);

}  // namespace fassmc
