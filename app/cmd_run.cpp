// SPDX-License-Identifier: MIT
// granbench run CASE.toml [--out DIR] [--variant V] [--set KEY=VALUE ...]: simulate a case into
// DIR/trajectory.h5.
#include <fmt/core.h>

#include <cmath>
#include <limits>

#include "app/commands.hpp"
#include "app/interrupt.hpp"
#include "compare/metric.hpp"
#include "core/case.hpp"
#include "core/error.hpp"
#include "core/progress.hpp"
#include "engine/lammps.hpp"
#include "sim/run.hpp"

namespace gb::app {

namespace {

// run --engine lammps: export only, or export, run lmp and import (engine/lammps.hpp).
int run_lammps_engine(const core::Case& c, const std::string& out_dir, const std::string& resume_dir,
                      const std::string& export_dir, int np) {
  if (!resume_dir.empty()) throw InputError("--resume: a LAMMPS run has no checkpoints (--engine native)");
  if (c.is_pairs()) {
    // each collision of the list in LAMMPS, into pairs.csv (docs/lammps.md, "Pair cases")
    if (np != 1) throw InputError(fmt::format("--np {}: a [pairs] case's collisions run on one rank", np));
    if (!export_dir.empty()) {
      const auto e = engine::export_lammps_pairs(c, export_dir);
      fmt::print(
          "case {}: {} collisions for LAMMPS\n  wrote {}\n  run in {}: {}\n  then: granbench import-lammps "
          "{}\n",
          c.name, e.collisions, e.input.string(), e.dir.string(), e.command, e.dir.string());
      return 0;
    }
    const std::filesystem::path out =
        out_dir.empty() ? std::filesystem::path("run") / c.name : std::filesystem::path(out_dir);
    const auto r = engine::run_lammps_pairs(c, out, &catch_interrupts());
    if (r.interrupted) {
      fmt::print(stderr, "case {}: LAMMPS interrupted; nothing imported (its files: {})\n", c.name,
                 (out / "lammps").string());
      return 130;
    }
    fmt::print("case {}: {} collisions, LAMMPS {}, {:.2f} s\n  wrote {}\n", c.name, r.imported.collisions,
               r.imported.lammps_version, r.seconds, r.imported.file.string());
    return 0;
  }
  if (!export_dir.empty()) {
    const auto e = engine::export_lammps(c, export_dir);
    fmt::print(
        "case {}: {} disks for LAMMPS, dt = {:.6g} tau, {} steps\n  wrote {}, {}\n  run in {}: {}\n"
        "  then: granbench import-lammps {}\n",
        c.name, e.n, e.dt, e.steps, e.input.string(), e.data.string(), e.dir.string(), e.command,
        e.dir.string());
    return 0;
  }
  const std::filesystem::path out =
      out_dir.empty() ? std::filesystem::path("run") / c.name : std::filesystem::path(out_dir);
  const auto r = engine::run_lammps(c, out, np, &catch_interrupts());
  if (r.interrupted) {
    fmt::print(stderr, "case {}: LAMMPS interrupted; nothing imported (its files: {})\n", c.name,
               (out / "lammps").string());
    return 130;
  }
  const auto& e = r.exported;
  fmt::print(
      "case {}: {} disks, LAMMPS {} ({} rank{})\n  dt = {:.6g} tau, {} steps, {} frames, {:.2f} s, {:.3g} "
      "particle-steps/s (LAMMPS's wall time, set-up included)\n  wrote {}{}\n",
      c.name, e.n, r.imported.lammps_version, np, np > 1 ? "s" : "", e.dt, e.steps, r.imported.frames,
      r.seconds, r.seconds > 0.0 ? static_cast<double>(e.n) * static_cast<double>(e.steps) / r.seconds : 0.0,
      r.imported.trajectory.string(), r.imported.complete ? "" : " (incomplete)");
  return r.imported.complete ? 0 : 3;
}

}  // namespace

void add_run_command(CLI::App& app, int& status) {
  auto* cmd = app.add_subcommand("run", "Simulate a case; writes DIR/trajectory.h5 (H5MD)");
  auto case_file = std::make_shared<std::string>();
  auto out_dir = std::make_shared<std::string>();
  auto resume_dir = std::make_shared<std::string>();
  auto quiet = std::make_shared<bool>(false);
  auto options = std::make_shared<core::CaseOptions>();
  cmd->add_option("case", *case_file, "case.toml")->required();
  cmd->add_option("--variant", options->variant, "full, or a [variants.<name>] of the case")
      ->capture_default_str();
  cmd->add_option("--set", options->set, "override a key, e.g. model.A=0.5 or run.t_end=0.2 (repeatable)");
  cmd->add_option("--out", *out_dir, "output directory (default: run/<case name>)");
  cmd->add_option("--resume", *resume_dir,
                  "continue the run in DIR from its last checkpoint (same case, --set and code); the outputs "
                  "are bit-identical to an uninterrupted run's");
  cmd->add_flag("--quiet", *quiet, "no progress line (shown only on a terminal)");
  // Another engine (docs/lammps.md): --engine lammps runs LAMMPS and imports its output; --export only writes
  // its input.
  auto engine_name = std::make_shared<std::string>("native");
  auto export_dir = std::make_shared<std::string>();
  auto np = std::make_shared<int>(1);
  cmd->add_option("--engine", *engine_name, "native (granbench's own) or lammps (lmp, docs/lammps.md)")
      ->check(CLI::IsMember({"native", "lammps"}))
      ->capture_default_str();
  cmd->add_option("--export", *export_dir,
                  "with --engine lammps: only write the LAMMPS input, data file and README into DIR");
  cmd->add_option("--np", *np, "with --engine lammps: MPI ranks (mpirun -np N when N > 1)")
      ->check(CLI::PositiveNumber)
      ->capture_default_str();
  cmd->callback([case_file, out_dir, resume_dir, quiet, options, engine_name, export_dir, np, &status] {
    const auto c = core::load_case(*case_file, *options);
    compare::check_targets(c);  // a case with a bad target is bad input, found before the run
    if (*engine_name == "lammps") {
      status = run_lammps_engine(c, *out_dir, *resume_dir, *export_dir, *np);
      return;
    }
    if (!export_dir->empty() || *np != 1)
      throw InputError("--export and --np belong to --engine lammps (the native engine uses [run] threads)");
    if (!resume_dir->empty() && !out_dir->empty() &&
        std::filesystem::path(*out_dir) != std::filesystem::path(*resume_dir)) {
      throw InputError(
          fmt::format("--resume {} and --out {}: a resumed run writes into the folder it "
                      "resumes; give one of them",
                      *resume_dir, *out_dir));
    }
    if (!resume_dir->empty() && !std::filesystem::is_directory(*resume_dir)) {
      throw InputError(
          fmt::format("--resume {}: not a folder (expected a run's output folder)", *resume_dir));
    }
    const std::filesystem::path out = !resume_dir->empty() ? std::filesystem::path(*resume_dir)
                                      : out_dir->empty()   ? std::filesystem::path("run") / c.name
                                                           : std::filesystem::path(*out_dir);
    sim::RunControl control;
    control.resume = !resume_dir->empty();
    control.stop = &catch_interrupts();
    // run_case calls back every progress_interval_s; the line shows each call (its own interval 0).
    control.progress_interval_s = 2.0;
    core::ProgressLine line("t =", "tau", !*quiet, 0.0);
    if (line.enabled()) {
      control.progress = [&line](const sim::RunProgress& p) {
        line.update(p.time, p.t_end, fmt::format("{:.3g} particle-steps/s", p.particle_steps_per_s));
      };
    }
    const auto r = sim::run_case(c, out, control);
    line.finish();
    const auto& s = r.scene;
    fmt::print("case {}: {} disks", c.name, r.n);
    if (s.phi0 > 0.0) fmt::print(", realised phi0 = {:.4f}", s.phi0);
    if (std::isfinite(s.smallest_gap)) {
      fmt::print(", smallest gap = {:.4g} sigma", s.smallest_gap);
    } else {
      fmt::print(", smallest gap > 2 sigma");
    }
    if (r.resumed_from >= 0) fmt::print("\n  resumed from the checkpoint at step {}", r.resumed_from);
    fmt::print("\n  dt = {:.6g} tau, {} steps, {} frames, {:.2f} s, {:.3g} particle-steps/s\n", r.dt, r.steps,
               r.frames, r.seconds, r.particle_steps_per_s);
    if (r.checkpoints > 0) {
      fmt::print("  {} checkpoint{} in {}, {:.3f} s\n", r.checkpoints, r.checkpoints > 1 ? "s" : "",
                 out.string(), r.checkpoint_seconds);
    }
    if (r.E_T_initial > 0.0) {
      fmt::print("  at t_end: E_T/E0 = {:.4f}, E_R/E0 = {:.4f}\n", r.E_T_final / r.E_T_initial,
                 r.E_R_final / r.E_T_initial);
    }
    fmt::print("  wrote {}{}\n", r.trajectory.string(),
               r.interrupted ? " (interrupted: what was done is kept)" : "");
    status = r.interrupted ? 130 : 0;
  });
}

}  // namespace gb::app
