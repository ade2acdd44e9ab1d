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

// Seconds or tau: a time of the source's clock converted to the target's units (and back).
double to_target_time(const RunData& run, const core::TargetSpec& target, double reduced_time);

}  // namespace gb::compare
