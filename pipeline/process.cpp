// SPDX-License-Identifier: MIT
#include "pipeline/process.hpp"

#include <fcntl.h>
#include <fmt/format.h>
#include <spawn.h>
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

std::vector<int> run_commands(const std::vector<Command>& commands, int jobs, const std::atomic<bool>* stop,
                              const std::function<void(const std::string&)>& progress) {
  using clock = std::chrono::steady_clock;
  struct Running {
    std::size_t index;
    pid_t pid;
    clock::time_point started;
  };
  std::vector<int> codes(commands.size(), 130);
  std::vector<Running> running;
  std::size_t next = 0;
  bool stopping = false;
  jobs = std::max(1, jobs);
  while (next < commands.size() || !running.empty()) {
    if (stop != nullptr && stop->load() && !stopping) {
      stopping = true;
      for (const auto& r : running)
        ::kill(r.pid, SIGINT);
      next = commands.size();  // the queued ones are dropped (status 130)
    }
    while (!stopping && static_cast<int>(running.size()) < jobs && next < commands.size()) {
      running.push_back({next, spawn(commands[next].argv, commands[next].log), clock::now()});
      ++next;
    }
    if (running.empty()) break;
    int raw = 0;
    const pid_t pid = ::waitpid(-1, &raw, WNOHANG);  // polled, so that an interrupt is seen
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
    const int code = WIFEXITED(raw) ? WEXITSTATUS(raw) : 128 + WTERMSIG(raw);
    codes[it->index] = code;
    if (progress) {
      const double s = std::chrono::duration<double>(clock::now() - it->started).count();
      progress(fmt::format("{}: {} in {:.1f} s", commands[it->index].label,
                           code == 0 ? "done" : fmt::format("exit status {}", code), s));
    }
    running.erase(it);
  }
  return codes;
}

}  // namespace gb::pipeline
