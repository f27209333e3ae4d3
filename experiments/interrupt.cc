#include "interrupt.h"

#include <csignal>

namespace fassmc {
namespace {

std::atomic<bool> g_interrupt{false};
extern "C" void OnSignal(int) { g_interrupt.store(true); }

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

const std::atomic<bool>* InterruptScope::flag() const { return &g_interrupt; }

}  // namespace fassmc
