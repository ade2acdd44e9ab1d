// SPDX-License-Identifier: MIT
#include "sim/apparatus.hpp"

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <limits>
#include <random>

#include "core/error.hpp"
#include "sim/field.hpp"

namespace gb::sim {

namespace {

struct Site {
  long k, j;         // row (across the ramp) and place in the row (along the edge)
  std::int64_t key;  // 4 |site|^2 / d^2
};

// The n lattice sites of the half-disk, as (u, w) in units of the spacing d.
std::vector<std::pair<double, double>> half_disk_sites(int n) {
  // A half-disk of n sites at the lattice's density 2/(sqrt(3) d^2) has radius d sqrt(sqrt(3) n / pi); the
  // margin of 3 rows and columns keeps every site of the next shells as candidates.
  const double radius = std::sqrt(std::sqrt(3.0) * n / M_PI) + 3.0;
  const auto rows = static_cast<long>(std::ceil(radius / (std::sqrt(3.0) / 2.0)));
  const auto cols = static_cast<long>(std::ceil(radius)) + 1;
  std::vector<Site> sites;
  for (long k = 0; k <= rows; ++k) {
    for (long j = -cols; j <= cols; ++j) {
      const std::int64_t a = 2 * j + (k % 2);
      sites.push_back({k, j, a * a + 3 * k * k});
    }
  }
  std::sort(sites.begin(), sites.end(), [](const Site& a, const Site& b) {
    if (a.key != b.key) return a.key < b.key;
    return a.k != b.k ? a.k < b.k : a.j < b.j;
  });
  GB_ASSERT(sites.size() >= static_cast<std::size_t>(n), "{} sites for {} disks", sites.size(), n);
  std::vector<std::pair<double, double>> out;
  for (int i = 0; i < n; ++i) {
    const auto& s = sites[static_cast<std::size_t>(i)];
    out.emplace_back(static_cast<double>(s.k) * std::sqrt(3.0) / 2.0,
                     static_cast<double>(s.j) + 0.5 * static_cast<double>(s.k % 2));
  }
  return out;
}

}  // namespace

core::InitialConditions generate_release(const std::vector<core::ReleaseClusterSpec>& clusters,
                                         const core::BoxSpec& box, const core::FieldSpec& field,
                                         const std::string& where, SceneReport* report) {
  if (!field.enabled || !field.ramps.enabled) {
    throw InputError(fmt::format("{}: initial.source = \"release\" needs [field.ramps]", where));
  }
  const Field f = Field::from_case(field, box);
  const double cx = 0.5 * box.width, cy = 0.5 * box.height;
  core::InitialConditions ic;
  std::int64_t id = 0;
  for (std::size_t c = 0; c < clusters.size(); ++c) {
    const auto& spec = clusters[c];
    const std::string name = fmt::format("{}:{}: initial.release.cluster[{}] (side = \"{}\", n = {})", where,
                                         spec.line, c + 1, core::to_string(spec.side), spec.n);
    const double d = 2.0 * (1.0 + spec.gap);
    const auto sites = half_disk_sites(spec.n);
    double u_max = 0.0;
    for (const auto& [u, w] : sites)
      u_max = std::max(u_max, u * d);
    std::mt19937_64 rng(spec.seed);
    std::uniform_real_distribution<double> radius_of(1.0 - spec.radius_spread, 1.0);
    double xmin = std::numeric_limits<double>::infinity(), xmax = -xmin, ymin = xmin, ymax = -xmin;
    for (const auto& [u_site, w_site] : sites) {
      const double beyond = spec.up_slope + (u_max - u_site * d);  // outward from the plate's edge
      const double along = spec.offset + w_site * d;
      double x = 0.0, y = 0.0;
      switch (spec.side) {
        case core::RampSide::left:
          x = f.x_lo - beyond, y = cy + along;
          break;
        case core::RampSide::right:
          x = f.x_hi + beyond, y = cy + along;
          break;
        case core::RampSide::bottom:
          x = cx + along, y = f.y_lo - beyond;
          break;
        case core::RampSide::top:
          x = cx + along, y = f.y_hi + beyond;
          break;
      }
      const double r = spec.radius_spread > 0.0 ? radius_of(rng) : 1.0;
      if (x - r < 0.0 || x + r > box.width || y - r < 0.0 || y + r > box.height) {
        throw InputError(fmt::format(
            "{}: a disk at ({:.6g}, {:.6g}) sigma lies outside the box [0, {:.6g}] x [0, {:.6g}]: lower "
            "up_slope (the cluster reaches {:.6g} sigma up the ramp, which is {:.6g} sigma wide) or offset",
            name, x, y, box.width, box.height, spec.up_slope + u_max + r,
            spec.side == core::RampSide::left || spec.side == core::RampSide::right ? f.ramp_width_x
                                                                                    : f.ramp_width_y));
      }
      const bool across_edge = spec.side == core::RampSide::left || spec.side == core::RampSide::right;
      const double t = across_edge ? y : x;
      const double t_lo = across_edge ? f.y_lo : f.x_lo, t_hi = across_edge ? f.y_hi : f.x_hi;
      if (t < t_lo || t > t_hi) {
        throw InputError(fmt::format(
            "{}: a disk at ({:.6g}, {:.6g}) sigma lies past the end of its ramp, in a corner (the ramp runs "
            "along the plate's edge from {:.6g} to {:.6g} sigma): lower n or |offset|",
            name, x, y, t_lo, t_hi));
      }
      ic.push_back(id++, x, y, 0.0, 0.0, 0.0, r);
      if (c == 0) {
        xmin = std::min(xmin, x - r);
        xmax = std::max(xmax, x + r);
        ymin = std::min(ymin, y - r);
        ymax = std::max(ymax, y + r);
      }
    }
    if (report != nullptr && c == 0) {
      report->cluster_width = xmax - xmin;
      report->cluster_height = ymax - ymin;
    }
  }
  if (report != nullptr) {
    report->n = ic.size();
    report->smallest_gap = smallest_gap(ic);
  }
  return ic;
}

}  // namespace gb::sim
