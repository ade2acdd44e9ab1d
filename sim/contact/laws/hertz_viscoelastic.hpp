// SPDX-License-Identifier: MIT
// The paper's contact law: Hertz elasticity, viscoelastic normal damping and regularised Coulomb friction.
// Burton, Lu & Nagel, PRE 88, 062204 (2013), Eqs. (1)-(3), doi:10.1103/PhysRevE.88.062204; the damping is that of
// Brilliantov et al., PRE 53, 5382 (1996).
//
// Reduced units: length sigma (disk radius), mass m, time tau = sigma sqrt(m/V0); so V0 = 1.
//   overlap        xi = R_i + R_j - r  (= 2 sigma - r for two unit disks)                  [sigma]
//   elastic        V = (2 V0/5) (xi/2sigma)^{5/2},  F_e = -dV/dr = (V0/2sigma)(xi/2sigma)^{3/2} = k xi^{3/2},
//                  k = V0 / (2sigma)^{5/2} = 2^{-5/2}                                      [m sigma/tau^2]
//   radii          k* = k sqrt(2 R*/sigma),  R* = R_i R_j/(R_i + R_j)                      (Hertz: F ~ sqrt(R*))
//   viscous        F_v = A (dxi/dt) dF_e/dxi = (3/2) k* A xi^{1/2} dxi/dt           (Eq. 2; A is a time, [tau])
//   normal         F_n = max(0, F_e + F_v)
//   friction       F_t = -sgn(v_t) min(beta |v_t|, mu F_n)                 (Eq. 3; beta [m/tau], mu [1])
// v_t is the relative tangential velocity at the contact point with the disks' rotation included.
//
// Unequal radii: the paper's disks are equal (R* = sigma/2) and its Eq. (1) is the Hertz force of that pair.
// Hertz's force between curved bodies is (4/3) E* sqrt(R*) xi^{3/2} (Johnson, Contact Mechanics (1985),
// Eq. 4.23), so the stiffness is scaled by sqrt(2 R*/sigma), with the paper's constant at R* = sigma/2:
// two unit disks give exactly the force of Eq. (1) (the factor is sqrt(1) = 1). The damping of Eq. (2) is
// A dF_e/dxi and scales with it. Masses go as R^2 (sim/state.hpp).
//
// The clamp F_n >= 0: while the disks separate, F_v < 0 can exceed F_e near the end of a contact; the paper's
// sum would then attract. We clamp it, so a contact never pulls (Poeschel & Schwager, Computational Granular
// Dynamics (2005), Sec. 2.3), and the friction bound mu F_n uses the clamped force.
//
// Parameters (case file [model], reduced; `parameters` below is their one definition): A >= 0 (paper 10),
// beta >= 0 (paper 1), mu >= 0 (paper 0.5). Valid while xi << sigma (Hertz). No history: F_t depends on v_t
// only, so the law needs no tangential spring. Stability: the viscous friction branch is
// dv_t/dt = -beta v_t / m_t, explicit-step stable for dt < 2 m_t/beta (m_t = m/6 for two equal disks:
// 1/m_t = 2/m + 2 sigma^2/I).
#pragma once

#include <algorithm>
#include <array>
#include <cmath>
#include <limits>
#include <string_view>

#include "core/params.hpp"
#include "sim/contact/geometry.hpp"
#include "sim/contact/law_parameter.hpp"
#include "sim/contact/onset.hpp"

namespace gb::sim::contact {

struct HertzViscoelastic {
  static constexpr std::string_view name = "hertz_viscoelastic";
  static constexpr int history_size = 0;

  // k = 2^{-5/2}: the Hertz constant in reduced units (two unit disks).
  static constexpr double hertz_k = 0.17677669529663687;

  // The law's parameters with the paper's values (Sec. III) as defaults.
  static constexpr std::array<LawParameter, 3> parameters{{
      {"A", 10.0, core::Accept::non_negative, "tau", "viscous relaxation time A"},
      {"beta", 1.0, core::Accept::non_negative, "m/tau", "friction velocity scale beta"},
      {"mu", 0.5, core::Accept::non_negative, "1", "friction coefficient mu"},
  }};

  // A, beta, mu and what is set up once from them (STYLE G4). Built only through its constructors, so the
  // damping coefficient always belongs to A: Params{} is the paper's law, damped.
  class Params {
   public:
    using Law = HertzViscoelastic;
    Params() : Params(parameters[0].fallback, parameters[1].fallback, parameters[2].fallback) {}
    Params(double A, double beta, double mu) : A_(A), beta_(beta), mu_(mu), k_damp_(1.5 * hertz_k * A) {}

    double A() const { return A_; }
    double beta() const { return beta_; }
    double mu() const { return mu_; }
    double k_damp() const { return k_damp_; }  // (3/2) k A

   private:
    double A_, beta_, mu_, k_damp_;
  };

  static Params make(double A, double beta, double mu) { return Params(A, beta, mu); }

  static Params from_params(const core::ParamTable& t) {
    std::array<double, parameters.size()> v{};
    for (std::size_t k = 0; k < parameters.size(); ++k)
      v[k] = t.get(std::string(parameters[k].key), parameters[k].fallback, parameters[k].accept);
    return Params(v[0], v[1], v[2]);
  }

  // The pair's stiffness factor sqrt(2 R*): 1 exactly for two unit disks.
  static double radius_factor(double r_eff) noexcept { return std::sqrt(2.0 * r_eff); }

  [[nodiscard]] static Force evaluate(const Params& p, const Geometry& g) noexcept {
    // sqrt(2 R* xi): one square root; for R* = 1/2 the product is xi itself, so unit disks get sqrt(xi) exactly
    const double sqrt_xi = std::sqrt(2.0 * g.r_eff * g.delta);
    const double f_n = std::max(0.0, sqrt_xi * (hertz_k * g.delta + p.k_damp() * g.delta_dot));
    const double f_t = std::min(p.beta() * std::abs(g.v_t), p.mu() * f_n);
    return {f_n, g.v_t > 0.0 ? -f_t : f_t};
  }

  // The force of a pair's first step of contact with the onset's impulse error removed (contact/onset.hpp):
  // theta in (0, 1] the fraction of the step h spent in contact, u = xi' the approach speed,
  //   F_n + dF,  dF = -sqrt(2R*) u^{3/2} ((3/2) k A h^{1/2} zeta(-1/2, theta) + k u h^{3/2} zeta(-3/2, theta)),
  // and the friction bound mu (F_n + dF).
  [[nodiscard]] static Force evaluate_onset(const Params& p, const Geometry& g, double theta,
                                            double h) noexcept {
    const double c = radius_factor(g.r_eff);
    const double u = g.delta_dot;
    const double a = c * p.k_damp() * u * std::sqrt(u);  // F = a tau^{1/2} + b tau^{3/2} + ...
    const double b = c * hertz_k * u * u * std::sqrt(u);
    const ZetaHalves z = hurwitz_zeta_halves(theta);
    const double sqrt_h = std::sqrt(h);
    const double df = -(a * sqrt_h * z.m_half + b * h * sqrt_h * z.m_three_half);
    const double sqrt_xi = std::sqrt(2.0 * g.r_eff * g.delta);
    const double f_n = std::max(0.0, sqrt_xi * (hertz_k * g.delta + p.k_damp() * g.delta_dot) + df);
    const double f_t = std::min(p.beta() * std::abs(g.v_t), p.mu() * f_n);
    return {f_n, g.v_t > 0.0 ? -f_t : f_t};
  }

  // Duration of an elastic (A = 0) head-on contact of reduced mass m_eff and effective radius r_eff at
  // approach speed v, with k* = k sqrt(2 r_eff):
  //   xi_max = (5 m_eff v^2 / (4 k*))^{2/5}
  //   t_c    = 2 (xi_max/v) Int_0^1 dx / sqrt(1 - x^{5/2}) = 2 (xi_max/v) sqrt(pi) Gamma(7/5) / Gamma(9/10)
  static double contact_time(const Params& p, double m_eff, double r_eff, double v) {
    static const double integral = std::sqrt(M_PI) * std::tgamma(1.4) / std::tgamma(0.9);
    return 2.0 * max_overlap(p, m_eff, r_eff, v) / v * integral;
  }
  static double max_overlap(const Params&, double m_eff, double r_eff, double v) {
    return std::pow(5.0 * m_eff * v * v / (4.0 * hertz_k * radius_factor(r_eff)), 0.4);
  }

  // The impact speed of a pair in contact, from the elastic invariant u0^2 = xi_dot^2 + 2 V(xi)/m_eff with
  // V = (2/5) k* xi^{5/2}: the approach speed the pair had when the contact opened, had it been elastic (a damped
  // contact has lost energy, so this is a little below its true impact speed). For the adaptive step.
  static double impact_speed(const Params& p, double m_eff, double r_eff, double xi, double xi_dot) {
    return std::sqrt(xi_dot * xi_dot + 2.0 * elastic_energy(p, r_eff, xi) / m_eff);
  }

  // The elastic energy stored in an overlap xi: V = (2/5) k* xi^{5/2} (m sigma^2/tau^2).
  static double elastic_energy(const Params&, double r_eff, double xi) {
    return 0.4 * hertz_k * radius_factor(r_eff) * xi * xi * std::sqrt(xi);  // xi^{5/2} without pow
  }

  // No dissipation: A = 0 and no friction (mu = 0 or beta = 0). The run's energy check applies then.
  static bool conservative(const Params& p) { return p.A() == 0.0 && (p.mu() == 0.0 || p.beta() == 0.0); }

  // The largest step for which the explicit viscous friction branch is stable, for tangential mass m_t.
  static double max_stable_dt(const Params& p, double m_t) {
    if (p.beta() <= 0.0 || p.mu() <= 0.0) return std::numeric_limits<double>::infinity();
    return 2.0 * m_t / p.beta();
  }
};

}  // namespace gb::sim::contact
