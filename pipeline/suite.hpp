// SPDX-License-Identifier: MIT
// A suite: many cases, each through its pipeline in its own process (`granbench pipeline`, so that cases run
// in parallel over the cores and a crash or a full disk in one case cannot take another with it), gathered
// into one scorecard.
#pragma once

#include <atomic>
#include <filesystem>
#include <functional>
#include <optional>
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
  // Do not run other engines (`granbench pipeline --native-only`): targets against = "lammps" score skipped.
  bool native_only = false;
  // The engine of the experiment cases' model sides (`granbench pipeline --side-engine`; PipelineControl).
  std::string side_engine = "native";
  const std::atomic<bool>* stop =
      nullptr;  // set (SIGINT): running cases are interrupted, queued ones dropped
  std::function<void(const std::string&)> progress;  // one line per event (case started, done)
  // Several processes sharing one suite (MPI ranks, app/suite_mpi.cpp): next_case hands out the index (into
  // `cases`) of the next case this process runs, nullopt when none is left; only the cases it handed out are
  // in the result. poll is called between the waits for the running cases (about every 50 ms). Empty: every
  // case, in order, here.
  std::function<std::optional<std::size_t>()> next_case;
  std::function<void()> poll;
};

struct SuiteResult {
  compare::Scorecard card;
  bool interrupted = false;
};

// Loads and checks every case first (bad input is found before anything runs), then runs them (or reuses
// their earlier results, see `resume`: DIR/<case>/.suite-key holds what a result was made from). Writes
// DIR/scorecard.json (atomically) at the end, and also when interrupted (the cases done so far).
SuiteResult run_suite(const SuiteOptions& options);

// The command that runs one case of a suite (`granbench pipeline CASE --out DIR --variant V
// --fallback-to-full --threads T [--set K=V ...] [--native-only] [--side-engine E]`): what run_suite spawns per case and what a
// batch job runs.
std::vector<std::string> case_command(const SuiteOptions& o, const std::filesystem::path& case_file,
                                      const std::filesystem::path& dir, int threads);

// --- Suites as batch jobs (docs/formats.md, "Batch suites") ---------------------------------------------------
//   emit_batch:  DIR/suite.slurm (a Slurm array, task i runs case i) or DIR/suite.sh (every case, one after
//                the other), DIR/batch.json (what gather needs: the cases, their names and folders, the variant
//                and overrides, the groups), DIR/README (the commands). Each job runs case_command into
//                DIR/<case>/ with its log in DIR/<case>/log.txt, as run_suite does.
//   gather:      reads DIR/batch.json and each DIR/<case>/scorecard.json (a case with none is a case error
//                naming its log), scores the groups, and returns the scorecard run_suite would have made.
enum class BatchKind { slurm, shell };
struct BatchFiles {
  std::filesystem::path script, manifest, readme;
  std::size_t jobs = 0;
};
// Loads and checks every case first (bad input: InputError before anything is written). Threads per job:
// o.threads, or 1 when 0 (bit-identical to the CI baseline's `--threads 1` on any node).
BatchFiles emit_batch(const SuiteOptions& o, BatchKind kind);
inline constexpr std::string_view batch_manifest_name = "batch.json";
SuiteResult gather_suite(const std::filesystem::path& dir);

// The groups of o.groups scored on the cases' results `scored` (a group whose member failed is an error
// naming it; a group without targets of the variant is left out), as run_suite scores them at its end.
std::vector<compare::CaseScore> score_suite_groups(const SuiteOptions& o,
                                                   const std::vector<compare::CaseScore>& scored);

// Cases loaded as the suite loads them (variant with fallback to "full", overrides), targets checked.
std::vector<core::Case> load_suite_cases(const std::vector<std::filesystem::path>& files,
                                         const std::string& variant, const std::vector<std::string>& set);

}  // namespace gb::pipeline
