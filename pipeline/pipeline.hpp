// SPDX-License-Identifier: MIT
// One case through the chain its file asks for, into one run folder, then scored:
//   case.toml  the resolved case (variant applied), the folder's record of what ran
//   run        [pairs]: sim::run_pairs -> pairs.csv; otherwise sim::run_case -> trajectory.h5,
//   observables.csv film       with [film]: render the trajectory as the camera would -> frames.h5, then PIV
//   -> piv.h5 engines    a target against = "lammps": the case run by LAMMPS -> engines/lammps/ score
//   compare::load_run + score_run -> scorecard.json (this case only)
// This is the layer above sim, piv and compare (they know nothing of each other); app/ and the suite use it.
#pragma once

#include <atomic>
#include <filesystem>
#include <functional>
#include <map>
#include <string>

#include "compare/scorecard.hpp"
#include "core/case.hpp"

namespace gb::pipeline {

struct PipelineControl {
  int threads = 0;                          // 0: the case's run.threads
  const std::atomic<bool>* stop = nullptr;  // set (e.g. by SIGINT): the run ends early, keeping what is done
  std::function<void(const std::string&)> log;  // one line per stage
  // The granbench command, to run an experiment's model runs in parallel processes (`granbench run`); empty:
  // they run one after the other in this process.
  std::filesystem::path executable;
  core::CaseOptions case_options;    // how the case was loaded (an experiment reloads it for its model sides)
  std::filesystem::path film_cache;  // apparatus films; empty: films/ beside the run folder
  // Targets that compare with another engine (compare::engines_wanted: against = "lammps") get the case run
  // once more by that engine into RUN_DIR/engines/<engine>/ (with one MPI rank). true: not run, the targets
  // score skipped (`--native-only`: make test's gate, whose time budget a LAMMPS run would exceed).
  bool native_only = false;
  // The engine of an experiment case's model sides (every side but the experiment: model, the
  // [experiment.models.<name>] sides, true_state, the ensemble): "native", or "lammps" (each side a plain case
  // from its CSV, run by engine::run_lammps with one MPI rank into the side's folder; docs/lammps.md). Not
  // available: InputError before anything runs.
  std::string side_engine = "native";
};

// The second engines' stage of a pipeline: for each engine of compare::engines_wanted(c), the case run by it
// into compare::engine_run_dir(out_dir, engine), or the reason it was not (that folder's
// compare::engine_skipped_file: `native_only`, or no `lmp` on PATH) or its failure (engine_failed_file).
// Returns the engine's wall time per engine, for the scorecard's stages ("lammps"), and whether `stop` ended
// a run (then the case is interrupted: not scored).
struct EnginesResult {
  std::map<std::string, double> seconds;
  bool interrupted = false;
};
EnginesResult run_other_engines(const core::Case& c, const std::filesystem::path& out_dir, bool native_only,
                                const std::function<void(const std::string&)>& log,
                                const std::atomic<bool>* stop = nullptr);

// Why an engine's run cannot be made on this machine ("lmp not found: apt-get install lammps"), or "" when it
// can.
std::string engine_unavailable(const std::string& engine);

struct PipelineResult {
  compare::CaseScore score;
  bool interrupted = false;
};

// Runs and scores `c` into `out_dir` (created). Throws InputError / IoError / NumericalError from the stages.
PipelineResult run_pipeline(const core::Case& c, const std::filesystem::path& out_dir,
                            const PipelineControl& control = {});

// The score stage of a pipeline: the folder's scorecard, or for an interrupted run only its name (an
// interrupted run is not scored: its curves are cut short and every number would mislead).
compare::CaseScore score_stage(const core::Case& c, const std::filesystem::path& out_dir, bool interrupted);

// Scores an existing run folder (no simulation), as `granbench score` does.
compare::CaseScore score_folder(const std::filesystem::path& run_dir,
                                const std::optional<std::filesystem::path>& case_file,
                                const core::CaseOptions& options = {});

}  // namespace gb::pipeline
