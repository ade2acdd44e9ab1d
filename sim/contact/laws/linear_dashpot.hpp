// SPDX-License-Identifier: MIT
// The linear spring-dashpot contact (model.law = "linear_dashpot"): the normal model most DEM codes default to
// (Cundall & Strack, Geotechnique 29, 47 (1979); LAMMPS pair gran/hooke), with velocity-independent restitution,
// and the paper's friction (Burton, Lu & Nagel (2013), Eq. 3) unchanged.
//
// Reduced units (sigma, m, tau; sim/contact/laws/hertz_viscoelastic.hpp):
//   normal     F_n = k xi + gamma dxi/dt          (not clamped: the classical law, whose restitution is the closed
//                                                  form below; near the end of a contact it pulls a little)
//   friction   F_t = -sgn(v_t) min(beta |v_t|, mu max(0, F_n))
// For a pair of reduced mass m_eff the contact is a damped oscillator, omega0^2 = k/m_eff, eta = gamma/(2 m_eff):
//   t_c   = pi / omega,  omega = sqrt(omega0^2 - eta^2)               (independent of the impact speed)
//   eps_n = exp(-eta t_c) = exp(-pi eta / omega)                      (independent of the impact speed)
// Its parameters are mapped to the paper's law at the scene's impact speed v_impact, for two unit disks
// (m_eff = 1/2): t_c is the Hertz contact time of the paper's law there (HertzViscoelastic::contact_time) and
// eps_n the paper's law's restitution there (paper_eps_n: its head-on collision integrated finely; 0.2141 at
// A = 10, v = 3.2e-4), inverted as
//   omega = pi/t_c,  eta = -omega ln(eps_n)/pi,  k = m_eff (omega^2 + eta^2),  gamma = 2 m_eff eta.
// Keys ([model]): A (the paper's damping whose eps_n is matched, default 10), v_impact (sigma/tau, default 3.2e-4,
// the paper's 2 v0), eps_n (0 = from A; or given), beta, mu (the paper's 1 and 0.5): a case of the paper's law
// switches with `--set model.law=linear_dashpot` alone. k and gamma are the same for every pair: disks of other radii or masses get another t_c
// and eps_n (the law knows no masses). Stability: the explicit spring needs dt << t_c; the friction branch is
// the paper's law's, dt < 2 m_t/beta.
#pragma once

#include <algorithm>
#include <array>
#include <cmath>
#include <limits>
#include <string_view>

#include <fmt/format.h>

#include "core/error.hpp"
#include "core/params.hpp"
#include "sim/contact/geometry.hpp"
#include "sim/contact/law_parameter.hpp"
#include "sim/contact/laws/hertz_viscoelastic.hpp"

namespace gb::sim::contact {

struct LinearDashpot {
  static constexpr std::string_view name = "linear_dashpot";
  static constexpr int history_size = 0;

  static constexpr std::array<LawParameter, 5> parameters{{
      {"A", 10.0, core::Accept::non_negative, "tau",
       "the paper's law's damping A whose eps_n at v_impact is matched"},
      {"v_impact", 3.2e-4, core::Accept::positive, "sigma/tau",
       "impact speed at which t_c and eps_n are matched"},
      {"eps_n", 0.0, core::Accept::non_negative, "1",
       "normal restitution in (0, 1]; 0: the paper's law's at v_impact"},
      {"beta", 1.0, core::Accept::non_negative, "m/tau", "friction velocity scale beta"},
      {"mu", 0.5, core::Accept::non_negative, "1", "friction coefficient mu"},
  }};

  // The paper's law's eps_n of a head-on collision of two unit disks at v (m_eff = 1/2, no friction in a head-on
  // collision): m_eff xi'' = -max(0, sqrt(xi) (k xi + (3/2) k A xi')), xi(0) = 0, xi'(0) = v, integrated with
  // classical Runge-Kutta at t_c/20000 until xi < 0 again (interpolated), eps_n = -xi'/v.
  static double paper_eps_n(double A, double v) {
    const double k = HertzViscoelastic::hertz_k;
    const auto acc = [&](double xi, double xd) {
      return xi <= 0.0 ? 0.0 : -2.0 * std::max(0.0, std::sqrt(xi) * (k * xi + 1.5 * k * A * xd));
    };
    const double h =
        HertzViscoelastic::contact_time(HertzViscoelastic::make(0.0, 1.0, 0.0), 0.5, 0.5, v) / 20000.0;
    double xi = 0.0, xd = v;
    for (int n = 0; n < 10000000; ++n) {
      const double k1x = xd, k1v = acc(xi, xd);
      const double k2x = xd + 0.5 * h * k1v, k2v = acc(xi + 0.5 * h * k1x, k2x);
      const double k3x = xd + 0.5 * h * k2v, k3v = acc(xi + 0.5 * h * k2x, k3x);
      const double k4x = xd + h * k3v, k4v = acc(xi + h * k3x, k4x);
      const double xi1 = xi + h / 6.0 * (k1x + 2.0 * k2x + 2.0 * k3x + k4x);
      const double xd1 = xd + h / 6.0 * (k1v + 2.0 * k2v + 2.0 * k3v + k4v);
      if (n > 0 && xi1 <= 0.0) return -xd1 / v;  // free flight after the contact: xi' is constant
      xi = xi1;
      xd = xd1;
    }
    return 1.0;
  }

  class Params {
   public:
    using Law = LinearDashpot;
    Params()
        : Params(parameters[0].fallback, parameters[1].fallback, parameters[2].fallback,
                 parameters[3].fallback, parameters[4].fallback) {}
    // eps_n = 0: the paper's law's at v_impact with damping A.
    Params(double A, double v_impact, double eps_n, double beta, double mu)
        : eps_n_(eps_n > 0.0 ? eps_n : paper_eps_n(A, v_impact)), v_impact_(v_impact), beta_(beta), mu_(mu) {
      const double t_c =
          HertzViscoelastic::contact_time(HertzViscoelastic::make(0.0, beta, mu), 0.5, 0.5, v_impact);
      const double omega = M_PI / t_c;
      const double eta = -omega * std::log(eps_n_) / M_PI;
      k_ = 0.5 * (omega * omega + eta * eta);
      gamma_ = 2.0 * 0.5 * eta;
    }
    double eps_n() const { return eps_n_; }
    double v_impact() const { return v_impact_; }
    double beta() const { return beta_; }
    double mu() const { return mu_; }
    double k() const { return k_; }          // m/tau^2
    double gamma() const { return gamma_; }  // m/tau

   private:
    double eps_n_, v_impact_, beta_, mu_, k_ = 0.0, gamma_ = 0.0;
  };

  static Params from_params(const core::ParamTable& t) {
    std::array<double, parameters.size()> v{};
    for (std::size_t k = 0; k < parameters.size(); ++k)
      v[k] = t.get(std::string(parameters[k].key), parameters[k].fallback, parameters[k].accept);
    if (v[2] > 1.0)
      throw InputError(fmt::format("{}.eps_n = {}: must be in (0, 1] (0: from A)", t.where(), v[2]));
    return Params(v[0], v[1], v[2], v[3], v[4]);
  }

  [[nodiscard]] static Force evaluate(const Params& p, const Geometry& g) noexcept {
    const double f_n = p.k() * g.delta + p.gamma() * g.delta_dot;
    const double f_t = std::min(p.beta() * std::abs(g.v_t), p.mu() * std::max(0.0, f_n));
    return {f_n, g.v_t > 0.0 ? -f_t : f_t};
  }

  // The force of a pair's first step of contact with the onset's impulse error removed (contact/onset.hpp): the
  // dashpot's jump gamma u at the onset (u = xi'), sampled first at theta h into the contact, adds
  // h gamma u zeta(0, theta) = h gamma u (1/2 - theta) to the steps' sum of impulses; F_n - gamma u (1/2 - theta)
  // removes it. The spring's O(tau) rise (an O(h^2) term, which needs the pair's mass) is left.
  [[nodiscard]] static Force evaluate_onset(const Params& p, const Geometry& g, double theta,
                                            double) noexcept {
    const double f_n = p.k() * g.delta + p.gamma() * g.delta_dot * (0.5 + theta);
    const double f_t = std::min(p.beta() * std::abs(g.v_t), p.mu() * std::max(0.0, f_n));
    return {f_n, g.v_t > 0.0 ? -f_t : f_t};
  }

  // The undamped spring's half period pi sqrt(m_eff/k) (shorter than the damped t_c: the auto step's bound).
  static double contact_time(const Params& p, double m_eff, double, double) {
    return M_PI * std::sqrt(m_eff / p.k());
  }

  static double elastic_energy(const Params& p, double, double xi) { return 0.5 * p.k() * xi * xi; }
  static double impact_speed(const Params& p, double m_eff, double r_eff, double xi, double xi_dot) {
    return std::sqrt(xi_dot * xi_dot + 2.0 * elastic_energy(p, r_eff, xi) / m_eff);
  }
  static bool conservative(const Params& p) { return p.gamma() == 0.0 && (p.mu() == 0.0 || p.beta() == 0.0); }

  static double max_stable_dt(const Params& p, double m_t) {
    if (p.beta() <= 0.0 || p.mu() <= 0.0) return std::numeric_limits<double>::infinity();
    return 2.0 * m_t / p.beta();
  }
};

}  // namespace gb::sim::contact
