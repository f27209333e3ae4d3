#include "common/parallel.h"

#include <algorithm>
#include <atomic>
#include <exception>
#include <mutex>
#include <thread>
#include <vector>

namespace fassmc {

int DefaultThreads() {
  return std::max(1, static_cast<int>(std::thread::hardware_concurrency()));
}

int ThreadsFor(int threads, int jobs) {
  return std::max(1, std::min(jobs, threads > 0 ? threads : DefaultThreads()));
}

void RunOnThreads(int workers, const std::function<void(int worker)>& work) {
  std::exception_ptr error;
  std::mutex error_mutex;
  auto guarded = [&](int w) {
    try {
      work(w);
    } catch (...) {
      const std::lock_guard<std::mutex> lock(error_mutex);
      if (!error) error = std::current_exception();
    }
  };
  std::vector<std::thread> pool;
  pool.reserve(std::max(0, workers - 1));
  for (int w = 1; w < workers; ++w) pool.emplace_back(guarded, w);
  guarded(0);  // the calling thread is one of the workers
  for (auto& t : pool) t.join();
  if (error) std::rethrow_exception(error);
}

void ParallelFor(int n, int threads, const std::function<void(int)>& body) {
  if (n <= 0) return;
  const int workers = ThreadsFor(threads, n);
  if (workers == 1) {
    for (int i = 0; i < n; ++i) body(i);
    return;
  }
  // Each worker takes the next index until none is left or a body has thrown.
  std::atomic<int> next{0};
  std::atomic<bool> failed{false};
  RunOnThreads(workers, [&](int) {
    for (int i = next++; i < n && !failed.load(); i = next++) {
      try {
        body(i);
      } catch (...) {
        failed = true;
        throw;
      }
    }
  });
}

}  // namespace fassmc
