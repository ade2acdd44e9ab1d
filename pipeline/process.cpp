// SPDX-License-Identifier: MIT
#include "pipeline/process.hpp"

#include <fcntl.h>
#include <fmt/format.h>
#include <spawn.h>
#include <sys/resource.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <cerrno>
#include <chrono>
#include <csignal>
#include <cstring>
#include <fstream>
#include <sstream>
#include <thread>

#include "core/error.hpp"

extern char** environ;

namespace gb::pipeline {

pid_t spawn(const std::vector<std::string>& argv, const std::filesystem::path& log) {
  posix_spawn_file_actions_t actions;
  posix_spawn_file_actions_init(&actions);
  posix_spawn_file_actions_addopen(&actions, STDOUT_FILENO, log.c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0644);
  posix_spawn_file_actions_adddup2(&actions, STDOUT_FILENO, STDERR_FILENO);
  posix_spawn_file_actions_addopen(&actions, STDIN_FILENO, "/dev/null", O_RDONLY, 0);
  std::vector<char*> args;
  for (const auto& a : argv)
    args.push_back(const_cast<char*>(a.c_str()));
  args.push_back(nullptr);
  pid_t pid = -1;
  const int rc = posix_spawn(&pid, args[0], &actions, nullptr, args.data(), environ);
  posix_spawn_file_actions_destroy(&actions);
  if (rc != 0) throw IoError(fmt::format("{}: cannot start: {}", argv[0], std::strerror(rc)));
  return pid;
}

std::string file_text(const std::filesystem::path& p) {
  std::ifstream in(p, std::ios::binary);
  std::ostringstream os;
  os << in.rdbuf();
  return os.str();
}

std::string log_tail(const std::filesystem::path& log, std::size_t count) {
  std::ifstream in(log);
  std::vector<std::string> lines;
  for (std::string line; std::getline(in, line);) {
    const auto cr = line.rfind('\r');  // progress lines overwrite themselves
    if (cr != std::string::npos) line = line.substr(cr + 1);
    if (!line.empty()) lines.push_back(line);
  }
  std::string out;
  for (std::size_t i = lines.size() > count ? lines.size() - count : 0; i < lines.size(); ++i)
    out += (out.empty() ? "" : " | ") + lines[i];
  return out;
}

bool run_pool(const PoolOptions& o, const std::function<std::optional<Command>()>& next,
              const std::function<void(const Command&, const Outcome&)>& finished) {
  using clock = std::chrono::steady_clock;
  struct Running {
    Command command;
    pid_t pid;
    clock::time_point started;
  };
  std::vector<Running> running;
  std::size_t ended = 0;
  bool exhausted = false, stopping = false;
  const int jobs = std::max(1, o.jobs);
  for (;;) {
    if (o.poll) o.poll();
    if (o.stop != nullptr && o.stop->load() && !stopping) {
      stopping = true;
      for (const auto& r : running)
        ::kill(r.pid, SIGINT);
    }
    const int allowed = o.first_alone && ended == 0 ? 1 : jobs;
    while (!stopping && !exhausted && static_cast<int>(running.size()) < allowed) {
      auto command = next();
      if (!command) {
        exhausted = true;
        break;
      }
      const pid_t pid = spawn(command->argv, command->log);
      running.push_back({std::move(*command), pid, clock::now()});
    }
    if (running.empty()) break;  // allowed >= 1: nothing runs only when nothing is left to start
    int raw = 0;
    rusage usage{};
    const pid_t pid = ::wait4(-1, &raw, WNOHANG, &usage);  // polled, so that an interrupt is seen
    if (pid == 0) {
      std::this_thread::sleep_for(std::chrono::milliseconds(20));
      continue;
    }
    if (pid < 0) {
      if (errno == EINTR) continue;
      throw IoError(fmt::format("waiting for a child process: {}", std::strerror(errno)));
    }
    const auto it =
        std::find_if(running.begin(), running.end(), [pid](const Running& r) { return r.pid == pid; });
    if (it == running.end()) continue;
    Outcome outcome;
    outcome.exit_status = WIFEXITED(raw) ? WEXITSTATUS(raw) : 128 + WTERMSIG(raw);
    outcome.wall_time_s = seconds_since(it->started);
    outcome.peak_rss_mb = static_cast<double>(usage.ru_maxrss) / 1024.0;  // KiB on Linux
    const Running r = std::move(*it);
    running.erase(it);
    ++ended;
    finished(r.command, outcome);
  }
  return stopping;
}

std::vector<int> run_commands(const std::vector<Command>& commands, int jobs, const std::atomic<bool>* stop,
                              const std::function<void(const std::string&)>& progress) {
  std::vector<int> codes(commands.size(), 130);
  std::size_t taken = 0;
  PoolOptions o;
  o.jobs = jobs;
  o.stop = stop;
  run_pool(
      o,
      [&]() -> std::optional<Command> {
        if (taken == commands.size()) return std::nullopt;
        Command c = commands[taken];
        c.tag = taken++;
        return c;
      },
      [&](const Command& c, const Outcome& out) {
        codes[c.tag] = out.exit_status;
        if (progress) {
          progress(fmt::format("{}: {} in {:.1f} s", c.label,
                               out.exit_status == 0 ? "done" : fmt::format("exit status {}", out.exit_status),
                               out.wall_time_s));
        }
      });
  return codes;
}

}  // namespace gb::pipeline
