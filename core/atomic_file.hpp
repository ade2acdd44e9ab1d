// SPDX-License-Identifier: MIT
// Nothing half-written: a file is produced under a temporary name beside its target and renamed when
// complete.
#pragma once

#include <filesystem>
#include <string>

namespace gb::core {

class AtomicFile {
 public:
  explicit AtomicFile(std::filesystem::path target);
  AtomicFile(const AtomicFile&) = delete;
  AtomicFile& operator=(const AtomicFile&) = delete;
  ~AtomicFile();  // removes the temporary file unless commit() ran

  const std::filesystem::path& temp_path() const { return temp_; }
  const std::filesystem::path& target() const { return target_; }
  void commit();  // renames the temporary file onto the target; throws IoError

 private:
  std::filesystem::path target_;
  std::filesystem::path temp_;
  bool committed_ = false;
};

// Removes the temporary files and folders (`<name>.tmp-<pid>`) that a killed process left in `dir`: those of
// processes that no longer run (kill(pid, 0) fails with ESRCH). Those of live processes are kept: another run
// may be writing there. Returns how many were removed; a missing `dir` is not an error.
std::size_t remove_stale_temporaries(const std::filesystem::path& dir);

// Writes text to `target` through an AtomicFile.
void write_text_atomically(const std::filesystem::path& target, const std::string& text);

// The whole file as bytes; IoError "<file>: cannot read the file" when it cannot be opened.
std::string read_text_file(const std::filesystem::path& file);

}  // namespace gb::core
