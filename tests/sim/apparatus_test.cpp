// SPDX-License-Identifier: MIT
// The release scene (sim/apparatus.hpp) against its geometric definition: counts, half-disks of the
// triangular lattice (the n sites nearest the flat side's middle, on the plate's side), at rest, no overlap,
// neighbours at 2 sigma (1 + gap), on their ramps; misplaced clusters are named in the error.
#include "sim/apparatus.hpp"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <set>

#include "core/error.hpp"
#include "sim/run.hpp"
#include "sim/state.hpp"

namespace gb::sim {
namespace {

using testing::HasSubstr;
using testing::ThrowsMessage;

// Box 140 x 140, plate 80 x 80: ramps 30 sigma wide, plate [30, 110]^2.
const core::BoxSpec box{140.0, 140.0, core::Walls::specular};

core::FieldSpec field() {
  core::FieldSpec f;
  f.enabled = true;
  f.g = 8.72e-9;
  f.ramps = {true, 80.0, 80.0, 8.0};
  return f;
}

core::ReleaseClusterSpec cluster(int n, core::RampSide side, double up_slope, double offset = 0.0) {
  core::ReleaseClusterSpec c;
  c.n = n;
  c.side = side;
  c.up_slope = up_slope;
  c.offset = offset;
  c.line = 7;
  return c;
}

struct P {
  double u, w;  // across the ramp from the flat side toward the plate, along the edge
};

// Checks that the points are the n sites of a triangular lattice (spacing d, rows along w, one row on u = 0)
// nearest the origin with u >= 0: every lattice neighbour of a point that is not itself a point is at least
// as far from the origin as the farthest point.
void expect_half_disk(const std::vector<P>& pts, double d) {
  double far = 0.0;
  for (const auto& p : pts) {
    EXPECT_GE(p.u, -1e-9);
    far = std::max(far, std::hypot(p.u, p.w));
  }
  const auto key = [d](double u, double w) {
    return std::pair{std::lround(u / (d * std::sqrt(3.0) / 2.0)), std::lround(2.0 * w / d)};
  };
  std::set<std::pair<long, long>> members;
  for (const auto& p : pts)
    members.insert(key(p.u, p.w));
  ASSERT_EQ(members.size(), pts.size()) << "two disks on one site";
  const double s3 = std::sqrt(3.0) / 2.0;
  const P steps[6] = {
      {0, d}, {0, -d}, {s3 * d, 0.5 * d}, {s3 * d, -0.5 * d}, {-s3 * d, 0.5 * d}, {-s3 * d, -0.5 * d}};
  int frontier = 0;
  for (const auto& p : pts) {
    for (const auto& st : steps) {
      const P q{p.u + st.u, p.w + st.w};
      if (q.u < -1e-9 || members.count(key(q.u, q.w)) != 0) continue;
      ++frontier;
      EXPECT_GE(std::hypot(q.u, q.w), far - 1e-9) << "a nearer free site at (" << q.u << ", " << q.w << ")";
    }
  }
  EXPECT_GT(frontier, 0);
  // A half-disk of n sites at the lattice's density 2 / (sqrt(3) d^2): radius d sqrt(sqrt(3) n / pi). Each
  // site stands for its hexagonal cell, so the sites on the flat line cover half a row spacing beyond it: the
  // half-disk's flat side is at u = -(sqrt(3)/4) d and its centroid 4 R / (3 pi) from there.
  const double R = d * std::sqrt(std::sqrt(3.0) * static_cast<double>(pts.size()) / M_PI);
  EXPECT_NEAR(far, R, d);
  double mu = 0.0, mw = 0.0;
  for (const auto& p : pts) {
    mu += p.u;
    mw += p.w;
  }
  mu /= static_cast<double>(pts.size());
  mw /= static_cast<double>(pts.size());
  EXPECT_NEAR(mu, 4.0 * R / (3.0 * M_PI) - std::sqrt(3.0) / 4.0 * d, 0.05 * R);
  EXPECT_NEAR(mw, 0.0, 0.5 * d);
}

TEST(Release, ClustersAreHalfDisksAtRestOnTheirRamps) {
  auto right = cluster(37, core::RampSide::right, 3.0, 4.5);
  right.gap = 0.01;
  const std::vector<core::ReleaseClusterSpec> spec = {cluster(60, core::RampSide::left, 5.0), right,
                                                      cluster(20, core::RampSide::top, 2.0, -10.0),
                                                      cluster(1, core::RampSide::bottom, 7.0)};
  SceneReport rep;
  const auto ic = generate_release(spec, box, field(), "case.toml", &rep);
  ASSERT_EQ(ic.size(), 118u);
  EXPECT_EQ(rep.n, 118u);
  for (std::size_t i = 0; i < ic.size(); ++i) {
    EXPECT_EQ(ic.id[i], static_cast<std::int64_t>(i));
    EXPECT_EQ(ic.vx[i], 0.0);
    EXPECT_EQ(ic.vy[i], 0.0);
    EXPECT_EQ(ic.omega[i], 0.0);
    EXPECT_EQ(ic.radius[i], 1.0);
  }
  // Each cluster in its own frame: u from its flat side (the row farthest up the ramp) toward the plate.
  const auto frame = [&](std::size_t lo, std::size_t hi, auto u_of, auto w_of) {
    double u_min = INFINITY;
    for (std::size_t i = lo; i < hi; ++i)
      u_min = std::min(u_min, u_of(i));
    std::vector<P> pts;
    for (std::size_t i = lo; i < hi; ++i)
      pts.push_back({u_of(i) - u_min, w_of(i)});
    return pts;
  };
  // left: lowest disk centre at x = 30 - 5; the flat side's middle at y = 70
  double x_max = 0.0;
  for (std::size_t i = 0; i < 60; ++i)
    x_max = std::max(x_max, ic.x[i]);
  EXPECT_NEAR(x_max, 25.0, 1e-12);
  expect_half_disk(
      frame(
          0, 60, [&](std::size_t i) { return ic.x[i]; }, [&](std::size_t i) { return ic.y[i] - 70.0; }),
      2.002);
  // right: lowest at x = 110 + 3, middle at y = 70 + 4.5, spacing 2 (1 + 0.01)
  double x_min = INFINITY;
  for (std::size_t i = 60; i < 97; ++i)
    x_min = std::min(x_min, ic.x[i]);
  EXPECT_NEAR(x_min, 113.0, 1e-12);
  expect_half_disk(
      frame(
          60, 97, [&](std::size_t i) { return -ic.x[i]; }, [&](std::size_t i) { return ic.y[i] - 74.5; }),
      2.02);
  // top: lowest at y = 110 + 2, middle at x = 70 - 10
  double y_min = INFINITY;
  for (std::size_t i = 97; i < 117; ++i)
    y_min = std::min(y_min, ic.y[i]);
  EXPECT_NEAR(y_min, 112.0, 1e-12);
  expect_half_disk(
      frame(
          97, 117, [&](std::size_t i) { return -ic.y[i]; }, [&](std::size_t i) { return ic.x[i] - 60.0; }),
      2.002);
  // bottom, one disk: at (70, 30 - 7)
  EXPECT_DOUBLE_EQ(ic.x[117], 70.0);
  EXPECT_DOUBLE_EQ(ic.y[117], 23.0);
  // Nearest neighbours at exactly 2 (1 + gap) within each cluster: no overlap, close-packed.
  const auto nearest = [&](std::size_t i, std::size_t lo, std::size_t hi) {
    double best = INFINITY;
    for (std::size_t j = lo; j < hi; ++j)
      if (j != i) best = std::min(best, std::hypot(ic.x[i] - ic.x[j], ic.y[i] - ic.y[j]));
    return best;
  };
  for (std::size_t i = 0; i < 60; ++i)
    EXPECT_NEAR(nearest(i, 0, 60), 2.002, 1e-12);
  for (std::size_t i = 60; i < 97; ++i)
    EXPECT_NEAR(nearest(i, 60, 97), 2.02, 1e-12);
  EXPECT_NEAR(rep.smallest_gap, 0.002, 1e-12);
}

TEST(Release, RadiusSpreadDrawsRadiiInItsRangeWithMassesRSquared) {
  auto c = cluster(50, core::RampSide::left, 4.0);
  c.radius_spread = 0.2;
  c.seed = 11;
  const auto ic = generate_release({c}, box, field(), "case.toml");
  const auto [lo, hi] = std::minmax_element(ic.radius.begin(), ic.radius.end());
  EXPECT_GE(*lo, 0.8);
  EXPECT_LE(*hi, 1.0);
  EXPECT_LT(*lo, 0.82);  // 50 uniform draws in [0.8, 1] reach both ends' 10 %: P(miss) = 2 * 0.9^50 = 1e-2.3
  EXPECT_GT(*hi, 0.98);
  const State s = State::from_initial(ic);
  EXPECT_DOUBLE_EQ(s.mass[7], ic.radius[7] * ic.radius[7]);
  EXPECT_GT(smallest_gap(ic), 0.002 - 1e-12);  // radii <= 1 at spacing 2.002: gaps only grow
  // the same seed, the same radii
  EXPECT_EQ(generate_release({c}, box, field(), "case.toml").radius, ic.radius);
}

TEST(Release, AClusterOffItsRampIsNamed) {
  // 60 disks reach about 10 sigma up from their lowest row: 25 up the slope puts the flat side past the wall.
  EXPECT_THAT(
      [&] {
        generate_release({cluster(5, core::RampSide::left, 2.0), cluster(60, core::RampSide::right, 25.0)},
                         box, field(), "case.toml");
      },
      ThrowsMessage<InputError>(
          HasSubstr("case.toml:7: initial.release.cluster[2] (side = \"right\", n = 60): a disk at")));
  EXPECT_THAT(
      [&] { generate_release({cluster(60, core::RampSide::right, 25.0)}, box, field(), "case.toml"); },
      ThrowsMessage<InputError>(HasSubstr("outside the box")));
  EXPECT_THAT(
      [&] { generate_release({cluster(60, core::RampSide::bottom, 2.0, 35.0)}, box, field(), "case.toml"); },
      ThrowsMessage<InputError>(HasSubstr("past the end of its ramp, in a corner")));
}

TEST(Release, RunsFromACaseFile) {
  const auto c = core::parse_case(R"(
[units]
system = "physical"
[box]
width = 111.0
height = 111.0
[field.ramps]
plate = [61.0, 61.0]
[initial]
source = "release"
[[initial.release.cluster]]
n = 10
side = "left"
up_slope = 4.0
[[initial.release.cluster]]
n = 12
side = "right"
up_slope = 3.0
[run]
t_end = 1.0
)",
                                  "case.toml");
  SceneReport rep;
  const auto ic = initial_conditions(c, &rep);
  ASSERT_EQ(ic.size(), 22u);
  // The plate's edge at (111 - 61) / 2 = 25 cm = 31.25 sigma: the left cluster's lowest disk 4 cm beyond it.
  EXPECT_NEAR(*std::max_element(ic.x.begin(), ic.x.begin() + 10), (25.0 - 4.0) / 0.8, 1e-12);
  EXPECT_NEAR(*std::min_element(ic.x.begin() + 10, ic.x.end()), (86.0 + 3.0) / 0.8, 1e-12);
}

}  // namespace
}  // namespace gb::sim
