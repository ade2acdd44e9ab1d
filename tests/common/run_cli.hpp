// SPDX-License-Identifier: MIT
// Runs a command line, or the granbench executable (GB_EXE, defined by the test's CMake target), and captures
// its exit status and output (stdout and stderr together). Shared by the end-to-end tests.
#pragma once

#include <sys/wait.h>

#include <array>
#include <cstdio>
#include <string>
#include <string_view>

namespace gb::test {

struct CommandResult {
  int status = -1;     // the exit status, or -1 when the command did not exit normally
  std::string output;  // stdout and stderr
};

inline CommandResult run_command(const std::string& command_line) {
  const std::string cmd = command_line + " 2>&1";
  CommandResult r;
  FILE* pipe = ::popen(cmd.c_str(), "r");
  if (pipe == nullptr) return r;
  std::array<char, 4096> buf{};
  std::size_t n = 0;
  while ((n = std::fread(buf.data(), 1, buf.size(), pipe)) > 0)
    r.output.append(buf.data(), n);
  const int raw = ::pclose(pipe);
  r.status = WIFEXITED(raw) ? WEXITSTATUS(raw) : -1;
  return r;
}

#ifdef GB_EXE
inline CommandResult granbench(const std::string& args) {
  return run_command(std::string(GB_EXE) + " " + args);
}
#endif

// Each argument single-quoted for the shell, followed by a space.
template <class... A>
std::string quoted(const A&... a) {
  std::string s;
  auto add = [&s](std::string_view x) {  // appended in place (GCC 12 -Wrestrict misfires on "'" + str)
    s.push_back('\'');
    s.append(x);
    s.append("' ");
  };
  (add(a), ...);
  return s;
}

}  // namespace gb::test
