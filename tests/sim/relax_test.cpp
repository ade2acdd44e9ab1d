// SPDX-License-Identifier: MIT
// Relaxation of measured initial states (sim/relax.hpp): the overlap report's Hertz energy against an
// independent integral of the law's force, the least-norm move of one pair, walls, and a perturbed
// close-packed cluster relaxed by displacements of the perturbation's order.
#include "sim/relax.hpp"

#include <fmt/core.h>
#include <gtest/gtest.h>

#include <cmath>
#include <random>

#include "sim/scene.hpp"

namespace gb::sim {
namespace {

TEST(Relax, HertzEnergyIsTheIntegralOfTheElasticForce) {
  // F_e(s) = (V0 / 2 sigma) (s / 2 sigma)^{3/2} (paper Eq. 1, reduced V0 = sigma = 1), integrated by
  // Simpson's rule on 2000 intervals: V(xi) = int_0^xi F_e ds.
  const auto force = [](double s) { return 0.5 * std::pow(0.5 * s, 1.5); };
  for (const double xi : {1e-4, 3e-3, 0.02}) {
    const int n = 2000;
    const double h = xi / n;
    double sum = force(0.0) + force(xi);
    for (int k = 1; k < n; ++k)
      sum += (k % 2 == 1 ? 4.0 : 2.0) * force(k * h);
    const double integral = sum * h / 3.0;
    EXPECT_NEAR(hertz_energy(xi), integral, 1e-8 * integral) << "xi = " << xi;
  }
  EXPECT_EQ(hertz_energy(-0.1), 0.0);
}

TEST(Relax, TheReportCountsPairsAndComparesWithTheKineticEnergy) {
  core::InitialConditions ic;
  ic.push_back(0, 10.0, 10.0, 1e-3, 0.0, 0.0, 1.0);
  ic.push_back(1, 11.99, 10.0, 0.0, 0.0, 0.0, 1.0);   // overlap 0.01
  ic.push_back(2, 10.0, 11.996, 0.0, 0.0, 0.0, 1.0);  // overlap 0.004 with 0
  ic.push_back(3, 30.0, 30.0, 0.0, 0.0, 0.0, 1.0);
  const auto r = overlap_report(ic);
  EXPECT_EQ(r.pairs, 2u);
  EXPECT_NEAR(r.max_overlap, 0.01, 1e-12);
  const double v = 0.4 * (std::pow(0.005, 2.5) + std::pow(0.002, 2.5));
  EXPECT_NEAR(r.elastic_energy, v, 1e-6 * v);
  EXPECT_DOUBLE_EQ(r.kinetic_energy, 0.5e-6);
  EXPECT_NEAR(r.energy_fraction, v / 0.5e-6, 1e-6 * v / 0.5e-6);
}

TEST(Relax, TwoOverlappingDisksEndAtMaxOverlapEachMovedHalfTheExcess) {
  core::InitialConditions ic;
  // Overlap 0.05 along the direction (0.6, 0.8).
  ic.push_back(0, 10.0, 10.0, 0.0, 0.0, 0.0, 1.0);
  ic.push_back(1, 10.0 + 0.6 * 1.95, 10.0 + 0.8 * 1.95, 0.0, 0.0, 0.0, 1.0);
  const auto r = relax_overlaps(ic, 0.01);
  EXPECT_TRUE(r.converged);
  EXPECT_EQ(r.iterations, 2);  // one move, one sweep that finds nothing
  EXPECT_EQ(r.moved, 2u);
  EXPECT_NEAR(r.before.max_overlap, 0.05, 1e-12);
  EXPECT_NEAR(r.after.max_overlap, 0.01, 1e-12);
  EXPECT_NEAR(r.max_displacement, 0.02, 1e-12);  // (0.05 - 0.01) / 2 each
  EXPECT_NEAR(r.rms_displacement, 0.02, 1e-12);
  EXPECT_NEAR(ic.x[0], 10.0 - 0.6 * 0.02, 1e-12);  // along the line of centres
  EXPECT_NEAR(ic.y[0], 10.0 - 0.8 * 0.02, 1e-12);
  EXPECT_NEAR(ic.x[1], 10.0 + 0.6 * 1.97, 1e-12);
  EXPECT_NEAR(ic.y[1], 10.0 + 0.8 * 1.97, 1e-12);
}

TEST(Relax, AWallPutsADiskBackInside) {
  core::InitialConditions ic;
  ic.push_back(0, 0.7, 5.0, 0.0, 0.0, 0.0, 1.0);  // 0.3 across the wall x = 0
  ic.push_back(1, 8.0, 5.0, 0.0, 0.0, 0.0, 1.0);  // inside: untouched
  const auto r = relax_overlaps(ic, 0.0, core::BoxSpec{20.0, 10.0, core::Walls::specular});
  EXPECT_TRUE(r.converged);
  EXPECT_EQ(r.moved, 1u);
  EXPECT_EQ(ic.x[0], 1.0);
  EXPECT_EQ(ic.x[1], 8.0);
  EXPECT_NEAR(r.max_displacement, 0.3, 1e-12);
}

TEST(Relax, APerturbedClosePackedClusterRelaxesByThePerturbationsOrder) {
  // 100 disks on a touching triangular lattice (spacing 2 sigma), each centre displaced by a Gaussian of
  // 1e-3 sigma per coordinate: about half of the ~270 contacts overlap, by up to ~4e-3.
  std::mt19937_64 rng(17);
  std::normal_distribution<double> noise(0.0, 1e-3);
  core::InitialConditions ic;
  for (int k = 0; k < 100; ++k) {
    const int row = k / 10, col = k % 10;
    ic.push_back(k, 20.0 + 2.0 * col + (row % 2) + noise(rng), 20.0 + std::sqrt(3.0) * row + noise(rng), 0.0,
                 0.0, 0.0, 1.0);
  }
  const auto before = overlap_report(ic);
  ASSERT_GT(before.pairs, 80u);
  ASSERT_GT(before.max_overlap, 2e-3);
  const double max_overlap = 1e-4;
  const auto r = relax_overlaps(ic, max_overlap);
  EXPECT_TRUE(r.converged);
  EXPECT_EQ(r.before.pairs, before.pairs);
  EXPECT_LE(r.after.max_overlap, max_overlap + 1e-10);
  EXPECT_LE(smallest_gap(ic), 0.0);  // still close-packed: the overlaps were cut to max_overlap, not opened
  EXPECT_GE(smallest_gap(ic), -max_overlap - 1e-10);
  // The perturbation's rms displacement is sqrt(2) 1e-3 per disk; the relaxation moves disks by that order.
  const double perturbation = std::sqrt(2.0) * 1e-3;
  EXPECT_GT(r.rms_displacement, 0.1 * perturbation);
  EXPECT_LT(r.rms_displacement, 3.0 * perturbation);
  EXPECT_LT(r.max_displacement, 10.0 * perturbation);
  EXPECT_LT(r.after.elastic_energy, 0.05 * r.before.elastic_energy);
  RecordProperty("iterations", r.iterations);
  RecordProperty("rms_displacement", fmt::format("{:.3g}", r.rms_displacement));
}

}  // namespace
}  // namespace gb::sim
