// SPDX-License-Identifier: MIT
// The paper's law, Eqs. (1)-(3) of Burton, Lu & Nagel (2013), evaluated with plain numbers, and conservation
// laws of the force loop during an oblique frictional collision.
#include "sim/contact/laws/hertz_viscoelastic.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <random>

#include "core/error.hpp"
#include "sim/contact/law_list.hpp"
#include "sim/simulation.hpp"

namespace gb::sim::contact {
namespace {

TEST(HertzViscoelastic, ElasticForceIsTheHertzForceOfEq1) {
  // F_e = (V0/2sigma) (xi/2sigma)^{3/2} with V0 = sigma = 1.
  const auto p = HertzViscoelastic::make(0.0, 1.0, 0.5);
  for (double xi : {1e-6, 1e-4, 1e-2}) {
    const auto f = HertzViscoelastic::evaluate(p, {xi, 0.0, 0.0, 0.5});
    EXPECT_NEAR(f.f_n, 0.5 * std::pow(xi / 2.0, 1.5), 1e-15 * f.f_n + 1e-300);
    EXPECT_EQ(f.f_t, 0.0);
  }
  EXPECT_EQ(HertzViscoelastic::evaluate(p, {0.0, 1.0, 1.0, 0.5}).f_n, 0.0);
}

TEST(HertzViscoelastic, ViscousForceIsADxiDtTimesStiffness) {
  // F_v = A xi' dF_e/dxi = A xi' (3/2) k xi^{1/2}  (Eq. 2).
  const double A = 10.0, xi = 1e-3, xi_dot = 1e-5;
  const auto p = HertzViscoelastic::make(A, 1.0, 0.0);
  const double k = HertzViscoelastic::hertz_k;
  const auto f = HertzViscoelastic::evaluate(p, {xi, xi_dot, 0.0, 0.5});
  EXPECT_NEAR(f.f_n, k * std::pow(xi, 1.5) + A * xi_dot * 1.5 * k * std::sqrt(xi), 1e-14 * f.f_n);
}

TEST(HertzViscoelastic, NormalForceIsClampedAtZeroWhileSeparating) {
  // Fast separation: F_e + F_v < 0, so the clamp gives 0 (and no friction).
  const auto p = HertzViscoelastic::make(10.0, 1.0, 0.5);
  const double xi = 1e-4;
  const double xi_dot = -1.0;  // F_v = 10 * (-1) * 1.5 k sqrt(xi) << -F_e
  const auto f = HertzViscoelastic::evaluate(p, {xi, xi_dot, 1e-3, 0.5});
  EXPECT_EQ(f.f_n, 0.0);
  EXPECT_EQ(f.f_t, 0.0);
}

TEST(HertzViscoelastic, FrictionIsViscousBelowAndCoulombAboveTheCrossover) {
  const auto p = HertzViscoelastic::make(0.0, 1.0, 0.5);
  const double xi = 1e-2;
  const double f_n = HertzViscoelastic::hertz_k * std::pow(xi, 1.5);
  const double v_cross = 0.5 * f_n / 1.0;  // beta v = mu F_n
  const auto slow = HertzViscoelastic::evaluate(p, {xi, 0.0, 0.5 * v_cross, 0.5});
  EXPECT_NEAR(slow.f_t, -1.0 * 0.5 * v_cross, 1e-15);
  const auto fast = HertzViscoelastic::evaluate(p, {xi, 0.0, -3.0 * v_cross, 0.5});
  EXPECT_NEAR(fast.f_t, 0.5 * f_n, 1e-15);
}

TEST(HertzViscoelastic, TangentialForceNeverExceedsMuFn) {
  std::mt19937_64 rng(42);
  std::uniform_real_distribution<double> xi(0.0, 1e-2), rate(-1e-3, 1e-3), vt(-1e-2, 1e-2);
  const auto p = HertzViscoelastic::make(10.0, 1.0, 0.5);
  for (int k = 0; k < 100000; ++k) {
    const auto f = HertzViscoelastic::evaluate(p, {xi(rng), rate(rng), vt(rng), 0.5});
    ASSERT_GE(f.f_n, 0.0);
    ASSERT_LE(std::abs(f.f_t), 0.5 * f.f_n * (1.0 + 1e-15));
  }
}

TEST(HertzViscoelastic, TwoUnitDisksGiveTheEquationsForceBitForBit) {
  // R* = 1 * 1 / (1 + 1) = 1/2: the force of Eqs. (1)-(2) as the law computed it before radii entered,
  // sqrt(xi) (k xi + (3/2) k A xi'), to the last bit.
  std::mt19937_64 rng(7);
  std::uniform_real_distribution<double> xi(0.0, 1e-2), rate(-1e-3, 1e-3), vt(-1e-2, 1e-2);
  const double A = 10.0, k = HertzViscoelastic::hertz_k, k_damp = 1.5 * k * A;
  const auto p = HertzViscoelastic::make(A, 1.0, 0.5);
  for (int n = 0; n < 10000; ++n) {
    const double x = xi(rng), xd = rate(rng), v = vt(rng);
    const double f_n = std::max(0.0, std::sqrt(x) * (k * x + k_damp * xd));
    const auto f = HertzViscoelastic::evaluate(p, {x, xd, v, 1.0 * 1.0 / (1.0 + 1.0)});
    ASSERT_EQ(f.f_n, f_n);
    ASSERT_EQ(std::abs(f.f_t), std::min(std::abs(v), 0.5 * f_n));
  }
}

TEST(HertzViscoelastic, UnequalRadiiGiveTheHertzForceOfTheEffectiveRadius) {
  // Hertz: F = (4/3) E* sqrt(R*) xi^{3/2}; with E* fixed by Eq. (1) at R* = 1/2 (F = 2^{-5/2} xi^{3/2}),
  // (4/3) E* = 2^{-5/2} / sqrt(1/2) = 1/4, so F = sqrt(R*) xi^{3/2} / 4, and F_v = A xi' dF/dxi.
  const auto p = HertzViscoelastic::make(10.0, 1.0, 0.5);
  for (const auto& [ri, rj] : {std::pair{1.0, 0.5}, std::pair{1.2, 0.8}, std::pair{0.999, 1.001}}) {
    const double r_star = ri * rj / (ri + rj), xi = 2e-3, xi_dot = 1e-5;
    const double f_e = 0.25 * std::sqrt(r_star) * std::pow(xi, 1.5);
    const double f_v = 10.0 * xi_dot * 1.5 * 0.25 * std::sqrt(r_star) * std::sqrt(xi);
    const auto f = HertzViscoelastic::evaluate(p, {xi, xi_dot, 0.0, r_star});
    EXPECT_NEAR(f.f_n, f_e + f_v, 1e-14 * f.f_n) << ri << ", " << rj;
  }
}

// Two disks of radii 1 and 0.6 (masses 1 and 0.36) overlapping by xi at rest: the force loop applies the Hertz
// force of R* = 0.375 along the line of centres, and the elastic head-on collision of the pair reaches the
// largest overlap of its energy balance (1/2) m_eff v^2 = (2/5) k* xi_max^{5/2}, k* = sqrt(R*)/4.
TEST(ForceLoop, UnequalDisksFeelTheHertzForceOfTheirEffectiveRadius) {
  const double ri = 1.0, rj = 0.6, r_star = ri * rj / (ri + rj), xi = 1e-3;
  core::InitialConditions ic;
  ic.push_back(0, 10.0, 10.0, 0.0, 0.0, 0.0, ri);
  ic.push_back(1, 10.0 + ri + rj - xi, 10.0, 0.0, 0.0, 0.0, rj);
  const auto elastic = HertzViscoelastic::make(0.0, 1.0, 0.0);
  Simulation still(State::from_initial(ic), Box{0.0, 0.0, false}, elastic, 0.01);
  const double f = 0.25 * std::sqrt(r_star) * std::pow(xi, 1.5);
  EXPECT_NEAR(still.state().fx[0], -f, 1e-12 * f);  // disk 1 lies at +x: disk 0 is pushed to -x
  EXPECT_NEAR(still.state().fx[1], f, 1e-12 * f);

  const double v = 1e-3, m_eff = 1.0 * 0.36 / 1.36;
  ic.x[1] = 10.0 + ri + rj + 0.01;
  ic.vx[0] = 0.5 * v;
  ic.vx[1] = -0.5 * v / 0.36;  // zero total momentum
  const double v_rel = 0.5 * v + 0.5 * v / 0.36;
  const double xi_max = std::pow(0.5 * m_eff * v_rel * v_rel / (0.4 * 0.25 * std::sqrt(r_star)), 0.4);
  const double dt = HertzViscoelastic::contact_time(elastic, m_eff, r_star, v_rel) / 1000.0;
  Simulation sim(State::from_initial(ic), Box{0.0, 0.0, false}, elastic, dt);
  double largest = 0.0;
  for (int k = 0; k < 5000; ++k) {
    sim.advance(1);
    const auto& s = sim.state();
    largest = std::max(largest, ri + rj - std::abs(s.x[1] - s.x[0]));
  }
  EXPECT_NEAR(largest, xi_max, 1e-5 * xi_max);
  EXPECT_NEAR(HertzViscoelastic::max_overlap(elastic, m_eff, r_star, v_rel), xi_max, 1e-12 * xi_max);
}

TEST(LawRegistry, BuildsTheNamedLawAndRejectsOthers) {
  core::ModelSpec m;
  m.params = core::ParamTable("case.toml: model");
  m.params.set("A", 2.0);
  const auto law = make_law(m);
  EXPECT_EQ(law_name(law), "hertz_viscoelastic");
  EXPECT_EQ(std::get<HertzViscoelastic::Params>(law).A(), 2.0);
  m.law = "hertz_viscoelastc";
  try {
    make_law(m);
    FAIL() << "no throw";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("did you mean 'hertz_viscoelastic'"), std::string::npos) << e.what();
  }
  m.law = "hertz_viscoelastic";
  m.params.set("mu_s", 0.3);
  try {
    make_law(m);
    FAIL() << "no throw";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("case.toml: model.mu_s: unknown key (did you mean 'mu'?)"),
              std::string::npos)
        << e.what();
  }
}

// Oblique collision with friction: momentum and angular momentum about the centre of mass are conserved to
// round-off at every step (forces are pairwise opposite; lever arms add up to the centre distance), and the
// tangential part of the pair force never exceeds mu times its normal part.
TEST(ForceLoop, ObliqueFrictionalCollisionConservesMomentaAndRespectsCoulomb) {
  core::InitialConditions ic;
  ic.push_back(0, -0.82, -0.6, 2e-4, 0.0, 3e-5, 1.0);
  ic.push_back(1, 0.82, 0.6, -2e-4, 1e-5, -1e-5, 1.0);
  const auto law = HertzViscoelastic::make(10.0, 1.0, 0.5);
  Simulation sim(State::from_initial(ic), Box{0.0, 0.0, false}, law, 0.05);
  const auto o0 = sim.observe();
  int in_contact = 0;
  for (int k = 0; k < 4000; ++k) {
    sim.advance(1);
    const auto o = sim.observe();
    const double p_scale = 2e-4;
    ASSERT_NEAR(o.momentum_x, o0.momentum_x, 1e-10 * p_scale);
    ASSERT_NEAR(o.momentum_y, o0.momentum_y, 1e-10 * p_scale);
    ASSERT_NEAR(o.angular_momentum, o0.angular_momentum, 1e-10 * std::abs(o0.angular_momentum));
    const auto& s = sim.state();
    const double dx = s.x[0] - s.x[1], dy = s.y[0] - s.y[1], r = std::hypot(dx, dy);
    const double fn = (s.fx[0] * dx + s.fy[0] * dy) / r, ft = (-s.fx[0] * dy + s.fy[0] * dx) / r;
    ASSERT_LE(std::abs(ft), 0.5 * fn * (1.0 + 1e-12) + 1e-300);
    if (fn > 0.0) ++in_contact;
  }
  EXPECT_GT(in_contact, 100);
  EXPECT_GT(sim.observe().E_R, 0.0);
}

}  // namespace
}  // namespace gb::sim::contact
