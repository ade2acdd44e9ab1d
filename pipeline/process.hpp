// SPDX-License-Identifier: MIT
// Child processes of the granbench command: a suite's cases and an experiment's model runs each run in their
// own process (`granbench pipeline`, `granbench run`), so that they use the cores in parallel, a crash in one
// cannot take another with it, and HDF5 (not thread-safe as Debian builds it) is only ever used by one
// thread of a process.
#pragma once

#include <sys/types.h>

#include <atomic>
#include <chrono>
#include <filesystem>
#include <functional>
#include <optional>
#include <string>
#include <vector>

namespace gb::pipeline {

// Wall time since t0, s (the stages' times in a scorecard).
inline double seconds_since(std::chrono::steady_clock::time_point t0) {
  return std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
}

// Starts argv[0] with argv, stdout and stderr to `log` (truncated), stdin from /dev/null. Throws IoError.
pid_t spawn(const std::vector<std::string>& argv, const std::filesystem::path& log);

// A file's bytes (empty when it cannot be read), e.g. the executable or a case's input file for a result's key.
std::string file_text(const std::filesystem::path& p);

// The last lines of a log (progress lines overwritten by '\r' reduced to their last state), " | "-joined.
std::string log_tail(const std::filesystem::path& log, std::size_t lines = 3);

struct Command {
  std::vector<std::string> argv;
  std::filesystem::path log;
  std::string label;    // for progress lines
  std::size_t tag = 0;  // the caller's own index of the command (a case, a sweep point)
};

// How a child process ended.
struct Outcome {
  int exit_status = 130;     // 128 + signal when killed
  double wall_time_s = 0.0;  // from its start to its end
  double peak_rss_mb = 0.0;  // its peak resident set size (wait4's ru_maxrss), MiB
};

struct PoolOptions {
  int jobs = 1;                             // at most this many children at once (at least 1)
  const std::atomic<bool>* stop = nullptr;  // once set: the running children get SIGINT, none is started
  bool first_alone = false;                 // the first command runs alone, the others after it ends
  std::function<void()> poll;               // called on every turn (e.g. to serve other MPI ranks)
};

// The process pool of the suite, the sweep and an experiment's model runs. Starts the commands `next` gives
// (called when a slot is free, until it returns nullopt), at most o.jobs at once, and polls their ends every
// 20 ms, so that `stop` (set by an interrupt) is seen while they run. `finished` gets every command that
// ended, interrupted ones included. Returns true when `stop` ended the pool early.
bool run_pool(const PoolOptions& o, const std::function<std::optional<Command>()>& next,
              const std::function<void(const Command&, const Outcome&)>& finished);

// A fixed list through run_pool: each command's exit status (130 for those never started because `stop` was
// set: running ones get SIGINT and keep what they did). `progress` gets a line when a command ends.
std::vector<int> run_commands(const std::vector<Command>& commands, int jobs, const std::atomic<bool>* stop,
                              const std::function<void(const std::string&)>& progress);

}  // namespace gb::pipeline
