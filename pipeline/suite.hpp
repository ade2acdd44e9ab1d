// SPDX-License-Identifier: MIT
// A suite: many cases, each through its pipeline in its own process (`granbench pipeline`, so that cases run
// in parallel over the cores and a crash or a full disk in one case cannot take another with it), gathered
// into one scorecard.
#pragma once

#include <atomic>
#include <filesystem>
#include <functional>
#include <string>
#include <vector>

#include "compare/scorecard.hpp"
#include "core/case.hpp"

namespace gb::pipeline {

// CASES as the user gives them: case files, or folders searched (recursively, sorted) for case.toml.
// Throws InputError for a path that is neither, or for a folder with no case.toml.
std::vector<std::filesystem::path> find_cases(const std::vector<std::filesystem::path>& inputs);

// The group files (group.toml: core::Group) in the folders given, sorted; files given by name are not groups.
std::vector<std::filesystem::path> find_groups(const std::vector<std::filesystem::path>& inputs);

// A group scored on its members' run folders SUITE_DIR/<member>, written to SUITE_DIR/<group>/scorecard.json
// (provenance: `command`). Throws InputError naming the member whose folder cannot be read.
compare::CaseScore score_group_folders(const core::Group& g, const std::filesystem::path& suite_dir,
                                       const std::string& command);

struct SuiteOptions {
  std::vector<std::filesystem::path> cases;   // from find_cases
  std::vector<std::filesystem::path> groups;  // from find_groups: scored once all their members have run
  std::filesystem::path out;                  // DIR/<case name>/... and DIR/scorecard.json
  int jobs = 0;                               // cases at once; 0: one per core (at most one per case)
  int threads = 0;                            // threads per case; 0: cores / jobs (no oversubscription)
  std::string variant = "ci";                 // cases without it run as written ("full")
  std::vector<std::string> set;               // --set overrides for every case
  std::filesystem::path executable;           // the granbench command that runs one case (`pipeline`)
  // Reuse a case's scorecard from an earlier suite into the same DIR when neither the case as run (resolved,
  // with the files it reads) nor the executable has changed since; false: run every case again.
  bool resume = true;
  const std::atomic<bool>* stop =
      nullptr;  // set (SIGINT): running cases are interrupted, queued ones dropped
  std::function<void(const std::string&)> progress;  // one line per event (case started, done)
};

struct SuiteResult {
  compare::Scorecard card;
  bool interrupted = false;
};

// Loads and checks every case first (bad input is found before anything runs), then runs them (or reuses
// their earlier results, see `resume`: DIR/<case>/.suite-key holds what a result was made from). Writes
// DIR/scorecard.json (atomically) at the end, and also when interrupted (the cases done so far).
SuiteResult run_suite(const SuiteOptions& options);

// Cases loaded as the suite loads them (variant with fallback to "full", overrides), targets checked.
std::vector<core::Case> load_suite_cases(const std::vector<std::filesystem::path>& files,
                                         const std::string& variant, const std::vector<std::string>& set);

}  // namespace gb::pipeline
