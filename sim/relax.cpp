// SPDX-License-Identifier: MIT
#include "sim/relax.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <optional>

#include "core/error.hpp"
#include "sim/neighbor/neighbor_list.hpp"
#include "sim/state.hpp"

namespace gb::sim {

namespace {

constexpr double round_off = 1e-10;  // sigma: overlaps within this of max_overlap count as resolved
constexpr double skin = 0.5;         // sigma: pairs within R_i + R_j + skin are candidates

RelaxResult relax(core::InitialConditions& ic, double max_overlap, const std::optional<core::BoxSpec>& box,
                  int max_iterations) {
  GB_ASSERT(max_overlap >= 0.0 && std::isfinite(max_overlap), "max_overlap = {}", max_overlap);
  RelaxResult out;
  out.before = overlap_report(ic);
  State s = State::from_initial(ic);
  const bool walls = box && box->walls == core::Walls::specular;
  NeighborList list(skin);
  list.build(s);
  double* x = s.x.data();
  double* y = s.y.data();
  const double* rad = s.radius.data();
  const double limit = max_overlap + round_off;
  while (out.iterations < max_iterations) {
    ++out.iterations;
    bool moved = false;
    for (std::size_t i = 0; i < s.size(); ++i) {
      for (auto k = list.start()[i]; k < list.start()[i + 1]; ++k) {
        const std::size_t j = list.neighbors()[k];
        const double dx = x[i] - x[j], dy = y[i] - y[j];
        const double r = std::hypot(dx, dy);
        const double xi = rad[i] + rad[j] - r;
        if (xi <= limit) continue;
        // Coincident centres have no line of centres: separate them along x.
        const double nx = r > 0.0 ? dx / r : 1.0, ny = r > 0.0 ? dy / r : 0.0;
        const double half = 0.5 * (xi - max_overlap);
        x[i] += half * nx;
        y[i] += half * ny;
        x[j] -= half * nx;
        y[j] -= half * ny;
        moved = true;
      }
    }
    if (walls) {
      for (std::size_t i = 0; i < s.size(); ++i) {
        const double r = rad[i];
        const double cx = std::clamp(x[i], r, box->width - r), cy = std::clamp(y[i], r, box->height - r);
        if (cx != x[i] || cy != y[i]) {
          x[i] = cx;
          y[i] = cy;
          moved = true;
        }
      }
    }
    if (!moved) {
      out.converged = true;
      break;
    }
    if (list.needs_rebuild(s)) list.build(s);
  }
  double sum2 = 0.0;
  for (std::size_t i = 0; i < s.size(); ++i) {
    const double d = std::hypot(x[i] - ic.x[i], y[i] - ic.y[i]);
    if (d > 0.0) ++out.moved;
    sum2 += d * d;
    out.max_displacement = std::max(out.max_displacement, d);
    ic.x[i] = x[i];
    ic.y[i] = y[i];
  }
  out.rms_displacement = ic.size() > 0 ? std::sqrt(sum2 / static_cast<double>(ic.size())) : 0.0;
  out.after = overlap_report(ic);
  return out;
}

}  // namespace

double hertz_energy(double xi) {
  return xi > 0.0 ? 0.4 * std::pow(0.5 * xi, 2.5) : 0.0;
}

OverlapReport overlap_report(const core::InitialConditions& ic) {
  OverlapReport rep;
  const State s = State::from_initial(ic);
  for (std::size_t i = 0; i < s.size(); ++i)
    rep.kinetic_energy += 0.5 * s.mass[i] * (s.vx[i] * s.vx[i] + s.vy[i] * s.vy[i]);
  NeighborList list(0.0);
  list.build(s);
  for (std::size_t i = 0; i < s.size(); ++i) {
    for (auto k = list.start()[i]; k < list.start()[i + 1]; ++k) {
      const std::size_t j = list.neighbors()[k];
      const double xi = s.radius[i] + s.radius[j] - std::hypot(s.x[i] - s.x[j], s.y[i] - s.y[j]);
      if (xi <= 0.0) continue;
      ++rep.pairs;
      rep.max_overlap = std::max(rep.max_overlap, xi);
      rep.elastic_energy += hertz_energy(xi);
    }
  }
  if (rep.kinetic_energy > 0.0) {
    rep.energy_fraction = rep.elastic_energy / rep.kinetic_energy;
  } else {
    rep.energy_fraction = rep.elastic_energy > 0.0 ? std::numeric_limits<double>::infinity() : 0.0;
  }
  return rep;
}

RelaxResult relax_overlaps(core::InitialConditions& ic, double max_overlap, const core::BoxSpec& box,
                           int max_iterations) {
  return relax(ic, max_overlap, box, max_iterations);
}

RelaxResult relax_overlaps(core::InitialConditions& ic, double max_overlap, int max_iterations) {
  return relax(ic, max_overlap, std::nullopt, max_iterations);
}

}  // namespace gb::sim
