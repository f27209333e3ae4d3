// Ctrl-C for long jobs: while an InterruptScope lives, SIGINT and SIGTERM set
// a flag the job polls (instead of killing the process), so it can stop and
// still write what it has. The handlers are restored when the scope ends.
#pragma once

#include <atomic>

namespace fassmc {

class InterruptScope {
 public:
  InterruptScope();
  ~InterruptScope();
  InterruptScope(const InterruptScope&) = delete;
  InterruptScope& operator=(const InterruptScope&) = delete;

  // Set once a signal arrived.
  const std::atomic<bool>* flag() const;
  bool interrupted() const { return flag()->load(); }
};

}  // namespace fassmc
