// SPDX-License-Identifier: MIT
// Scene generators: counts, area fractions and gaps against their geometric definitions.
#include "sim/scene.hpp"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>

#include "core/error.hpp"

namespace gb::sim {
namespace {

constexpr double phi_hex = 0.9068996821171089;

core::ClusterSpec circle(int n, core::Packing packing, double phi0 = 0.71) {
  core::ClusterSpec c;
  c.shape = core::ClusterShape::circle;
  c.n = n;
  c.packing = packing;
  c.phi0 = phi0;
  c.v0 = 1.6e-4;
  c.seed = 3;
  return c;
}

core::BoxSpec big_box() {
  return {2000.0, 2000.0, core::Walls::specular};
}

// Smallest surface distance between a disk of the first half (left cluster) and one of the second.
double inter_cluster_gap(const core::InitialConditions& ic) {
  const std::size_t n = ic.size() / 2;
  double gap = INFINITY;
  for (std::size_t i = 0; i < n; ++i)
    for (std::size_t j = n; j < ic.size(); ++j)
      gap = std::min(gap, std::hypot(ic.x[i] - ic.x[j], ic.y[i] - ic.y[j]) - 2.0);
  return gap;
}

TEST(Clusters, HexExpandedHasTheLatticeGapAndTheAreaFraction) {
  SceneReport r;
  auto spec = circle(5000, core::Packing::hex_expanded);
  spec.gap = 1.0;  // so that the smallest gap is the lattice's
  const auto ic = generate_clusters(spec, big_box(), &r);
  EXPECT_EQ(ic.size(), 10000u);
  // Measured on the placed centres: a triangular lattice of spacing d = 2 sqrt(phi_hex/phi0) holds
  // pi sigma^2 per cell of sqrt(3)/2 d^2, i.e. phi0, to round-off.
  EXPECT_NEAR(r.phi0, 0.71, 1e-9);
  // Spacing 2 sqrt(phi_hex/phi0): the gap between neighbours is that minus 2 sigma.
  EXPECT_NEAR(r.smallest_gap, 2.0 * std::sqrt(phi_hex / 0.71) - 2.0, 1e-9);
  // Radius of a circle of 5000 disks at phi0 = 0.71: sqrt(5000/0.71) = 83.9 (the paper's a = 83.7, Fig. 6b).
  EXPECT_NEAR(0.5 * r.cluster_width, std::sqrt(5000.0 / 0.71), 0.02 * std::sqrt(5000.0 / 0.71));
  // Velocities +-v0 along x; total momentum zero.
  double px = 0.0;
  for (std::size_t i = 0; i < ic.size(); ++i)
    px += ic.vx[i];
  EXPECT_NEAR(px, 0.0, 1e-12);
  EXPECT_EQ(ic.vx.front(), 1.6e-4);
  EXPECT_EQ(ic.vx.back(), -1.6e-4);
}

TEST(Clusters, TheTwoClustersAreTheRequestedGapApart) {
  for (double gap : {0.0, 0.5, 3.0}) {
    auto spec = circle(300, core::Packing::hex_expanded);
    spec.gap = gap;
    const auto ic = generate_clusters(spec, big_box());
    EXPECT_NEAR(inter_cluster_gap(ic), gap, 1e-9) << "gap = " << gap;
  }
}

TEST(Clusters, JitterKeepsEveryGapOpen) {
  auto spec = circle(1000, core::Packing::hex_expanded);
  spec.jitter = 0.9;
  spec.gap = 1.0;
  SceneReport r;
  generate_clusters(spec, big_box(), &r);
  EXPECT_GT(r.smallest_gap, 0.0);
  EXPECT_LT(r.smallest_gap, 2.0 * std::sqrt(phi_hex / 0.71) - 2.0);
}

// The area fraction of the disks whose centres lie within `rho` of the left cluster's centroid, by counting:
// a second measurement, away from the rim, independent of the report's hull.
double counted_fraction(const core::InitialConditions& ic, double rho) {
  const std::size_t n = ic.size() / 2;
  double cx = 0.0, cy = 0.0;
  for (std::size_t i = 0; i < n; ++i)
    cx += ic.x[i], cy += ic.y[i];
  cx /= static_cast<double>(n), cy /= static_cast<double>(n);
  std::size_t inside = 0;
  for (std::size_t i = 0; i < n; ++i)
    inside += std::hypot(ic.x[i] - cx, ic.y[i] - cy) < rho;
  return static_cast<double>(inside) / (rho * rho);  // inside pi sigma^2 / (pi rho^2)
}

TEST(Clusters, HexVacanciesTouchAndHaveTheAreaFraction) {
  for (const double phi0 : {0.71, 0.6}) {
    SceneReport r;
    const auto ic = generate_clusters(circle(2000, core::Packing::hex_vacancies, phi0), big_box(), &r);
    EXPECT_EQ(ic.size(), 4000u);
    EXPECT_NEAR(r.smallest_gap, 0.0, 1e-9);  // rows of touching disks
    // The kept fraction phi0/phi_hex of a close packing: measured on the hull and by counting inside 3/4 of
    // the cluster's radius sqrt(n / phi0) (about 1100 disks: binomial spread 1 %).
    EXPECT_NEAR(r.phi0, phi0, 0.01 * phi0) << "phi0 = " << phi0;
    EXPECT_NEAR(counted_fraction(ic, 0.75 * std::sqrt(2000.0 / phi0)), phi0, 0.03 * phi0)
        << "phi0 = " << phi0;
  }
}

TEST(Clusters, ReportedAreaFractionIsMeasuredNotEchoed) {
  // hex_expanded at another phi0 and size, and the counted fraction of the 5000-disk lattice
  SceneReport r;
  const auto ic = generate_clusters(circle(700, core::Packing::hex_expanded, 0.5), big_box(), &r);
  EXPECT_NEAR(r.phi0, 0.5, 1e-9);
  EXPECT_NEAR(counted_fraction(ic, 0.75 * std::sqrt(700.0 / 0.5)), 0.5, 0.03);
  // random sequential addition: the hull sees the packing's own fraction (to its rim's few percent)
  const auto rsa = generate_clusters(circle(1500, core::Packing::random_sequential, 0.4), big_box(), &r);
  EXPECT_NEAR(r.phi0, 0.4, 0.03);
  EXPECT_NEAR(counted_fraction(rsa, 0.75 * std::sqrt(1500.0 / 0.4)), 0.4, 0.03);
}

TEST(Clusters, RandomSequentialAdditionPlacesWithoutOverlapAndRefusesAboveItsJammingLimit) {
  SceneReport r;
  const auto ic = generate_clusters(circle(500, core::Packing::random_sequential, 0.4), big_box(), &r);
  EXPECT_EQ(ic.size(), 1000u);
  EXPECT_GE(r.smallest_gap, 0.0);
  EXPECT_THAT(
      [&] { generate_clusters(circle(500, core::Packing::random_sequential, 0.71), big_box()); },
      testing::ThrowsMessage<InputError>(testing::HasSubstr("random_sequential cannot exceed about 0.547")));
}

TEST(Clusters, EllipseAspectAndHalfDiskOrientation) {
  auto spec = circle(3000, core::Packing::hex_expanded);
  spec.shape = core::ClusterShape::ellipse;
  spec.aspect = 0.4;  // the paper's 2/5 ellipse: short along the motion
  SceneReport r;
  generate_clusters(spec, big_box(), &r);
  EXPECT_NEAR(r.cluster_width / r.cluster_height, 0.4, 0.03);
  // Semi-axis along x: a = sqrt(aspect * n / phi0) (paper's a = 52.7 for 5000 disks at aspect 2/5).
  EXPECT_NEAR(0.5 * r.cluster_width, std::sqrt(0.4 * 3000 / 0.71), 0.03 * std::sqrt(0.4 * 3000 / 0.71));

  spec.shape = core::ClusterShape::half_disk;
  spec.aspect = 1.0;
  const auto ic = generate_clusters(spec, big_box(), &r);
  // The left cluster's flat side faces away (-x): its leftmost column holds a full diameter of disks.
  const double xmin = *std::min_element(ic.x.begin(), ic.x.begin() + 3000);
  const auto on_flat_side =
      std::count_if(ic.x.begin(), ic.x.begin() + 3000, [&](double x) { return x < xmin + 0.5; });
  EXPECT_GT(on_flat_side, 30);
}

TEST(InitialChecks, OverlapAndOutsideTheBoxAreErrors) {
  core::InitialConditions ic;
  ic.push_back(4, 5.0, 5.0, 0, 0, 0, 1.0);
  ic.push_back(9, 6.5, 5.0, 0, 0, 0, 1.0);
  core::BoxSpec box{20.0, 20.0, core::Walls::specular};
  EXPECT_THAT(
      [&] { check_initial(ic, box, 1e-3, "init.csv"); },
      testing::ThrowsMessage<InputError>(testing::HasSubstr("init.csv: disks 4 and 9 overlap by 0.5 sigma")));
  ic.x[1] = 19.5;
  EXPECT_THAT([&] { check_initial(ic, box, 1e-3, "init.csv"); },
              testing::ThrowsMessage<InputError>(
                  testing::HasSubstr("disk 9 at (19.5, 5) with radius 1 lies outside")));
  ic.x[1] = 7.0;
  EXPECT_NO_THROW(check_initial(ic, box, 1e-3, "init.csv"));
}

}  // namespace
}  // namespace gb::sim
