// Wall-clock time of a piece of work, in seconds (std::chrono::steady_clock):
// the one stopwatch of the project. Not a benchmark: the figures of
// docs/benchmarks.md come from the Google Benchmark binary.
#pragma once

#include <chrono>

namespace fassmc {

class Stopwatch {
 public:
  Stopwatch() : start_(Clock::now()) {}
  // Seconds since construction or the last Restart().
  double Seconds() const { return std::chrono::duration<double>(Clock::now() - start_).count(); }
  void Restart() { start_ = Clock::now(); }
  // Seconds(), then Restart().
  double Lap() {
    const Clock::time_point now = Clock::now();
    const double s = std::chrono::duration<double>(now - start_).count();
    start_ = now;
    return s;
  }

 private:
  using Clock = std::chrono::steady_clock;
  Clock::time_point start_;
};

}  // namespace fassmc
