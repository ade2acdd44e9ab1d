// SPDX-License-Identifier: MIT
// Displacements past what the engine can measure are flagged (flag_out_of_range), not returned as wrong
// vectors: seeded random disk patterns (the paper's 20 px disks) shifted uniformly by a known amount, inside
// and beyond max_displacement = 25 px. Before the rule, every valid vector of a shift of 31-60 px was wrong
// by 20-90 px (it locked onto a neighbouring disk's edge, peaks of 0.9 and more, and its neighbours agreed,
// so the median test passed most of them).
#include <gtest/gtest.h>

#include <array>
#include <cmath>
#include <cstdio>
#include <opencv2/core.hpp>
#include <tuple>

#include "piv/piv.hpp"
#include "tests/piv/pattern.hpp"

namespace gb::piv {
namespace {

constexpr int frame_px = 256;
constexpr double disk_r = 10.0;       // px
constexpr double range_px = 25.0;     // max_displacement
constexpr double interior_px = 70.0;  // windows nearer the frame's edge see disks enter and leave

struct Tally {
  int with_mass = 0, right = 0, wrong = 0, out_of_range = 0;
  double worst = 0.0;   // px, the largest error of an unflagged vector
  double sum_sq = 0.0;  // px^2, of the right vectors' errors
  double rms() const { return std::sqrt(sum_sq / std::max(1, right)); }
};

// One pair: the pattern and the same pattern shifted by (sx, sy) px (image axes), 16 px windows.
Tally measure_shift(const test::Disks& d, double sx, double sy) {
  const Camera cam = test::pixel_camera(frame_px, frame_px);
  PivOptions o;
  o.window = 16;
  o.max_displacement = range_px;
  PivEngine e(frame_px, frame_px, o);
  PairField f;
  e.push(test::draw(d, cam), f);
  EXPECT_TRUE(e.push(test::draw(test::shifted(d, sx, sy), cam), f));
  Tally t;
  const Grid& g = e.grid();
  for (int r = 0; r < g.rows; ++r) {
    for (int c = 0; c < g.cols; ++c) {
      const auto k = static_cast<std::size_t>(r * g.cols + c);
      if (g.centre_x(c) < interior_px || g.centre_y(r) < interior_px ||
          g.centre_x(c) > frame_px - interior_px || g.centre_y(r) > frame_px - interior_px ||
          f.flag[k] == flag_empty)
        continue;
      ++t.with_mass;
      if (f.flag[k] == flag_out_of_range) {
        ++t.out_of_range;
        EXPECT_TRUE(std::isnan(f.dx[k]) && std::isnan(f.dy[k])) << "an out-of-range window keeps no vector";
      }
      if (f.flag[k] != flag_valid) continue;
      const double err = std::hypot(f.dx[k] - sx, f.dy[k] - sy);
      t.worst = std::max(t.worst, err);
      ++(err > 1.0 ? t.wrong : t.right);
      if (err <= 1.0) t.sum_sq += err * err;
    }
  }
  return t;
}

TEST(Range, AShiftInsideTheRangeIsMeasuredAndUnflagged) {
  const test::Disks d = test::random_disks(frame_px, frame_px, 110, disk_r, 4242u);
  // near the range's end (piv_tests' Shifts cover the small shifts)
  for (const auto& [sx, sy] : {std::pair{-24.2, 7.1}}) {
    const Tally t = measure_shift(d, sx, sy);
    ASSERT_GT(t.with_mass, 150);
    EXPECT_EQ(t.out_of_range, 0) << sx << "," << sy;
    EXPECT_GE(t.right, t.with_mass - 3) << sx << "," << sy;  // at most a stray median-test outlier
    EXPECT_LT(t.rms(), 0.05) << sx << "," << sy;             // sub-pixel accuracy (piv_tests: 0.0125 px)
    EXPECT_LT(t.worst, 0.25) << sx << "," << sy;
  }
}

TEST(Range, AShiftBeyondTheRangeGivesNoWrongVector) {
  // a dense (110 disks on 256^2 px) and a sparse (70) pattern, shifted from just past the range to 2.4 times
  // it; a right vector past max_displacement (the 27 and 28 px shifts) is flagged as well: the range is what
  // the engine promises
  for (const auto& [n, seed, shifts] :
       {std::tuple{110, 4242u, std::array{27.0, 45.0}}, {70, 99u, std::array{40.0, 60.0}}}) {
    const test::Disks d = test::random_disks(frame_px, frame_px, n, disk_r, seed);
    int flagged = 0, with_mass = 0;
    for (const double sx : shifts) {
      const double sy = 0.3 * sx;
      const Tally t = measure_shift(d, sx, sy);
      EXPECT_EQ(t.right + t.wrong, 0)
          << n << " disks, shift " << sx << "," << sy << ": worst " << t.worst << " px";
      flagged += t.out_of_range;
      with_mass += t.with_mass;
    }
    // most windows say why they have no vector: out of range (the rest: border or weak peaks)
    EXPECT_GT(flagged, 0.8 * with_mass) << n << " disks";
    std::printf("[ figures  ] %d disks, shifts %g, %g px: %d of %d windows flagged out_of_range\n", n,
                shifts[0], shifts[1], flagged, with_mass);
  }
}

}  // namespace
}  // namespace gb::piv
