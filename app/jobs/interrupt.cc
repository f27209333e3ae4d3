#include "app/jobs/interrupt.h"

#include <csignal>

namespace fassmc {
namespace {

std::atomic<bool> g_interrupt{false};

// Both calls are async-signal-safe.
extern "C" void OnSignal(int sig) {
  if (g_interrupt.exchange(true)) {
    std::signal(sig, SIG_DFL);
    std::raise(sig);
  }
}

}  // namespace

InterruptScope::InterruptScope() {
  g_interrupt.store(false);
  std::signal(SIGINT, OnSignal);
  std::signal(SIGTERM, OnSignal);
}

InterruptScope::~InterruptScope() {
  std::signal(SIGINT, SIG_DFL);
  std::signal(SIGTERM, SIG_DFL);
}

const std::atomic<bool>* InterruptFlag() { return &g_interrupt; }

}  // namespace fassmc
