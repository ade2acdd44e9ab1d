// SPDX-License-Identifier: MIT
#include "pipeline/pipeline.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <chrono>
#include <cstdlib>

#include "compare/metric.hpp"
#include "compare/run_data.hpp"
#include "core/atomic_file.hpp"
#include "core/error.hpp"
#include "engine/lammps.hpp"
#include "pipeline/experiment.hpp"
#include "pipeline/film.hpp"
#include "pipeline/process.hpp"
#include "sim/pairs.hpp"
#include "sim/run.hpp"

namespace gb::pipeline {

namespace {

using clock = std::chrono::steady_clock;

}  // namespace

namespace {
PipelineResult run_scene_pipeline(const core::Case& c, const std::filesystem::path& out_dir,
                                  const PipelineControl& control);
}  // namespace

PipelineResult run_pipeline(const core::Case& c, const std::filesystem::path& out_dir,
                            const PipelineControl& control) {
  compare::check_targets(c);  // bad targets are bad input: found before anything runs
  if (c.is_experiment()) return run_experiment(c, out_dir, control);
  // Bad input found by a stage (the initial-conditions CSV, the scene, a full disk): the echo of the case
  // written first is no output of a case that did not run.
  const auto drop_echo = [&out_dir] {
    std::error_code ec;
    std::filesystem::remove(out_dir / "case.toml", ec);
  };
  try {
    return run_scene_pipeline(c, out_dir, control);
  } catch (const InputError&) {
    drop_echo();
    throw;
  } catch (const IoError&) {
    drop_echo();
    throw;
  }
}

namespace {
PipelineResult run_scene_pipeline(const core::Case& c, const std::filesystem::path& out_dir,
                                  const PipelineControl& control) {
  const auto log = [&control](const std::string& line) {
    if (control.log) control.log(line);
  };
  std::filesystem::create_directories(out_dir);
  core::Case run_case = c;
  if (control.threads > 0) run_case.run.threads = control.threads;
  core::write_text_atomically(out_dir / "case.toml", run_case.resolved_toml());

  PipelineResult result;
  std::map<std::string, double> stage_s;
  const auto start = clock::now();
  auto t = clock::now();
  if (run_case.is_pairs()) {
    const auto r = sim::run_pairs(run_case, out_dir);
    log(fmt::format("pairs: {} random and {} head-on collisions, {:.2f} s -> {}", r.random, r.head_on,
                    r.seconds, r.file.string()));
  } else {
    sim::RunControl rc;
    rc.stop = control.stop;
    const auto r = sim::run_case(run_case, out_dir, rc);
    result.interrupted = r.interrupted;
    log(fmt::format("run: {} disks, {} steps, {:.2f} s, {:.3g} particle-steps/s", r.n, r.steps, r.seconds,
                    r.particle_steps_per_s));
  }
  stage_s["run"] = seconds_since(t);

  if (run_case.film.enabled && !result.interrupted) {
    const auto fs = film_and_piv(run_case, out_dir);
    stage_s["render"] = fs.render_s;
    stage_s["piv"] = fs.piv_s;
    log(fmt::format("render: {} frames at {:.6g} frames/s -> {}", fs.frames, fs.fps,
                    (out_dir / "frames.h5").string()));
    log(fmt::format("piv: {} pairs, window {} px, valid {:.1f} % -> {}", fs.pairs, fs.window,
                    100.0 * fs.valid_fraction, (out_dir / "piv.h5").string()));
  }

  if (!result.interrupted && control.stop != nullptr && control.stop->load()) result.interrupted = true;
  if (!result.interrupted) {
    const auto engines = run_other_engines(run_case, out_dir, control.native_only, log, control.stop);
    for (const auto& [engine, seconds] : engines.seconds)
      stage_s[engine] = seconds;
    result.interrupted = engines.interrupted;
  }

  t = clock::now();
  result.score = score_stage(run_case, out_dir, result.interrupted);
  stage_s["score"] = seconds_since(t);
  result.score.case_file = c.file.string();
  result.score.threads = run_case.run.threads;
  result.score.stage_s = stage_s;
  result.score.wall_time_s = seconds_since(start);
  return result;
}
}  // namespace

std::string engine_unavailable(const std::string& engine) {
  if (engine != "lammps") return fmt::format("engine \"{}\" is not known to this granbench", engine);
  const char* path_env = std::getenv("PATH");
  const std::string path = path_env != nullptr ? path_env : "";
  if (engine::find_program("lmp", path) || engine::find_program("lmp_serial", path)) return "";
  return "lmp not found: apt-get install lammps";
}

EnginesResult run_other_engines(const core::Case& c, const std::filesystem::path& out_dir, bool native_only,
                                const std::function<void(const std::string&)>& log,
                                const std::atomic<bool>* stop) {
  EnginesResult out;
  for (const auto& name : compare::engines_wanted(c)) {
    const auto dir = compare::engine_run_dir(out_dir, name);
    std::filesystem::remove_all(dir);  // an earlier run's outputs or reasons are not this run's
    std::filesystem::create_directories(dir);
    const std::string unavailable = native_only ? "not run: --native-only" : engine_unavailable(name);
    if (!unavailable.empty()) {
      core::write_text_atomically(dir / compare::engine_skipped_file, unavailable + "\n");
      if (log) log(fmt::format("{}: skipped ({})", name, unavailable));
      continue;
    }
    const auto t = clock::now();
    try {
      // A [pairs] case: each collision of the list in one LAMMPS process, into DIR/pairs.csv
      // (engine/lammps_pairs.cpp); a scene: the case's run into DIR/trajectory.h5. Either way the line says what ran.
      std::string done;
      bool interrupted = false;
      if (c.is_pairs()) {
        const auto r = engine::run_lammps_pairs(c, dir, stop);
        interrupted = r.interrupted;
        done = fmt::format("{} collisions, {:.2f} s (LAMMPS {})", r.imported.collisions, r.seconds,
                           r.imported.lammps_version);
      } else {
        const auto r = engine::run_lammps(c, dir, 1, stop);
        interrupted = r.interrupted;
        done = fmt::format("{} disks, {} steps, {:.2f} s (LAMMPS {})", r.exported.n, r.exported.steps,
                           r.seconds, r.imported.lammps_version);
      }
      if (interrupted) {
        if (log) log(fmt::format("{}: interrupted", name));
        out.interrupted = true;
        return out;
      }
      if (log) log(fmt::format("{}: {} -> {}", name, done, dir.string()));
    } catch (const std::exception& e) {
      // The engine's failure (a case it cannot map, LAMMPS stopping) is the target's error, not the case's:
      // the native run and its other targets stand.
      std::string message = e.what();
      std::replace(message.begin(), message.end(), '\n', ' ');
      core::write_text_atomically(dir / compare::engine_failed_file, message + "\n");
      if (log) log(fmt::format("{}: failed: {}", name, message));
    }
    out.seconds[name] = seconds_since(t);
  }
  return out;
}

compare::CaseScore score_stage(const core::Case& c, const std::filesystem::path& out_dir, bool interrupted) {
  if (!interrupted) return compare::score_run(compare::load_run(out_dir, std::nullopt));
  compare::CaseScore score;
  score.name = c.name;
  score.variant = c.variant;
  score.run_dir = out_dir.string();
  return score;
}

compare::CaseScore score_folder(const std::filesystem::path& run_dir,
                                const std::optional<std::filesystem::path>& case_file,
                                const core::CaseOptions& options) {
  const auto run = compare::load_run(run_dir, case_file, options);
  compare::check_targets(run.resolved);
  auto score = compare::score_run(run);
  if (case_file) score.case_file = case_file->string();
  return score;
}

}  // namespace gb::pipeline
