// SPDX-License-Identifier: MIT
#include "sim/scene.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <numeric>
#include <random>
#include <unordered_map>

#include "core/error.hpp"
#include "sim/neighbor/neighbor_list.hpp"
#include "sim/state.hpp"

namespace gb::sim {

namespace {

constexpr double phi_hex = 0.9068996821171089;  // pi / sqrt(12)
constexpr double phi_rsa = 0.547;               // random sequential addition of disks jams near here

using core::ClusterShape;
using core::Packing;

// A cluster's outline in its own frame. Ellipse: centred at the origin. Half ellipse: flat side on x = 0,
// the round side towards +x (towards the other cluster for the left one).
struct Shape {
  ClusterShape kind = ClusterShape::circle;
  double ax = 0.0, ay = 0.0;
  bool half() const { return kind == ClusterShape::half_disk; }
  double area() const { return (half() ? 0.5 : 1.0) * M_PI * ax * ay; }
  double metric(double x, double y) const {  // <= 1 inside
    if (half() && x < 0.0) return std::numeric_limits<double>::infinity();
    return std::hypot(x / ax, y / ay);
  }
};

Shape shape_for(const core::ClusterSpec& c) {
  Shape s;
  s.kind = c.shape;
  if (c.n > 0) {
    const double area = c.n * M_PI / c.phi0;
    const double ab = area / (s.half() ? 0.5 * M_PI : M_PI);  // ax * ay
    s.ay = std::sqrt(ab / c.aspect);
    s.ax = c.aspect * s.ay;
  } else {
    s.ax = c.semi_axis_x;
    s.ay = c.semi_axis_y;
  }
  return s;
}

struct Point {
  double x, y;
};

// Triangular lattice of spacing d around the origin, sorted by the shape's metric (ties by y, then x).
std::vector<Point> lattice_sites(const Shape& shape, double d) {
  const double row = d * std::sqrt(3.0) / 2.0;
  const double reach_x = 1.5 * shape.ax + 2.0 * d, reach_y = 1.5 * shape.ay + 2.0 * d;
  const auto rows = static_cast<long>(std::ceil(reach_y / row));
  const auto cols = static_cast<long>(std::ceil(reach_x / d));
  std::vector<Point> sites;
  for (long r = -rows; r <= rows; ++r) {
    const double shift = (r % 2 != 0) ? 0.5 * d : 0.0;
    for (long c = -cols; c <= cols; ++c) {
      const Point p{static_cast<double>(c) * d + shift, static_cast<double>(r) * row};
      if (shape.metric(p.x, p.y) <= 1.5) sites.push_back(p);
    }
  }
  std::sort(sites.begin(), sites.end(), [&](const Point& a, const Point& b) {
    const double ma = shape.metric(a.x, a.y), mb = shape.metric(b.x, b.y);
    if (ma != mb) return ma < mb;
    return a.y != b.y ? a.y < b.y : a.x < b.x;
  });
  return sites;
}

std::vector<Point> take_sites(const Shape& shape, std::vector<Point> sites, std::size_t count) {
  if (count == 0) {
    std::erase_if(sites, [&](const Point& p) { return shape.metric(p.x, p.y) > 1.0; });
    return sites;
  }
  GB_ASSERT(sites.size() >= count, "lattice too small: {} sites for {}", sites.size(), count);
  sites.resize(count);
  return sites;
}

std::vector<Point> random_sequential(const Shape& shape, std::size_t count, std::mt19937_64& rng,
                                     const core::ClusterSpec& c) {
  std::uniform_real_distribution<double> ux(shape.half() ? 0.0 : -shape.ax, shape.ax),
      uy(-shape.ay, shape.ay);
  std::vector<Point> placed;
  std::unordered_map<long long, std::vector<std::size_t>> grid;  // cells of size 2 sigma
  const auto key = [](long cx, long cy) { return (static_cast<long long>(cx) << 32) ^ (cy & 0xffffffffLL); };
  const std::size_t max_attempts = 5000 * count + 100000;
  for (std::size_t attempt = 0; attempt < max_attempts && placed.size() < count; ++attempt) {
    const Point p{ux(rng), uy(rng)};
    if (shape.metric(p.x, p.y) > 1.0) continue;
    const auto cx = static_cast<long>(std::floor(p.x / 2.0)), cy = static_cast<long>(std::floor(p.y / 2.0));
    bool free = true;
    for (long ox = -1; ox <= 1 && free; ++ox) {
      for (long oy = -1; oy <= 1 && free; ++oy) {
        const auto it = grid.find(key(cx + ox, cy + oy));
        if (it == grid.end()) continue;
        for (auto k : it->second) {
          if (std::hypot(placed[k].x - p.x, placed[k].y - p.y) < 2.0) {
            free = false;
            break;
          }
        }
      }
    }
    if (!free) continue;
    grid[key(cx, cy)].push_back(placed.size());
    placed.push_back(p);
  }
  if (placed.size() < count) {
    throw InputError(
        fmt::format("initial.clusters: random_sequential placed only {} of {} disks at phi0 = {}: random "
                    "sequential addition "
                    "jams near phi = {}; lower phi0 or use packing = \"hex_expanded\"",
                    placed.size(), count, c.phi0, phi_rsa));
  }
  return placed;
}

std::vector<Point> cluster_sites(const core::ClusterSpec& c, const Shape& shape) {
  std::mt19937_64 rng(c.seed);
  const auto wanted = static_cast<std::size_t>(c.n);  // 0: fill the semi-axes
  switch (c.packing) {
    case Packing::hex_expanded: {
      const double d = 2.0 * std::sqrt(phi_hex / c.phi0);
      auto sites = take_sites(shape, lattice_sites(shape, d), wanted);
      if (c.jitter > 0.0) {
        const double reach = c.jitter * 0.5 * (d - 2.0);
        std::uniform_real_distribution<double> u(0.0, 1.0);
        for (auto& p : sites) {
          const double rho = reach * std::sqrt(u(rng)), phi = 2.0 * M_PI * u(rng);
          p.x += rho * std::cos(phi);
          p.y += rho * std::sin(phi);
        }
      }
      return sites;
    }
    case Packing::hex_vacancies: {
      const double keep = c.phi0 / phi_hex;
      const std::size_t n_sites =
          wanted > 0 ? static_cast<std::size_t>(std::llround(static_cast<double>(wanted) / keep)) : 0;
      auto sites = take_sites(shape, lattice_sites(shape, 2.0), std::max(n_sites, wanted));
      const std::size_t n_keep =
          wanted > 0 ? wanted
                     : static_cast<std::size_t>(std::llround(keep * static_cast<double>(sites.size())));
      std::vector<std::size_t> order(sites.size());
      std::iota(order.begin(), order.end(), std::size_t{0});
      std::shuffle(order.begin(), order.end(), rng);
      order.resize(n_keep);
      std::sort(order.begin(), order.end());
      std::vector<Point> kept;
      for (auto k : order)
        kept.push_back(sites[k]);
      return kept;
    }
    case Packing::random_sequential: {
      if (c.phi0 > phi_rsa) {
        throw InputError(
            fmt::format("initial.clusters.phi0 = {}: random_sequential cannot exceed about {} (its jamming "
                        "limit); lower phi0 or "
                        "use packing = \"hex_expanded\"",
                        c.phi0, phi_rsa));
      }
      const std::size_t count =
          wanted > 0 ? wanted : static_cast<std::size_t>(std::llround(c.phi0 * shape.area() / M_PI));
      return random_sequential(shape, count, rng, c);
    }
  }
  return {};
}

// The shift s along x that puts the mirrored cluster `right` at surface distance `gap` from `left`:
// s = max over pairs with |dy| < D of x_i - x_j + sqrt(D^2 - dy^2), D = 2 sigma + gap.
double contact_shift(const std::vector<Point>& left, const std::vector<Point>& right, double gap) {
  const double D = 2.0 + gap;
  double s = -std::numeric_limits<double>::infinity();
  // Left disks binned by y, each bin sorted by descending x so that the scan can stop early.
  std::unordered_map<long, std::vector<Point>> pts;
  for (const auto& p : left)
    pts[static_cast<long>(std::floor(p.y / D))].push_back(p);
  for (auto& [k, ps] : pts)
    std::sort(ps.begin(), ps.end(), [](const Point& a, const Point& b) { return a.x > b.x; });
  for (const auto& q : right) {
    const long b = static_cast<long>(std::floor(q.y / D));
    for (long o = b - 1; o <= b + 1; ++o) {
      const auto it = pts.find(o);
      if (it == pts.end()) continue;
      for (const auto& p : it->second) {
        if (p.x + D - q.x <= s) break;
        const double dy = p.y - q.y;
        if (std::abs(dy) >= D) continue;
        s = std::max(s, p.x - q.x + std::sqrt(D * D - dy * dy));
      }
    }
  }
  GB_ASSERT(std::isfinite(s), "the two clusters share no rows");
  return s;
}

// The area fraction of unit disks centred at `pts`, measured on the convex hull of the centres:
//   phi = (2 N - h - 2) (pi/2) sigma^2 / A_hull
// with N centres, h of them on the hull's boundary (vertices and centres on its edges). Any triangulation of
// the centres (all of them vertices) has 2 N - h - 2 triangles, and each holds the sectors of its three
// disks, whose angles add up to pi: pi/2 sigma^2 per triangle, as long as no disk reaches across the edge
// opposite its centre (neighbours at least sqrt(3) sigma from the hull's edges: lattices, touching or not).
// For a triangular lattice of spacing d this is the lattice's own fraction 2 pi sigma^2 / (sqrt(3) d^2),
// whatever the hull's shape; the hull stays inside the cluster, so the ragged rim does not enter.
double hull_area_fraction(std::vector<Point> pts) {
  const std::size_t n = pts.size();
  if (n < 3) return 0.0;
  std::sort(pts.begin(), pts.end(),
            [](const Point& a, const Point& b) { return a.x != b.x ? a.x < b.x : a.y < b.y; });
  const auto cross = [](const Point& o, const Point& a, const Point& b) {
    return (a.x - o.x) * (b.y - o.y) - (a.y - o.y) * (b.x - o.x);
  };
  std::vector<Point> hull(2 * n);  // Andrew's monotone chain, counter-clockwise, collinear points dropped
  std::size_t k = 0;
  for (std::size_t i = 0; i < n; ++i) {
    while (k >= 2 && cross(hull[k - 2], hull[k - 1], pts[i]) <= 0.0)
      --k;
    hull[k++] = pts[i];
  }
  for (std::size_t i = n - 1, lower = k + 1; i-- > 0;) {
    while (k >= lower && cross(hull[k - 2], hull[k - 1], pts[i]) <= 0.0)
      --k;
    hull[k++] = pts[i];
  }
  hull.resize(k - 1);
  const std::size_t m = hull.size();
  if (m < 3) return 0.0;
  double area2 = 0.0;  // twice the hull's area (shoelace)
  for (std::size_t i = 0; i < m; ++i) {
    const Point& a = hull[i];
    const Point& b = hull[(i + 1) % m];
    area2 += a.x * b.y - b.x * a.y;
  }
  // Centres on the boundary: within 1e-9 sigma of an edge (lattice rows along an edge are collinear up to
  // round-off).
  std::size_t h = 0;
  for (const auto& p : pts) {
    for (std::size_t i = 0; i < m; ++i) {
      const Point& a = hull[i];
      const Point& b = hull[(i + 1) % m];
      const double len = std::hypot(b.x - a.x, b.y - a.y);
      const double t = ((p.x - a.x) * (b.x - a.x) + (p.y - a.y) * (b.y - a.y)) / (len * len);
      if (t >= -1e-12 && t <= 1.0 + 1e-12 && std::abs(cross(a, b, p)) / len < 1e-9) {
        ++h;
        break;
      }
    }
  }
  return (2.0 * static_cast<double>(n) - static_cast<double>(h) - 2.0) * 0.5 * M_PI / (0.5 * area2);
}

}  // namespace

core::InitialConditions generate_clusters(const core::ClusterSpec& c, const core::BoxSpec& box,
                                          SceneReport* report) {
  const Shape shape = shape_for(c);
  const std::vector<Point> left = cluster_sites(c, shape);
  std::vector<Point> right;
  right.reserve(left.size());
  for (const auto& p : left)
    right.push_back({-p.x, p.y});
  const double s = contact_shift(left, right, c.gap);
  for (auto& p : right)
    p.x += s;

  double xmin = std::numeric_limits<double>::infinity(), xmax = -xmin, ymin = xmin, ymax = -xmin;
  double lxmin = xmin, lxmax = -xmin;
  const std::vector<Point>* const clusters[] = {&left, &right};
  for (const auto* cluster : clusters) {
    for (const auto& p : *cluster) {
      xmin = std::min(xmin, p.x - 1.0);
      xmax = std::max(xmax, p.x + 1.0);
      ymin = std::min(ymin, p.y - 1.0);
      ymax = std::max(ymax, p.y + 1.0);
    }
  }
  for (const auto& p : left) {
    lxmin = std::min(lxmin, p.x - 1.0);
    lxmax = std::max(lxmax, p.x + 1.0);
  }
  const double ox = 0.5 * box.width - 0.5 * (xmin + xmax);
  const double oy = 0.5 * box.height - 0.5 * (ymin + ymax);

  core::InitialConditions ic;
  std::int64_t id = 0;
  for (const auto& p : left)
    ic.push_back(id++, p.x + ox, p.y + oy, c.v0, 0.0, 0.0, 1.0);
  for (const auto& p : right)
    ic.push_back(id++, p.x + ox, p.y + oy, -c.v0, 0.0, 0.0, 1.0);
  if (report != nullptr) {
    report->n = ic.size();
    report->phi0 = hull_area_fraction(left);
    report->smallest_gap = smallest_gap(ic);
    report->cluster_width = lxmax - lxmin;
    report->cluster_height = ymax - ymin;
  }
  return ic;
}

double smallest_gap(const core::InitialConditions& ic) {
  if (ic.size() < 2) return std::numeric_limits<double>::infinity();
  const State s = State::from_initial(ic);
  NeighborList list(2.0);
  list.build(s);
  double gap = std::numeric_limits<double>::infinity();
  for (std::size_t i = 0; i < s.size(); ++i) {
    for (auto k = list.start()[i]; k < list.start()[i + 1]; ++k) {
      const auto j = list.neighbors()[k];
      gap = std::min(gap, std::hypot(s.x[i] - s.x[j], s.y[i] - s.y[j]) - s.radius[i] - s.radius[j]);
    }
  }
  return gap;
}

void check_initial(const core::InitialConditions& ic, const core::BoxSpec& box, double max_overlap,
                   const std::string& where) {
  if (box.walls == core::Walls::specular) {
    for (std::size_t i = 0; i < ic.size(); ++i) {
      const double r = ic.radius[i];
      if (ic.x[i] - r < 0.0 || ic.x[i] + r > box.width || ic.y[i] - r < 0.0 || ic.y[i] + r > box.height) {
        throw InputError(
            fmt::format("{}: disk {} at ({:.6g}, {:.6g}) with radius {:.6g} lies outside the box [0, {:.6g}] "
                        "x [0, {:.6g}] "
                        "(sigma); enlarge box.width/box.height or move the disks",
                        where, ic.id[i], ic.x[i], ic.y[i], r, box.width, box.height));
      }
    }
  }
  const State s = State::from_initial(ic);
  NeighborList list(0.0);
  try {
    list.build(s);
  } catch (const NumericalError& e) {
    // Disks too far apart for the cell grid (or not finite): the initial state is input, so exit 2.
    throw InputError(fmt::format("{}: {}", where, e.what()));
  }
  for (std::size_t i = 0; i < s.size(); ++i) {
    for (auto k = list.start()[i]; k < list.start()[i + 1]; ++k) {
      const auto j = list.neighbors()[k];
      const double overlap = s.radius[i] + s.radius[j] - std::hypot(s.x[i] - s.x[j], s.y[i] - s.y[j]);
      if (overlap > max_overlap) {
        throw InputError(
            fmt::format("{}: disks {} and {} overlap by {:.6g} sigma, more than "
                        "initial.max_overlap = {:.6g}",
                        where, ic.id[i], ic.id[j], overlap, max_overlap));
      }
    }
  }
}

}  // namespace gb::sim
