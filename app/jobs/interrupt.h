// Ctrl-C and `kill` while a command runs. main() holds one InterruptScope
// around the command: the first SIGINT or SIGTERM only sets a flag, which the
// long loops poll (the search, the solver, every simulation through
// SimOptions::stop), so the job stops at its next step and still writes what
// it has as a whole (exit 130). A second signal ends the process at once.
#pragma once

#include <atomic>

namespace fassmc {

class InterruptScope {
 public:
  InterruptScope();
  ~InterruptScope();
  InterruptScope(const InterruptScope&) = delete;
  InterruptScope& operator=(const InterruptScope&) = delete;
};

// Set once a signal arrived while an InterruptScope lives.
const std::atomic<bool>* InterruptFlag();
inline bool Interrupted() { return InterruptFlag()->load(); }

}  // namespace fassmc
