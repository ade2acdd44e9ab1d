// SPDX-License-Identifier: MIT
// granbench import-lammps DIR [--out OUT]: what LAMMPS wrote in an export folder (`granbench run CASE
// --engine lammps --export DIR`, then lmp run there) -> OUT/trajectory.h5 and observables.csv, the formats of a
// native run (docs/lammps.md), which score, render, piv and report read unchanged.
#include <fmt/core.h>

#include "app/commands.hpp"
#include "core/error.hpp"
#include "engine/lammps.hpp"

namespace gb::app {

void add_import_lammps_command(CLI::App& app, int& status) {
  auto* cmd = app.add_subcommand(
      "import-lammps", "Convert a LAMMPS run of an exported case into trajectory.h5 and observables.csv");
  auto dir = std::make_shared<std::string>();
  auto out = std::make_shared<std::string>();
  cmd->add_option("dir", *dir, "the export folder (in.granbench, granbench-lammps.json and LAMMPS's output)")
      ->required()
      ->check(CLI::ExistingDirectory);
  cmd->add_option("--out", *out, "output folder (default: DIR)");
  cmd->callback([dir, out, &status] {
    const std::filesystem::path target =
        out->empty() ? std::filesystem::path(*dir) : std::filesystem::path(*out);
    const auto r = engine::import_lammps(*dir, target);
    if (!r.pairs.empty()) {
      fmt::print("LAMMPS {}: {} collisions\n  wrote {}\n", r.lammps_version, r.rows, r.pairs.string());
      status = 0;
      return;
    }
    fmt::print("LAMMPS {}: {} frames, {} observations{}\n  wrote {} and {}\n", r.lammps_version, r.frames,
               r.rows,
               r.complete ? "" : " (LAMMPS stopped before the case's last step: /parameters@complete = 0)",
               r.trajectory.string(), r.observables.string());
    status = 0;
  });
}

}  // namespace gb::app
