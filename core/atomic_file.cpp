// SPDX-License-Identifier: MIT
#include "core/atomic_file.hpp"

#include <signal.h>
#include <unistd.h>

#include <cerrno>
#include <charconv>

#include <fstream>
#include <sstream>
#include <system_error>

#include "core/error.hpp"

namespace gb::core {

AtomicFile::AtomicFile(std::filesystem::path target) : target_(std::move(target)) {
  temp_ = target_;
  temp_ += fmt::format(".tmp-{}", ::getpid());
  if (target_.has_parent_path()) {
    std::error_code ec;
    std::filesystem::create_directories(target_.parent_path(), ec);
    if (ec)
      throw IoError(
          fmt::format("{}: cannot create directory: {}", target_.parent_path().string(), ec.message()));
  }
}

AtomicFile::~AtomicFile() {
  if (!committed_) {
    std::error_code ec;
    std::filesystem::remove(temp_, ec);
  }
}

void AtomicFile::commit() {
  std::error_code ec;
  std::filesystem::rename(temp_, target_, ec);
  if (ec)
    throw IoError(
        fmt::format("{}: cannot rename from {}: {}", target_.string(), temp_.string(), ec.message()));
  committed_ = true;
}

std::size_t remove_stale_temporaries(const std::filesystem::path& dir) {
  std::error_code ec;
  std::size_t removed = 0;
  std::filesystem::directory_iterator it(dir, ec);
  if (ec) return 0;
  const std::string_view marker = ".tmp-";
  for (const auto& entry : it) {
    const std::string name = entry.path().filename().string();
    const auto at = name.rfind(marker);
    if (at == std::string::npos || at + marker.size() == name.size()) continue;
    const char* first = name.data() + at + marker.size();
    const char* last = name.data() + name.size();
    long pid = 0;
    const auto [end, err] = std::from_chars(first, last, pid);
    if (err != std::errc() || end != last || pid <= 0) continue;
    if (pid == ::getpid()) continue;
    if (::kill(static_cast<pid_t>(pid), 0) == 0 || errno != ESRCH) continue;  // alive (or not ours to ask)
    std::error_code rm;
    std::filesystem::remove_all(entry.path(), rm);
    if (!rm) ++removed;
  }
  return removed;
}

void write_text_atomically(const std::filesystem::path& target, const std::string& text) {
  AtomicFile file(target);
  {
    std::ofstream out(file.temp_path(), std::ios::binary);
    out << text;
    out.close();
    if (!out) throw IoError(fmt::format("{}: write failed", file.temp_path().string()));
  }
  file.commit();
}

std::string read_text_file(const std::filesystem::path& file) {
  std::ifstream in(file, std::ios::binary);
  if (!in) throw IoError(fmt::format("{}: cannot read the file", file.string()));
  std::ostringstream text;
  text << in.rdbuf();
  return text.str();
}

}  // namespace gb::core
