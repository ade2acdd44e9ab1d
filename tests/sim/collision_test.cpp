// SPDX-License-Identifier: MIT
// Binary collisions against Hertz theory and the viscoelastic restitution of Ramirez et al.
#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>

#include "core/error.hpp"
#include "sim/collide.hpp"
#include "sim/contact/laws/hertz_viscoelastic.hpp"

namespace gb::sim {
namespace {

using contact::HertzViscoelastic;

CollisionResult head_on(double v, double A, double mu, double steps_per_contact, double b = 0.0) {
  CollisionSetup s;
  s.v = v;
  s.b = b;
  s.law = HertzViscoelastic::make(A, 1.0, mu);
  s.steps_per_contact = steps_per_contact;
  return collide(s);
}

// Elastic Hertz theory for two unit disks (m_eff = 1/2) meeting at relative speed v, F = k xi^{3/2}:
//   energy  (1/2) m_eff v^2 = (2/5) k xi_max^{5/2}  =>  xi_max = (5 m_eff v^2 / (4 k))^{2/5}
//   time    t_c = 2 Int_0^xi_max dxi / sqrt(v^2 - (4k / (5 m_eff)) xi^{5/2})
//               = 2 (xi_max / v) Int_0^1 dx / sqrt(1 - x^{5/2})
//   and     Int_0^1 (1 - x^p)^{-1/2} dx = Gamma(1 + 1/p) Gamma(1/2) / Gamma(1/p + 1/2) = 1.4716 for p = 5/2.
double theory_xi_max(double v) {
  return std::pow(5.0 * 0.5 * v * v / (4.0 * HertzViscoelastic::hertz_k), 0.4);
}
double theory_t_c(double v) {
  return 2.0 * theory_xi_max(v) / v * std::tgamma(1.4) * std::sqrt(M_PI) / std::tgamma(0.9);
}

TEST(ElasticCollision, EnergyErrorAtDefaultAndSmallStepAndItsOrder) {
  const double v = 3.2e-4;  // the paper's cluster impact speed, 2 v0
  const double err_default =
      std::abs(head_on(v, 0.0, 0.0, core::default_steps_per_contact).energy_ratio - 1.0);
  const double err_small = std::abs(head_on(v, 0.0, 0.0, 800.0).energy_ratio - 1.0);  // dt = t_c / 800
  EXPECT_LT(err_default, 1e-4);
  EXPECT_LT(err_small, 1e-6);
  // Order of convergence from dt halving: at least 2 (velocity Verlet).
  const double e50 = std::abs(head_on(v, 0.0, 0.0, 50.0).energy_ratio - 1.0);
  const double e100 = std::abs(head_on(v, 0.0, 0.0, 100.0).energy_ratio - 1.0);
  const double order = std::log2(e50 / e100);
  EXPECT_GE(order, 2.0) << "e(t_c/50) = " << e50 << ", e(t_c/100) = " << e100;
}

TEST(ElasticCollision, ContactTimeAndLargestOverlapMatchHertz) {
  for (double v : {1e-5, 3.2e-4, 1e-2}) {
    const auto r = head_on(v, 0.0, 0.0, 800.0);
    EXPECT_NEAR(r.contact_time, theory_t_c(v), 1e-4 * theory_t_c(v)) << "v = " << v;
    // The sampled maximum misses the true one by O((dt/t_c)^2).
    EXPECT_NEAR(r.max_overlap, theory_xi_max(v), 1e-5 * theory_xi_max(v)) << "v = " << v;
    EXPECT_NEAR(r.eps_n, 1.0, 1e-6);
  }
}

// Int_0^1 dx / sqrt(1 - x^{5/2}) by quadrature, independently of the Gamma functions: with x = 1 - s^2 the
// integrand 2 s / sqrt(1 - (1 - s^2)^{5/2}) is finite on [0, 1] (2/sqrt(5/2) at s = 0); composite Simpson.
double contact_integral_by_quadrature() {
  const auto f = [](double s) {
    if (s == 0.0) return 2.0 / std::sqrt(2.5);
    return 2.0 * s / std::sqrt(1.0 - std::pow(1.0 - s * s, 2.5));
  };
  constexpr int n = 20000;  // even
  const double h = 1.0 / n;
  double sum = f(0.0) + f(1.0);
  for (int k = 1; k < n; ++k)
    sum += (k % 2 == 1 ? 4.0 : 2.0) * f(k * h);
  return sum * h / 3.0;
}

TEST(ElasticCollision, LawContactTimeIsTheTheory) {
  const double integral = contact_integral_by_quadrature();
  EXPECT_NEAR(integral, 1.4716, 5e-5);  // the value the comment above quotes
  const auto p = HertzViscoelastic::make(0.0, 1.0, 0.0);
  for (double v : {1e-5, 3.2e-4, 1e-2}) {
    // xi_max from the energy balance, written out here: (1/2)(1/2) v^2 = (2/5) 2^{-5/2} xi^{5/2}
    const double xi_max = std::pow(0.25 * v * v / (0.4 * std::pow(2.0, -2.5)), 0.4);
    EXPECT_NEAR(HertzViscoelastic::max_overlap(p, 0.5, 0.5, v), xi_max, 1e-12 * xi_max) << "v = " << v;
    const double t_c = 2.0 * xi_max / v * integral;
    EXPECT_NEAR(HertzViscoelastic::contact_time(p, 0.5, 0.5, v), t_c, 1e-9 * t_c) << "v = " << v;
  }
}

// Ramirez, Poeschel, Brilliantov & Schwager, PRE 60, 4465 (1999): for F = rho xi^{3/2} + (3/2) A rho xi^{1/2}
// xi' eps_n depends on v only through v* = beta_v^{1/2} v^{1/10}, beta_v = (3/2) A (rho/m_eff)^{2/5}, and 1 -
// eps_n = C1 beta_v v^{1/5} - C2 beta_v^2 v^{2/5} + O(v*^6), C1 = 1.1534489, C2 = 0.798267.
double beta_v(double A) {
  return 1.5 * A * std::pow(HertzViscoelastic::hertz_k / 0.5, 0.4);
}

TEST(ViscoelasticCollision, SmallVStarExpansion) {
  constexpr double C1 = 1.1534489, C2 = 0.798267;
  for (double A : {0.003, 0.01}) {
    for (double v : {1e-4, 1e-3}) {
      const double b = beta_v(A);
      const double first = C1 * b * std::pow(v, 0.2);
      const double second = C2 * b * b * std::pow(v, 0.4);
      const double one_minus_eps = 1.0 - head_on(v, A, 0.0, 3000.0).eps_n;
      // The leading term to within the second; the second to within 10 % of itself.
      EXPECT_NEAR(one_minus_eps, first - second, 0.1 * second) << "A = " << A << ", v = " << v;
    }
  }
}

TEST(ViscoelasticCollision, EpsDependsOnVOnlyThroughVStar) {
  // Same v* (same beta_v v^{1/5}): A2 = A1 (v1/v2)^{1/5}.
  for (double A1 : {1.0, 10.0}) {
    const double v1 = 1e-4, v2 = 1e-2;
    const double A2 = A1 * std::pow(v1 / v2, 0.2);
    const double e1 = head_on(v1, A1, 0.0, 2000.0).eps_n;
    const double e2 = head_on(v2, A2, 0.0, 2000.0).eps_n;
    EXPECT_NEAR(e1, e2, 2e-4 * e1) << "A1 = " << A1;
  }
}

TEST(ViscoelasticCollision, ConvergesAsDtShrinksAndDefaultIsWithin1e3) {
  for (double v : {1e-5, 1e-4, 3.2e-4, 1e-3}) {
    const double converged = head_on(v, 10.0, 0.0, 8000.0).eps_n;
    double previous_error = INFINITY;
    for (double n : {100.0, 200.0, 400.0, 800.0}) {
      const double error = std::abs(head_on(v, 10.0, 0.0, n).eps_n - converged);
      EXPECT_LT(error, previous_error) << "v = " << v << ", t_c/dt = " << n;
      previous_error = error;
    }
    const double at_default = head_on(v, 10.0, 0.0, core::default_steps_per_contact).eps_n;
    EXPECT_NEAR(at_default, converged, 1e-3 * converged) << "v = " << v;
  }
}

// An oblique impact of two unit disks at impact parameter b, relative speed v: at the contact the normal and
// tangential relative velocities are v_n = v sqrt(1 - b^2/4), v_t = v b/2 (no spin before). Impulses on disk 0:
//   normal      J_n = m_eff (1 + eps_n) v_n,  m_eff = 1/2
//   tangential  J_t = (1 + eps_t) v_t / 6:  the contact point's relative velocity changes by J_t / m_t with
//               1/m_t = 1/m_0 + 1/m_1 + R^2/I_0 + R^2/I_1 = 6 (lever arms R, I = 1/2)
//   Coulomb     |F_t| <= mu F_n at every instant  =>  J_t <= mu J_n, with equality when the contact slides
//               all the way (mu F_n < beta |v_t| throughout)
// and the energies after, from the impulses alone (zero total momentum, equal spins I omega = J_t):
//   E_T' = (1/4) ((eps_n v_n)^2 + (v_t - 2 J_t)^2),  E_R' = 2 (1/2) I omega^2 = J_t^2 / I,  E0 = v^2 / 4.
struct Impulses {
  double j_n, j_t, mu_bound, e_t, e_r;  // the last two over E0
};
Impulses impulses(const CollisionResult& r, double v, double b, double mu) {
  const double v_n = v * std::sqrt(1.0 - 0.25 * b * b), v_t = 0.5 * v * b;
  Impulses m;
  m.j_n = 0.5 * (1.0 + r.eps_n) * v_n;
  m.j_t = (1.0 + r.eps_t) * v_t / 6.0;
  m.mu_bound = mu * m.j_n;
  const double e0 = 0.25 * v * v;
  m.e_t = 0.25 * (r.eps_n * r.eps_n * v_n * v_n + (v_t - 2.0 * m.j_t) * (v_t - 2.0 * m.j_t)) / e0;
  m.e_r = m.j_t * m.j_t / 0.5 / e0;
  return m;
}

TEST(FrictionalCollision, FrictionBoundAndEnergyBudget) {
  const double v = 3.2e-4, b = 1.0;
  // mu = 0.5: the friction stops the contact point's slip (the disks end up rolling, eps_t ~ 0), within the
  // Coulomb bound J_t <= mu J_n.
  const auto r = head_on(v, 10.0, 0.5, core::default_steps_per_contact, b);
  const Impulses m = impulses(r, v, b, 0.5);
  EXPECT_GT(m.j_t, 0.0);
  EXPECT_LE(m.j_t, m.mu_bound);
  EXPECT_NEAR(r.eps_t, 0.0, 0.02);
  // mu = 0.02: mu F_n (< 1e-6) stays far below beta |v_t| = 1.6e-4, so the contact slides throughout and the
  // tangential impulse is the Coulomb limit itself.
  const auto sliding = head_on(v, 10.0, 0.02, core::default_steps_per_contact, b);
  const Impulses ms = impulses(sliding, v, b, 0.02);
  // 5e-3: the lever arms are r/2 = 1 - xi/2, not 1, and the line of centres turns during the contact
  // (measured 2.1e-3 below the bound).
  EXPECT_NEAR(ms.j_t, ms.mu_bound, 5e-3 * ms.mu_bound);
  std::printf(
      "mu 0.5: eps_t %.4f, J_t/(mu J_n) %.4f; mu 0.02: J_t/(mu J_n) %.5f; E_T %.6f vs %.6f, E_R %.3g vs "
      "%.3g\n",
      r.eps_t, m.j_t / m.mu_bound, ms.j_t / ms.mu_bound, r.energy_ratio_translational, m.e_t,
      r.energy_ratio_rotational, m.e_r);
  // The energy budget: the measured translational and rotational energies against the impulses' prediction
  for (const auto& [res, imp] : {std::pair{r, m}, std::pair{sliding, ms}}) {
    EXPECT_NEAR(res.energy_ratio_translational, imp.e_t, 2e-3);
    EXPECT_NEAR(res.energy_ratio_rotational, imp.e_r, 2e-3 * imp.e_r + 1e-9);
    EXPECT_LT(res.energy_ratio, 1.0);
  }
  // Smooth disks keep their tangential velocity: eps_t = -1 in this convention, up to the turn of the line of
  // centres during the contact (about v_t t_c / 2 = 3e-3 rad here), which mixes a little v_n into v_t.
  const auto smooth = head_on(v, 10.0, 0.0, core::default_steps_per_contact, b);
  EXPECT_NEAR(smooth.eps_t, -1.0, 1e-3);
  EXPECT_EQ(smooth.energy_ratio_rotational, 0.0);
}

TEST(CollideInput, RejectsBadSpeedAndImpactParameter) {
  using testing::HasSubstr;
  using testing::ThrowsMessage;
  CollisionSetup s;
  s.law = HertzViscoelastic::make(10.0, 1.0, 0.5);
  s.v = 0.0;
  EXPECT_THAT([&] { collide(s); },
              ThrowsMessage<InputError>(HasSubstr("collide: v = 0: the relative speed must be > 0")));
  s.v = 1e-4;
  s.b = 2.5;
  EXPECT_THAT([&] { collide(s); },
              ThrowsMessage<InputError>(HasSubstr("collide: b = 2.5: the impact parameter")));
}

}  // namespace
}  // namespace gb::sim
