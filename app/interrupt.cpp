// SPDX-License-Identifier: MIT
#include "app/interrupt.hpp"

#include <csignal>

namespace gb::app {

namespace {
std::atomic<bool> g_stop{false};
extern "C" void on_interrupt(int) {
  g_stop.store(true);
}
}  // namespace

const std::atomic<bool>& catch_interrupts() {
  std::signal(SIGINT, on_interrupt);
  std::signal(SIGTERM, on_interrupt);
  return g_stop;
}

}  // namespace gb::app
