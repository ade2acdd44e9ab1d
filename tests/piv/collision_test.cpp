// SPDX-License-Identifier: MIT
// PIV validation on simulated cluster collisions (issue 5): `granbench run` of a case (A = 10, mu = 0.5,
// 52 cm/s head-on), `render` at the paper's camera (12.5 px/cm, 100 frames/s), `piv` with its defaults
// (window 0.8 D = 16 px, overlap 0.5). PIV's E_T of each frame pair is compared with three energies of the
// same trajectory (m_disk cm^2/s^2):
//   E_disp  = 1/2 sum_i |x_i(t_n+1) - x_i(t_n)|^2 / dt^2: the energy of each disk's mean velocity over the
//             pair, the most any frame-pair method can see. THE REFERENCE (asserted).
//   <E_T>   = the time mean of /observables/E_T (1 ms samples) over [t_n, t_n+1]; >= E_disp (Jensen), the
//             difference being each disk's velocity variance within the 10 ms between frames (collisions
//             last microseconds), which no frame-pair method at 100 frames/s can see. Reported, held loosely.
//   E_T(mid) = /observables/E_T at the pair's midpoint. Reported.
// Cases: tests/piv/data/default_geometry (cases/default, two 80-disk clusters on the 61 cm plate at
// 1200 x 1200 px, 0.3 s) holds every pair within 10 % of E_disp after the impact (5 % before it);
// tests/piv/data/collision (two 20-disk clusters, 400 x 400 px), whose compaction is more violent, holds it
// except at most one pair (the end of its compaction, 0.87: windows straddling disks that move differently).
#include <gtest/gtest.h>
#include <unistd.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <string>
#include <vector>

#include "core/h5.hpp"
#include "core/trajectory.hpp"
#include "tests/common/run_cli.hpp"

namespace {
namespace fs = std::filesystem;
using gb::test::granbench;
using gb::test::quoted;

double interpolate(const std::vector<double>& t, const std::vector<double>& v, double x) {
  const auto it = std::lower_bound(t.begin(), t.end(), x);
  if (it == t.begin()) return v.front();
  if (it == t.end()) return v.back();
  const auto k = static_cast<std::size_t>(it - t.begin());
  const double a = (x - t[k - 1]) / (t[k] - t[k - 1]);
  return (1.0 - a) * v[k - 1] + a * v[k];
}

// Time mean of the piecewise-linear v(t) over [a, b] (the samples are not evenly spaced: the trajectory adds
// one at each frame).
double mean_over(const std::vector<double>& t, const std::vector<double>& v, double a, double b) {
  std::vector<double> knots{a};
  for (double x : t)
    if (x > a && x < b) knots.push_back(x);
  knots.push_back(b);
  double s = 0.0;
  for (std::size_t k = 0; k + 1 < knots.size(); ++k)
    s += 0.5 * (knots[k + 1] - knots[k]) * (interpolate(t, v, knots[k]) + interpolate(t, v, knots[k + 1]));
  return s / (b - a);
}

struct Limits {
  std::string size;           // render --size
  int min_before, min_after;  // pairs expected before / after the impact
  int max_after_outside_10;   // pairs after the impact allowed outside 10 % of E_disp
  double after_lo, after_hi;  // every pair after the impact: PIV / E_disp in [lo, hi]
  double mean_lo, mean_hi;    // every pair after the impact: PIV / <E_T> in [lo, hi]
};

void check_collision(const std::string& name, const Limits& lim) {
  const fs::path dir = fs::temp_directory_path() / ("gb_piv_" + name + "_" + std::to_string(::getpid()));
  fs::remove_all(dir);
  fs::create_directories(dir);
  const fs::path sim = dir / "sim", frames = dir / "frames", piv = dir / "piv.h5";
  const fs::path case_file = fs::path(GB_PIV_DATA) / name / "case.toml";
  auto r = granbench(quoted("run", case_file.string(), "--out", sim.string()));
  ASSERT_EQ(r.status, 0) << r.output;
  r = granbench(
      quoted("render", (sim / "trajectory.h5").string(), "--out", frames.string(), "--size", lim.size));
  ASSERT_EQ(r.status, 0) << r.output;
  r = granbench(quoted("piv", frames.string(), "--out", piv.string()));
  ASSERT_EQ(r.status, 0) << r.output;

  const gb::core::TrajectoryReader traj(sim / "trajectory.h5");
  const double sigma = traj.sigma_cm(), tau = sigma / traj.sound_speed_cm_s();
  for (double rad : traj.radius())
    ASSERT_EQ(rad, 1.0);  // equal disks: E in units of m_disk, as PIV's
  const auto et = traj.observable("E_T");
  std::vector<double> et_cm(et.value.size());
  for (std::size_t k = 0; k < et.value.size(); ++k)
    et_cm[k] = et.value[k] * sigma * sigma / (tau * tau);

  gb::core::h5::quiet_errors();
  auto f = gb::core::h5::open_file(piv);
  const auto time = gb::core::h5::read_doubles(f.get(), "series/time").data;
  const auto energy = gb::core::h5::read_doubles(f.get(), "series/energy").data;
  const auto mass = gb::core::h5::read_doubles(f.get(), "series/mass").data;
  ASSERT_EQ(time.size() + 1, traj.n_frames());

  int before = 0, after = 0, after_outside_10 = 0;
  std::printf("  %s\n  t (s)    E_piv    E_disp    <E_T>  E_T(mid)  piv/disp piv/<E_T> piv/mid  contact\n",
              name.c_str());
  for (std::size_t k = 0; k + 1 < traj.n_frames(); ++k) {
    const auto a = traj.frame(k), b = traj.frame(k + 1);
    const double dt = (b.time - a.time) * tau;
    double e_disp = 0.0;
    for (std::size_t i = 0; i < a.x.size(); ++i) {
      const double dx = (b.x[i] - a.x[i]) * sigma / dt, dy = (b.y[i] - a.y[i]) * sigma / dt;
      e_disp += 0.5 * (dx * dx + dy * dy);
    }
    // Impact: E_T falls below its initial value (collisions last microseconds; the 1 ms samples of
    // /observables/contacts miss most of them, the dissipated energy does not). Up to the pair's end, with
    // half an observation interval for rounded times.
    bool touched = false;
    const double slack = 0.5 * (et.time[1] - et.time[0]);
    for (std::size_t q = 0; q < et.time.size() && et.time[q] <= b.time + slack; ++q)
      touched = touched || et.value[q] < (1.0 - 1e-4) * et.value[0];
    const double e_mid = interpolate(et.time, et_cm, 0.5 * (a.time + b.time));
    const double e_mean = mean_over(et.time, et_cm, a.time, b.time);
    const double r_disp = energy[k] / e_disp, r_mean = energy[k] / e_mean, r_mid = energy[k] / e_mid;
    std::printf("  %.3f %9.1f %9.1f %9.1f %9.1f   %.3f    %.3f     %.3f    %s\n", time[k], energy[k], e_disp,
                e_mean, e_mid, r_disp, r_mean, r_mid, touched ? "yes" : "no");
    if (!touched) {
      ++before;
      EXPECT_NEAR(r_disp, 1.0, 0.05) << name << " t " << time[k];
      EXPECT_NEAR(r_mean, 1.0, 0.05) << name << " t " << time[k];
      EXPECT_NEAR(mass[k], mass[0], 0.01 * mass[0]) << name << " t " << time[k];  // no disk leaves the frame
    } else {
      ++after;
      if (std::abs(r_disp - 1.0) > 0.10) ++after_outside_10;
      EXPECT_GT(r_disp, lim.after_lo) << name << " t " << time[k];
      EXPECT_LT(r_disp, lim.after_hi) << name << " t " << time[k];
      EXPECT_GT(r_mean, lim.mean_lo) << name << " t " << time[k];
      EXPECT_LT(r_mean, lim.mean_hi) << name << " t " << time[k];
    }
  }
  EXPECT_GE(before, lim.min_before) << name;
  EXPECT_GE(after, lim.min_after) << name;
  EXPECT_LE(after_outside_10, lim.max_after_outside_10) << name;
  fs::remove_all(dir);
}

// The experiment's geometry: the two pairs of the free approach within 5 % of E_disp and <E_T>, and every pair
// after the impact within 10 % of E_disp (measured 0.916-1.047, with the clusters 1 cm apart);
// against <E_T> 0.88-1.01 (the within-pair velocity variance of the jamming front, up to -8 %).
TEST(PivValidation, EnergyOnTheExperimentGeometry) {
  check_collision("default_geometry", {"1200x1200", 2, 29, 0, 0.90, 1.10, 0.85, 1.10});
}

// Small clusters: 10 % of E_disp except at most one pair, never outside [0.85, 1.10]; against <E_T> down to
// 0.66 at the end of the compaction (E_disp is 0.76 <E_T> there).
TEST(PivValidation, EnergyOfASimulatedClusterCollision) {
  check_collision("collision", {"400x400", 3, 10, 1, 0.85, 1.10, 0.6, 1.10});
}

}  // namespace
