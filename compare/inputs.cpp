// SPDX-License-Identifier: MIT
// The energy curve of a run's simulation or PIV, with the time origin at the impact (compare/inputs.hpp).
// reference_speed() and velocity_samples() live in compare/inputs_velocity.cpp.
#include "compare/inputs.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <cstddef>
#include <cstdlib>
#include <optional>

#include "core/error.hpp"

namespace gb::compare {

namespace {

// Fall of a PIV pair's energy below the first pair's that marks the impact when the run has no simulation
// to time it by (compare/inputs.hpp).
constexpr double piv_impact_drop = 0.02;
// Pairs before the impact whose mean energy is PIV's E0.
constexpr std::size_t piv_e0_pairs = 3;

// The simulation's impact: the index of the last observation with no contact before the first with one, or
// 0 when the first observation already has contacts (then the impact is at t = 0). nullopt when no
// observation has a contact (or the run recorded none).
std::optional<std::size_t> sim_impact_row(const SimSeries& obs) {
  if (obs.contacts.size() != obs.t.size()) return std::nullopt;
  for (std::size_t i = 0; i < obs.contacts.size(); ++i) {
    if (obs.contacts[i] > 0.0) return i == 0 ? 0 : i - 1;
  }
  return std::nullopt;
}

// The simulation's impact time, tau, on its own clock (0 when the first observation has contacts).
std::optional<double> sim_impact_time(const SimSeries& obs) {
  const auto row = sim_impact_row(obs);
  if (!row) return std::nullopt;
  if (*row == 0 && obs.contacts[0] > 0.0) return 0.0;
  return obs.t[*row];
}

EnergyCurve simulation_curve(const RunData& run, const core::TargetSpec& target) {
  if (!run.sim) {
    throw InputError(
        fmt::format("{}: source = \"simulation\", but the run has no simulation (no trajectory.h5 in {})",
                    target.label(), run.dir.string()));
  }
  const SimSeries& obs = run.sim->obs;
  if (obs.t.empty()) {
    throw InputError(fmt::format(
        "{}: the simulation recorded no observables (trajectory.h5 /observables is empty)", target.label()));
  }
  if (obs.E_T.size() != obs.t.size() || (!obs.E_R.empty() && obs.E_R.size() != obs.t.size())) {
    throw InputError(fmt::format("{}: the simulation's observables have {} times but {} E_T and {} E_R rows",
                                 target.label(), obs.t.size(), obs.E_T.size(), obs.E_R.size()));
  }
  // A measured impact (an experiment's, carried to the model run from its measured state) is the case's;
  // E0 is then read at the last observation at or before it.
  const auto& measured = run.resolved.run.impact_time;
  std::optional<std::size_t> row;
  if (measured) {
    row = 0;
    for (std::size_t i = 0; i < obs.t.size() && obs.t[i] <= *measured; ++i)
      row = i;
  } else {
    row = sim_impact_row(obs);
  }
  if (!row) {
    throw InputError(fmt::format(
        "{}: no observation of the simulation has a contact ({} contact rows for {} times): no impact to "
        "time the energy from",
        target.label(), obs.contacts.size(), obs.t.size()));
  }
  const auto e_r = [&](std::size_t i) { return obs.E_R.empty() ? 0.0 : obs.E_R[i]; };
  EnergyCurve c;
  const double t_impact = measured ? *measured : ((*row == 0 && obs.contacts[0] > 0.0) ? 0.0 : obs.t[*row]);
  c.E0 = obs.E_T[*row] + e_r(*row);
  if (!(c.E0 > 0.0) || !std::isfinite(c.E0)) {
    throw InputError(
        fmt::format("{}: the simulation's energy at the impact (t = {} tau) is E0 = {}: expected > 0",
                    target.label(), t_impact, c.E0));
  }
  c.t_impact = to_target_time(run, target, t_impact);
  c.t.reserve(obs.t.size());
  c.E_T.reserve(obs.t.size());
  c.E_R.reserve(obs.t.size());
  for (std::size_t i = 0; i < obs.t.size(); ++i) {
    c.t.push_back(to_target_time(run, target, obs.t[i] - t_impact));
    c.E_T.push_back(obs.E_T[i] / c.E0);
    c.E_R.push_back(e_r(i) / c.E0);
  }
  return c;
}

EnergyCurve piv_curve(const RunData& run, const core::TargetSpec& target) {
  if (!run.piv) {
    throw InputError(fmt::format(
        "{}: source = \"piv\", but the run has no PIV (no piv.h5 in {}; a case films its run with [film])",
        target.label(), run.dir.string()));
  }
  const PivData& piv = *run.piv;
  if (piv.t.empty() || piv.energy.size() != piv.t.size()) {
    throw InputError(
        fmt::format("{}: the PIV has {} frame pairs and {} energies: expected as many, at least one",
                    target.label(), piv.t.size(), piv.energy.size()));
  }
  const double tau_s = run.resolved.units.tau_s();
  // The impact on the PIV's clock (s): the simulation's, when the run has one with a contact (the film is
  // rendered from the simulation's frames, on its clock), else the first pair 2 % below the first.
  std::optional<double> t_impact;
  if (run.resolved.run.impact_time) {
    t_impact = *run.resolved.run.impact_time * tau_s;  // measured (an experiment's film)
  } else if (run.sim) {
    if (const auto t_sim = sim_impact_time(run.sim->obs)) t_impact = *t_sim * tau_s;
  }
  if (!t_impact) {
    for (std::size_t j = 0; j < piv.t.size(); ++j) {
      if (piv.energy[j] < (1.0 - piv_impact_drop) * piv.energy.front()) {
        t_impact = piv.t[j];
        break;
      }
    }
  }
  if (!t_impact) {
    throw InputError(
        fmt::format("{}: the PIV energy never falls {:g} % below the first pair's ({} m_disk cm^2/s^2) and "
                    "the run has no "
                    "simulation with a contact: no impact to time the energy from",
                    target.label(), 100.0 * piv_impact_drop, piv.energy.front()));
  }
  // E0: the mean of the last (up to) piv_e0_pairs pairs that end (midpoint + half the frame interval) at or
  // before the impact: the clusters' energy as they meet (an apparatus's clusters are still speeding up on
  // the ramps earlier in the film).
  double sum = 0.0;
  std::size_t count = 0;
  for (std::size_t j = piv.t.size(); j-- > 0 && count < piv_e0_pairs;) {
    if (piv.t[j] + 0.5 * piv.frame_interval <= *t_impact) {
      sum += piv.energy[j];
      ++count;
    }
  }
  EnergyCurve c;
  c.E0 = count > 0 ? sum / static_cast<double>(count) : piv.energy.front();
  if (!(c.E0 > 0.0) || !std::isfinite(c.E0)) {
    throw InputError(
        fmt::format("{}: the PIV energy before the impact is E0 = {} m_disk cm^2/s^2: expected > 0",
                    target.label(), c.E0));
  }
  const bool reduced = target.units == core::Units::System::reduced;
  const auto to_target = [&](double seconds) { return reduced ? seconds / tau_s : seconds; };
  c.t_impact = to_target(*t_impact);
  c.t.reserve(piv.t.size());
  c.E_T.reserve(piv.t.size());
  for (std::size_t j = 0; j < piv.t.size(); ++j) {
    c.t.push_back(to_target(piv.t[j] - *t_impact));
    c.E_T.push_back(piv.energy[j] / c.E0);
  }
  return c;
}

}  // namespace

EnergyCurve energy_curve(const RunData& run, const core::TargetSpec& target) {
  return target.source == core::TargetSource::piv ? piv_curve(run, target) : simulation_curve(run, target);
}

fits::Series sigma_series(const EnergyCurve& curve) {
  fits::Series s;
  for (std::size_t i = 0; i < curve.t.size(); ++i) {
    const double sigma = 1.0 - curve.E_T[i];  // Sigma = 1 - E_T/E0, paper Sec. IV D
    if (curve.t[i] > 0.0 && sigma > 0.0) {
      s.t.push_back(curve.t[i]);
      s.y.push_back(sigma);
    }
  }
  return s;
}

std::optional<Plate> plate_of(const RunData& run) {
  const core::Case& c = run.resolved;
  const double w = c.box.width, h = c.box.height;
  if (run.film_plate) {
    const auto [x0, y0] = *run.film_plate;
    return Plate{x0, y0, x0 + w, y0 + h};
  }
  if (c.is_experiment()) {
    return Plate{c.experiment.plate_origin_x, c.experiment.plate_origin_y, c.experiment.plate_origin_x + w,
                 c.experiment.plate_origin_y + h};
  }
  if (c.field.ramps.enabled) {
    const double pw = c.field.ramps.plate_width, ph = c.field.ramps.plate_height;
    return Plate{0.5 * (w - pw), 0.5 * (h - ph), 0.5 * (w + pw), 0.5 * (h + ph)};
  }
  if (c.box.walls == core::Walls::none) return std::nullopt;
  return Plate{0.0, 0.0, w, h};
}

namespace {

// A disk's rim within this fraction of its radius of an edge has reached it (frames are 10 ms apart in the
// experiment cases, so a disk bouncing off a wall is seen near it rather than touching).
constexpr double edge_margin = 0.05;
// A PIV window at least this fraction of the pair's fullest window's mass holds a disk, not a sliver.
constexpr double edge_mass_fraction = 0.5;

// Distance from (x, y) inside the plate to its nearest edge; negative past an edge.
double inside_distance(const Plate& p, double x, double y) {
  return std::min({x - p.x0, p.x1 - x, y - p.y0, p.y1 - y});
}

}  // namespace

std::optional<double> edge_time(const RunData& run, const core::TargetSpec& target,
                                const EnergyCurve& curve) {
  const auto plate = plate_of(run);
  if (!plate) {
    throw InputError(fmt::format("{}: the box has no walls and no ramps: the plate has no edges to reach",
                                 target.label()));
  }
  if (target.source == core::TargetSource::simulation) {
    if (!run.sim || run.sim->frames.empty()) {
      throw InputError(
          fmt::format("{}: the edges' time needs the disks' positions, and the run recorded no frames "
                      "(run.frame_interval)",
                      target.label()));
    }
    const SimData& sim = *run.sim;
    for (const SimFrame& f : sim.frames) {
      const double t = to_target_time(run, target, f.t) - curve.t_impact;
      if (!(t > 0.0)) continue;
      for (std::size_t i = 0; i < f.x.size(); ++i) {
        const double r = i < sim.radius.size() ? sim.radius[i] : 1.0;
        if (inside_distance(*plate, f.x[i], f.y[i]) - r < edge_margin * r) return t;
      }
    }
    return std::nullopt;
  }
  if (!run.piv) {
    throw InputError(fmt::format("{}: source = \"piv\", but the run has no PIV (no piv.h5 in {})",
                                 target.label(), run.dir.string()));
  }
  const PivData& piv = *run.piv;
  if (!(piv.grid_step > 0.0)) {
    throw InputError(fmt::format(
        "{}: the edges' time needs the PIV windows' positions, and piv.h5 has no /grid", target.label()));
  }
  const double sigma_cm = run.resolved.units.sigma_cm;
  const Plate cm{plate->x0 * sigma_cm, plate->y0 * sigma_cm, plate->x1 * sigma_cm, plate->y1 * sigma_cm};
  const bool reduced = target.units == core::Units::System::reduced;
  const double tau_s = run.resolved.units.tau_s();
  for (std::size_t j = 0; j < piv.fields.size(); ++j) {
    const PivField& f = piv.fields[j];
    const double t = (reduced ? f.t / tau_s : f.t) - curve.t_impact;
    if (!(t > 0.0) || f.mass.empty() || f.x.size() != f.mass.size()) continue;
    const double full = *std::max_element(f.mass.begin(), f.mass.end());
    for (std::size_t k = 0; k < f.mass.size(); ++k) {
      if (f.mass[k] >= edge_mass_fraction * full && inside_distance(cm, f.x[k], f.y[k]) < piv.grid_step) {
        return t;
      }
    }
  }
  return std::nullopt;
}

double to_target_time(const RunData& run, const core::TargetSpec& target, double reduced_time) {
  return target.units == core::Units::System::physical ? reduced_time * run.resolved.units.tau_s()
                                                       : reduced_time;
}

}  // namespace gb::compare
