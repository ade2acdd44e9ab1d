// SPDX-License-Identifier: MIT
// An experiment case ([experiment], docs/cases.md) through the paper's own chain (Sec. II, IV B-F), into one
// run folder (layout in docs/formats.md):
//   film        a real film as given, or the film of the case's apparatus (a reconstruction: a simulation of
//               the apparatus, filmed with the imperfections of real dry ice), made once and cached by the
//               apparatus case's fingerprint in films/ beside the run folder
//   experiment/ PIV of the film (piv.h5); the impact frame (first contact between the clusters, found on the
//               film or given); detection on the frames before it (initial.csv, detect.json); the impact on
//               the film's clock (case.toml, run.impact_time)
//   model/      the case's model (the paper's: specular walls at the plate's edges) run from the measured
//               state, relaxed where measured centres overlap (relax.json), filmed and measured by the same
//               PIV; model/ensemble/<k>/: runs from measured states perturbed within detection's errors
//   <name>/     each [experiment.models.<name>] side (e.g. the apparatus's ramps and tilt), from the same
//   state true_state/ a reconstruction's model run from the apparatus's true state at the same instant
//   scorecard   every target on its side (compare::evaluate_in_case)
#pragma once

#include <filesystem>
#include <vector>

#include "core/case.hpp"
#include "core/initial_conditions.hpp"
#include "pipeline/pipeline.hpp"

namespace gb::pipeline {

// Throws InputError naming the case and what is missing (a missing or truncated film, a film without camera
// metadata and no px_per_cm/fps in the case, an impact frame outside the film), IoError, NumericalError.
PipelineResult run_experiment(const core::Case& c, const std::filesystem::path& out_dir,
                              const PipelineControl& control);

// What the measured state says about the impact (experiment/measured.json): the two clusters (the two
// largest groups of disks whose centres lie within 2.5 radii of a neighbour), each one's disks, mean
// velocity along x and area fraction (n pi r^2 over the convex hull of its centres grown by a radius), and
// the time to their first contact if every disk moves straight on (tau; +inf when they do not meet).
struct ImpactEstimate {
  std::size_t n_a = 0, n_b = 0;
  double vx_a = 0.0, vx_b = 0.0;    // sigma/tau
  double phi_a = 0.0, phi_b = 0.0;  // area fractions
  double time_to_contact = 0.0;     // tau
  std::vector<int> cluster;         // per disk: 0 (a), 1 (b), -1 (neither)
};
ImpactEstimate estimate_impact(const core::InitialConditions& ic);

}  // namespace gb::pipeline
