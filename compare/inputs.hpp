// SPDX-License-Identifier: MIT
// The measured curves every metric starts from, taken from a run's simulation or its PIV, in the target's
// units and with the time origin at the impact (docs/compare.md, "Inputs").
//
//   impact  the case's run.impact_time when it was measured (an experiment's film, and the model run from the
//           state measured on it); otherwise simulation: the last observation with no contact before the
//           first with one (0 when the first observation already has contacts); PIV: the simulation's impact
//           of the same run when there is one, else the first pair whose energy has fallen 2 % below the
//           first pair's.
//   E0      simulation: E_T + E_R at the impact; PIV: the mean energy of the last 3 pairs that end before
//           the impact (the first pair when none does).
//   v0      the clusters' speed of the case; for a CSV or film without clusters, the RMS speed at the impact.
#pragma once

#include <optional>
#include <string>
#include <vector>

#include "compare/run_data.hpp"
#include "core/target.hpp"
#include "fits/series.hpp"

namespace gb::compare {

struct EnergyCurve {
  std::vector<double> t;    // since the impact, target units (s or tau); all rows of the source
  std::vector<double> E_T;  // E_T / E0
  std::vector<double> E_R;  // E_R / E0 (simulation only; empty for PIV)
  double t_impact = 0.0;    // the impact, on the source's own clock, target units
  double E0 = 0.0;          // in the source's own unit (m sigma^2/tau^2 or m_disk cm^2/s^2)
};

// Throws InputError naming the target when the source is missing from the run (no trajectory.h5, no piv.h5).
EnergyCurve energy_curve(const RunData& run, const core::TargetSpec& target);

// Sigma(t) = 1 - E_T(t)/E0 for t > 0 (as a fits::Series; rows with Sigma <= 0 are dropped).
fits::Series sigma_series(const EnergyCurve& curve);

// The clusters' speed v0 in sigma/tau (see above).
double reference_speed(const RunData& run);

// One velocity component ('x' or 'y') at `time` since the impact (target units): the simulation's disks in
// the frame nearest that time, or PIV's windows with mass (weights) in the pair nearest it; divided by v0.
// `actual_time` receives the time of the frame or pair used (target units).
fits::Samples velocity_samples(const RunData& run, const core::TargetSpec& target, double time,
                               char component, double* actual_time = nullptr);

// The flat plate in the coordinates of the run's frames and film, sigma: an experiment's film holds it at
// the case's plate_origin with the case's box size; a box with ramps ([field.ramps]) has it centred; else it
// is the box. nullopt for a box without walls or ramps (no edges).
struct Plate {
  double x0 = 0.0, y0 = 0.0, x1 = 0.0, y1 = 0.0;
};
std::optional<Plate> plate_of(const core::Case& c);

// When the disks first reach the flat plate's edges, since the impact (target units): the start of regime II
// (paper Fig. 7: "just before t ~ 1.0 s, the particles hit the boundaries of the plate and begin a slow
// decay"). Simulation: the first frame after the impact in which a disk's rim is within 5 % of its radius of
// an edge, or past it (onto a ramp). PIV: the first frame pair after the impact with a window at least half
// as full as the pair's fullest window whose centre lies within one grid step of an edge, or past it. nullopt
// when the data never reach an edge; throws InputError when the source is missing or has no positions (no
// frames, no PIV grid).
std::optional<double> edge_time(const RunData& run, const core::TargetSpec& target, const EnergyCurve& curve);

// Seconds or tau: a time of the source's clock converted to the target's units (and back).
double to_target_time(const RunData& run, const core::TargetSpec& target, double reduced_time);

}  // namespace gb::compare
