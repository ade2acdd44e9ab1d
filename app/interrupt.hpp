// SPDX-License-Identifier: MIT
// SIGINT and SIGTERM end a long command early, keeping what is done: the handlers set one flag that the runs
// poll (sim::RunControl::stop, pipeline and suite controls).
#pragma once

#include <atomic>

namespace gb::app {

// Installs the handlers and returns the flag they set.
const std::atomic<bool>& catch_interrupts();

}  // namespace gb::app
