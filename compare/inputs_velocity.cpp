// SPDX-License-Identifier: MIT
// The velocity inputs of compare/inputs.hpp: the reference speed v0 and the samples of one velocity component
// at a time since the impact (paper Sec. III F, Fig. 8: "all velocities are normalized by v0").
#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <string>

#include "compare/inputs.hpp"
#include "core/error.hpp"

namespace gb::compare {

namespace {

bool physical(const core::TargetSpec& target) {
  return target.units == core::Units::System::physical;
}

std::string_view time_unit(const core::TargetSpec& target) {
  return physical(target) ? "s" : "tau";
}

// The index of the element of `times` (target units) nearest `wanted`. Throws when `wanted` lies before the
// first or after the last recorded time by more than the spacing of the two first (last) ones: a run too
// short for the requested time must not silently score its last frame.
std::size_t nearest(const std::vector<double>& times, double wanted, const core::TargetSpec& target,
                    std::string_view what, double t_impact) {
  GB_ASSERT(!times.empty(), "nearest() of no {}", what);
  std::size_t best = 0;
  for (std::size_t i = 1; i < times.size(); ++i) {
    if (std::abs(times[i] - wanted) < std::abs(times[best] - wanted)) best = i;
  }
  if (times.size() > 1) {
    std::vector<double> sorted = times;
    std::sort(sorted.begin(), sorted.end());
    const std::size_t n = sorted.size();
    const double lo = sorted[0], hi = sorted[n - 1];
    if (wanted < lo - (sorted[1] - lo) || wanted > hi + (hi - sorted[n - 2])) {
      throw InputError(fmt::format(
          "{}: time = {:g} {} since the impact: outside the {} recorded ({:g} to {:g} {} since the impact)",
          target.label(), wanted - t_impact, time_unit(target), what, lo - t_impact, hi - t_impact,
          time_unit(target)));
    }
  }
  return best;
}

// A target of `source` in reduced units, for the impact of reference_speed() (which has no target).
core::TargetSpec reduced_target(core::TargetSource source) {
  core::TargetSpec t;
  t.metric = "reference_speed";
  t.source = source;
  t.units = core::Units::System::reduced;
  return t;
}

// The impact (compare/inputs.hpp) for reference_speed(), whose errors name the run rather than a target.
double impact_of(const RunData& run, const core::TargetSpec& t) {
  try {
    return energy_curve(run, t).t_impact;
  } catch (const InputError& e) {
    throw InputError(
        fmt::format("{}: no clusters' v0, so v0 is the RMS speed at the impact, and the impact is "
                    "not defined: {}",
                    run.dir.string(), e.what()));
  }
}

}  // namespace

double reference_speed(const RunData& run) {
  const core::Case& c = run.resolved;
  if (c.initial.source == core::InitialSource::clusters && c.initial.clusters.v0 > 0.0) {
    return c.initial.clusters.v0;
  }
  // No clusters: the RMS speed sqrt(<|v|^2>) at the impact, in sigma/tau.
  if (run.sim && !run.sim->frames.empty()) {
    const core::TargetSpec t = reduced_target(core::TargetSource::simulation);
    const double t_impact = impact_of(run, t);
    std::vector<double> times;
    for (const auto& f : run.sim->frames)
      times.push_back(f.t);
    const SimFrame& f = run.sim->frames[nearest(times, t_impact, t, "frames", t_impact)];
    double sum = 0.0;
    for (std::size_t i = 0; i < f.vx.size(); ++i)
      sum += f.vx[i] * f.vx[i] + f.vy[i] * f.vy[i];
    if (f.vx.empty() || !(sum > 0.0)) {
      throw InputError(
          fmt::format("{}: no clusters' v0, and the frame at the impact (t = {:g} tau) has no "
                      "moving disk: no reference speed",
                      run.dir.string(), f.t));
    }
    return std::sqrt(sum / static_cast<double>(f.vx.size()));
  }
  if (run.piv && !run.piv->fields.empty()) {
    const core::TargetSpec t = reduced_target(core::TargetSource::piv);
    const double t_impact = impact_of(run, t);  // tau
    std::vector<double> times;
    for (const auto& f : run.piv->fields)
      times.push_back(f.t / c.units.tau_s());
    const PivField& f = run.piv->fields[nearest(times, t_impact, t, "PIV pairs", t_impact)];
    // Mass-weighted, as PIV's E_T (piv/piv_run.hpp): sqrt(sum m |u|^2 / sum m), cm/s -> sigma/tau.
    double sum = 0.0, mass = 0.0;
    for (std::size_t i = 0; i < f.u.size(); ++i) {
      sum += f.mass[i] * (f.u[i] * f.u[i] + f.v[i] * f.v[i]);
      mass += f.mass[i];
    }
    if (!(mass > 0.0) || !(sum > 0.0)) {
      throw InputError(
          fmt::format("{}: no clusters' v0, and the PIV pair at the impact (t = {:g} s) has no "
                      "moving mass: no reference speed",
                      run.dir.string(), f.t));
    }
    return std::sqrt(sum / mass) / c.units.sound_speed_cm_s;
  }
  throw InputError(
      fmt::format("{}: no clusters' v0, and neither frames nor PIV fields to measure the RMS "
                  "speed at the impact: no reference speed",
                  run.dir.string()));
}

fits::Samples velocity_samples(const RunData& run, const core::TargetSpec& target, double time,
                               char component, double* actual_time) {
  if (component != 'x' && component != 'y') {
    throw InputError(fmt::format("{}: component '{}': expected 'x' or 'y'", target.label(), component));
  }
  const bool is_sim = target.source == core::TargetSource::simulation;
  if (is_sim && (!run.sim || run.sim->frames.empty())) {
    throw InputError(fmt::format("{}: source = \"simulation\": the run has {} (set run.frame_interval > 0)",
                                 target.label(), run.sim ? "no frames" : "no trajectory.h5"));
  }
  if (!is_sim && (!run.piv || run.piv->fields.empty())) {
    throw InputError(fmt::format("{}: source = \"piv\": the run has {}", target.label(),
                                 run.piv ? "no PIV fields in piv.h5" : "no PIV data (piv.h5)"));
  }
  double v0 = 0.0;  // sigma/tau
  try {
    v0 = reference_speed(run);
  } catch (const InputError& e) {
    throw InputError(fmt::format("{}: {}", target.label(), e.what()));
  }
  if (!(v0 > 0.0) || !std::isfinite(v0)) {
    throw InputError(fmt::format("{}: reference speed v0 = {}: expected > 0", target.label(), v0));
  }
  const double t_impact = energy_curve(run, target).t_impact;  // target units, the source's clock
  const double wanted = t_impact + time;
  const double tau_s = run.resolved.units.tau_s();
  const std::string unit(time_unit(target));

  fits::Samples s;
  std::vector<double> times;
  if (is_sim) {
    // Frames are in tau; a physical target speaks seconds.
    for (const auto& f : run.sim->frames)
      times.push_back(physical(target) ? f.t * tau_s : f.t);
    const std::size_t k = nearest(times, wanted, target, "frames", t_impact);
    const SimFrame& f = run.sim->frames[k];
    const std::vector<double>& vel = component == 'x' ? f.vx : f.vy;
    s.v.reserve(vel.size());
    for (const double v : vel)
      s.v.push_back(v / v0);
    s.source = fmt::format("{}: simulation v{} at t = {:g} {} since the impact", target.label(), component,
                           times[k] - t_impact, unit);
    if (actual_time != nullptr) *actual_time = times[k] - t_impact;
  } else {
    // Pairs are in s; v0 in cm/s is v0 (sigma/tau) times c (cm/s).
    for (const auto& f : run.piv->fields)
      times.push_back(physical(target) ? f.t : f.t / tau_s);
    const std::size_t k = nearest(times, wanted, target, "PIV pairs", t_impact);
    const PivField& f = run.piv->fields[k];
    const std::vector<double>& vel = component == 'x' ? f.u : f.v;
    if (f.mass.size() != vel.size()) {
      throw InputError(fmt::format("{}: PIV pair at t = {:g} s: {} vectors but {} masses", target.label(),
                                   f.t, vel.size(), f.mass.size()));
    }
    const double v0_cm_s = v0 * run.resolved.units.sound_speed_cm_s;
    s.v.reserve(vel.size());
    for (const double v : vel)
      s.v.push_back(v / v0_cm_s);
    s.w = f.mass;
    s.source = fmt::format("{}: PIV v{} at t = {:g} {} since the impact", target.label(), component,
                           times[k] - t_impact, unit);
    if (actual_time != nullptr) *actual_time = times[k] - t_impact;
  }
  if (s.v.empty()) throw InputError(fmt::format("{}: no velocity samples", s.source));
  fits::validate(s);
  return s;
}

}  // namespace gb::compare
