// SPDX-License-Identifier: MIT
// Realistic synthetic film for the detection tests: close-packed clusters moving rigidly (translation,
// rotation, each disk spinning on its own), rendered in memory with piv::render_frame and the worst
// imperfections of the brief (textured, uneven, partly transparent disks on an unevenly lit, noisy plate,
// with exposure blur), and the matching of a detection to the known state.
#pragma once

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <limits>
#include <numbers>
#include <opencv2/core.hpp>
#include <random>
#include <string>
#include <vector>

#include "piv/detect.hpp"
#include "piv/frames.hpp"
#include "piv/render.hpp"
#include "tests/piv/pattern.hpp"

namespace gb::piv::test {

class MemoryFrames final : public FrameSource {
 public:
  MemoryFrames(std::vector<cv::Mat> frames, double px_per_cm, double fps) : frames_(std::move(frames)) {
    info_.px_per_cm = px_per_cm;
    info_.fps = fps;
    path_ = "memory";
  }
  std::size_t size() const override { return frames_.size(); }
  void read(std::size_t k, cv::Mat& out) override {
    check_size(k, frames_[k].cols, frames_[k].rows);
    frames_[k].copyTo(out);
  }
  std::string frame_name(std::size_t k) const override { return "memory frame " + std::to_string(k); }

 private:
  std::vector<cv::Mat> frames_;
};

// The brief's worst film: brightness 0.3-1, opacity 0.6-1, texture 0.3 (6 spots), plate 30 + 40 ramp,
// vignette 0.2, noise 4 grey levels, 500 us exposure.
inline Imperfections worst_film(std::uint64_t seed) {
  Imperfections imp;
  imp.texture = 0.3;
  imp.texture_spots = 6;
  imp.brightness_spread = 0.7;
  imp.opacity_min = 0.6;
  imp.background = 30.0;
  imp.background_gradient = 40.0;
  imp.vignette = 0.2;
  imp.noise_sigma = 4.0;
  imp.exposure_s = 500e-6;
  imp.seed = seed;
  return imp;
}

struct RigidCluster {
  double cx = 0.0, cy = 0.0;                                // centre at t = 0, cm
  double vx = 0.0, vy = 0.0;                                // cm/s
  double omega = 0.0;                                       // rotation of the cluster, rad/s
  std::vector<double> dx, dy;                               // disk offsets from the centre at t = 0, cm
  std::vector<double> spin;                                 // each disk's own rotation, rad/s
  double t_stop = std::numeric_limits<double>::infinity();  // it stops rigidly here (its contact), s
};

// The n sites of a triangular lattice (spacing 2 r (1 + 1e-3), turned by theta) nearest to a random point
// of the unit cell: a close-packed patch whose disks touch.
inline RigidCluster hex_cluster(std::size_t n, double r, double theta, std::uint32_t seed) {
  std::mt19937 g(seed);
  std::uniform_real_distribution<double> u(0.0, 1.0), spin(-10.0, 10.0);
  const double a = 2.0 * r * (1.0 + 1e-3);
  const double ox = u(g) * a, oy = u(g) * a * std::sqrt(3.0) / 2.0;
  struct Site {
    double x, y, d;
  };
  std::vector<Site> sites;
  for (int j = -20; j <= 20; ++j) {
    for (int i = -20; i <= 20; ++i) {
      const double x = (i + 0.5 * j) * a - ox, y = j * a * std::sqrt(3.0) / 2.0 - oy;
      sites.push_back({x, y, std::hypot(x, y)});
    }
  }
  std::sort(sites.begin(), sites.end(), [](const Site& p, const Site& q) { return p.d < q.d; });
  RigidCluster c;
  const double ct = std::cos(theta), st = std::sin(theta);
  for (std::size_t k = 0; k < n; ++k) {
    c.dx.push_back(ct * sites[k].x - st * sites[k].y);
    c.dy.push_back(st * sites[k].x + ct * sites[k].y);
    c.spin.push_back(spin(g));
  }
  return c;
}

// The state at time t (physical units); a cluster stops rigidly at its t_stop, velocities 0 after.
inline Disks scene_at(const std::vector<RigidCluster>& cs, double r, double t) {
  Disks d;
  for (const RigidCluster& c : cs) {
    const bool stopped = t > c.t_stop;
    const double tt = std::min(t, c.t_stop);
    const double ca = std::cos(c.omega * tt), sa = std::sin(c.omega * tt);
    for (std::size_t i = 0; i < c.dx.size(); ++i) {
      const double ox = ca * c.dx[i] - sa * c.dy[i], oy = sa * c.dx[i] + ca * c.dy[i];
      const double vx = stopped ? 0.0 : c.vx - c.omega * oy, vy = stopped ? 0.0 : c.vy + c.omega * ox;
      d.add(c.cx + c.vx * tt + ox, c.cy + c.vy * tt + oy, r, vx, vy);
      d.angle.back() = (c.omega + c.spin[i]) * tt;
      d.omega.back() = stopped ? 0.0 : c.omega + c.spin[i];
    }
  }
  return d;
}

inline Camera paper_camera() {
  Camera cam;
  cam.px_per_cm = 12.5;
  cam.width = cam.height = 1200;
  return cam;
}

// How a detection compares with the true state: each true disk takes the nearest detected one within r;
// a detected disk taken by none is spurious (split: a spurious one within r of a true disk, i.e. a disk
// found twice), one taken twice is a merge.
struct Score {
  std::size_t truth = 0, found = 0, missed = 0, spurious = 0, split = 0, merged = 0;
  double centre_rms = 0.0, centre_max = 0.0;      // in r
  double radius_max = 0.0;                        // relative
  double velocity_max = 0.0, velocity_rms = 0.0;  // |v - v_true| / |v_true|
  double centre_ratio = 0.0;                      // RMS actual error / RMS estimated sigma (one coordinate)
  double velocity_ratio = 0.0;                    // the same for the velocity components
};

inline Score score(const Disks& truth, const DetectResult& r, double radius_cm) {
  Score s;
  s.truth = truth.size();
  s.found = r.x_cm.size();
  std::vector<int> taken(r.x_cm.size(), 0);
  double c2 = 0.0, v2 = 0.0, e2c = 0.0, s2c = 0.0, e2v = 0.0, s2v = 0.0;
  std::size_t m = 0, mv = 0;
  for (std::size_t i = 0; i < truth.size(); ++i) {
    std::size_t best = 0;
    double bd = std::numeric_limits<double>::infinity();
    for (std::size_t j = 0; j < r.x_cm.size(); ++j) {
      const double d = std::hypot(r.x_cm[j] - truth.x[i], r.y_cm[j] - truth.y[i]);
      if (d < bd) bd = d, best = j;
    }
    if (bd > radius_cm) {
      ++s.missed;
      continue;
    }
    if (taken[best]++) ++s.merged;
    ++m;
    c2 += bd * bd;
    s.centre_max = std::max(s.centre_max, bd / radius_cm);
    s.radius_max = std::max(s.radius_max, std::abs(r.radius_cm[best] - radius_cm) / radius_cm);
    e2c += 0.5 * bd * bd;
    s2c += r.centre_sigma_cm[best] * r.centre_sigma_cm[best];
    const double vt = std::hypot(truth.vx[i], truth.vy[i]);
    const double ex = r.vx_cm_s[best] - truth.vx[i], ey = r.vy_cm_s[best] - truth.vy[i];
    if (r.links[best] > 0) {
      const double e = std::hypot(ex, ey);
      s.velocity_max = std::max(s.velocity_max, e / vt);
      v2 += e * e / (vt * vt);
      e2v += 0.5 * e * e;
      s2v += r.velocity_sigma_cm_s[best] * r.velocity_sigma_cm_s[best];
      ++mv;
    }
  }
  for (std::size_t j = 0; j < taken.size(); ++j) {
    if (taken[j]) continue;
    ++s.spurious;
    for (std::size_t i = 0; i < truth.size(); ++i) {
      if (std::hypot(r.x_cm[j] - truth.x[i], r.y_cm[j] - truth.y[i]) < radius_cm) {
        ++s.split;
        break;
      }
    }
  }
  if (m) {
    s.centre_rms = std::sqrt(c2 / static_cast<double>(m)) / radius_cm;
    s.centre_ratio = std::sqrt(e2c / s2c);
  }
  if (mv) {
    s.velocity_rms = std::sqrt(v2 / static_cast<double>(mv));
    s.velocity_ratio = std::sqrt(e2v / s2v);
  }
  return s;
}

}  // namespace gb::piv::test

namespace gb::piv::test {

// The first time two disks of clusters a and b touch (|d0 + v t| = 2 r, the smaller root), s; for clusters
// that translate (omega = 0).
inline double contact_time(const RigidCluster& a, const RigidCluster& b, double r) {
  double best = std::numeric_limits<double>::infinity();
  const double vx = b.vx - a.vx, vy = b.vy - a.vy;
  for (std::size_t i = 0; i < a.dx.size(); ++i) {
    for (std::size_t j = 0; j < b.dx.size(); ++j) {
      const double dx = b.cx + b.dx[j] - a.cx - a.dx[i], dy = b.cy + b.dy[j] - a.cy - a.dy[i];
      // |d + v t|^2 = (2r)^2
      const double qa = vx * vx + vy * vy, qb = 2.0 * (dx * vx + dy * vy),
                   qc = dx * dx + dy * dy - 4.0 * r * r;
      const double disc = qb * qb - 4.0 * qa * qc;
      if (qa <= 0.0 || disc < 0.0) continue;
      const double t = (-qb - std::sqrt(disc)) / (2.0 * qa);
      if (t >= 0.0) best = std::min(best, t);
    }
  }
  return best;
}

}  // namespace gb::piv::test
