// SPDX-License-Identifier: MIT
// run.onset = "exact" (sim/contact/onset.hpp): the Hurwitz zeta values and the corrected quadrature against
// closed forms; eps_n's convergence order against the Runge-Kutta reference, with and without the treatment;
// momentum exact; and only the pairs whose contact just opened see a different force.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <vector>

#include "core/initial_conditions.hpp"
#include "sim/bench_scenes.hpp"
#include "sim/collide.hpp"
#include "sim/contact/force_loop.hpp"
#include "sim/contact/laws/hertz_viscoelastic.hpp"
#include "sim/contact/laws/linear_dashpot.hpp"
#include "sim/contact/onset.hpp"
#include "sim/simulation.hpp"

namespace gb::sim {
namespace {

using contact::HertzViscoelastic;
using core::Onset;

double zm(double x) {
  return contact::hurwitz_zeta_halves(x).m_half;
}
double z3(double x) {
  return contact::hurwitz_zeta_halves(x).m_three_half;
}
double zs(double s, double x) {
  return s == -0.5 ? zm(x) : z3(x);
}

TEST(Onset, HurwitzZetaAgainstClosedForms) {
  // zeta(s, 1) = zeta(s) (DLMF 25.11.2): zeta(-1/2) = -0.207886224977..., zeta(-3/2) = -0.025485201889...
  EXPECT_NEAR(zm(1.0), -0.2078862249773545, 1e-10);
  EXPECT_NEAR(z3(1.0), -0.0254852018898330, 1e-10);
  // zeta(s, 1/2) = (2^s - 1) zeta(s) (DLMF 25.11.11)
  EXPECT_NEAR(zm(0.5), (std::pow(2.0, -0.5) - 1.0) * -0.2078862249773545, 1e-10);
  // zeta(s, x) = x^{-s} + zeta(s, x + 1) (DLMF 25.11.3): the tail's truncation is the same at x and x + 1 only
  // if it is negligible
  for (const double s : {-0.5, -1.5}) {
    const double x = 0.3;
    EXPECT_NEAR(zs(s, x), std::pow(x, -s) + zs(s, x + 1.0), 1e-10);
  }
  // zeta(s, x) -> zeta(s, 1) as x -> 0 (the first summand x^{-s} vanishes): no jump where theta wraps
  EXPECT_NEAR(zm(1e-9), zm(1.0), 1e-4);
}

// The rectangle sum h sum_k f((k + theta) h) of f(tau) = tau^{1/2} e^{-tau}, whose integral is Gamma(3/2),
// corrected with the two terms of the onset's expansion (tau^{1/2} - tau^{3/2} + ...): the error falls from
// O(h^{3/2}) to O(h^{7/2}).
TEST(Onset, CorrectedRectangleRuleIntegratesASquareRootOnset) {
  const double exact = 0.5 * std::sqrt(M_PI);
  double worst_plain = 0.0;
  for (const double theta : {0.05, 0.3, 0.5, 0.8, 1.0}) {
    const double h = 0.05;
    double sum = 0.0;
    for (int k = 0; k < 2000; ++k) {
      const double t = (k + theta) * h;
      sum += h * std::sqrt(t) * std::exp(-t);
    }
    const double corrected = sum - (std::pow(h, 1.5) * zm(theta) - std::pow(h, 2.5) * z3(theta));
    worst_plain = std::max(worst_plain, std::abs(sum - exact));  // ~h^{3/2} zeta(-1/2, theta)
    EXPECT_LT(std::abs(corrected - exact), 1e-6) << theta;
  }
  EXPECT_GT(worst_plain, 1e-3);
}

double contact_time(double v) {
  return HertzViscoelastic::contact_time(HertzViscoelastic::make(0.0, 1.0, 0.0), 0.5, 0.5, v);
}

// The largest |eps_n - reference| over onsets at phases 0, 1/4, 1/2, 3/4 of a step, head-on, A = 10.
double worst_eps_error(Onset onset, double v, double steps, double reference) {
  double worst = 0.0;
  for (const double phase : {0.0, 0.25, 0.5, 0.75}) {
    CollisionSetup s;
    s.v = v;
    s.law = HertzViscoelastic::make(10.0, 1.0, 0.0);
    s.dt = contact_time(v) / steps;
    s.onset = onset;
    s.phase = phase;
    worst = std::max(worst, std::abs(collide(s).eps_n - reference));
  }
  return worst;
}

// eps_n against the paper's law integrated by Runge-Kutta at t_c/20000 (LinearDashpot::paper_eps_n), at t_c/100,
// /200, /400: the order of convergence (slope of log error against log steps) is below 1.5 without the
// treatment (the onset's h^{3/2}) and about 2 with it, and its error is a fraction of the plain one's.
TEST(Onset, ExactOnsetConvergesFasterAgainstTheRungeKuttaReference) {
  const double v = 3.2e-4;
  const double reference = contact::LinearDashpot::paper_eps_n(10.0, v);
  std::vector<double> none, exact;
  for (const double steps : {100.0, 200.0, 400.0}) {
    none.push_back(worst_eps_error(Onset::none, v, steps, reference));
    exact.push_back(worst_eps_error(Onset::exact, v, steps, reference));
  }
  const double order_none = std::log(none.front() / none.back()) / std::log(4.0);
  const double order_exact = std::log(exact.front() / exact.back()) / std::log(4.0);
  EXPECT_LT(order_none, 1.5);
  EXPECT_GT(order_exact, 1.8);
  EXPECT_LT(exact[1], 0.5 * none[1]);
  EXPECT_LT(exact[2], 0.25 * none[2]);
}

// The dashpot's jump gamma u at the onset, against the damped oscillator's closed form m_eff xi'' = -k xi - gamma xi'
// (m_eff = 1/2), xi(t0) = 0, xi'(t0) = u: xi'(t) = u e^{-eta t'} (cos w t' - (eta/w) sin w t'), t' = t - t0,
// eta = gamma/(2 m_eff), w^2 = k/m_eff - eta^2, read a quarter period into the contact (before its end, whose own
// jump the treatment leaves). The error is first order in dt without the treatment, second order with it.
TEST(Onset, ExactOnsetRemovesTheDashpotJump) {
  const contact::LinearDashpot::Params law{};
  const double u = 3.2e-4, m_eff = 0.5;
  const double eta = law.gamma() / (2.0 * m_eff), w = std::sqrt(law.k() / m_eff - eta * eta);
  const double t_c = M_PI / w;
  const auto worst = [&](Onset onset, double steps) {
    double err = 0.0;
    for (const double phase : {0.0, 0.25, 0.75}) {
      const double dt = t_c / steps;
      core::InitialConditions ic;
      const double d = 2.0 + (3.0 - phase) * u * dt;  // the surfaces meet at t0 = (3 - phase) dt
      ic.push_back(0, -0.5 * d, 0.0, 0.5 * u, 0.0, 0.0, 1.0);
      ic.push_back(1, 0.5 * d, 0.0, -0.5 * u, 0.0, 0.0, 1.0);
      Simulation sim(State::from_initial(ic), Box{0.0, 0.0, false}, law, dt);
      sim.set_onset(onset);
      const auto n = static_cast<std::int64_t>(3 + steps / 2);
      sim.advance(n);
      const double t = static_cast<double>(n) * dt - (3.0 - phase) * dt;
      const double exact = u * std::exp(-eta * t) * (std::cos(w * t) - eta / w * std::sin(w * t));
      err = std::max(err, std::abs(sim.state().vx[0] - sim.state().vx[1] - exact) / u);
    }
    return err;
  };
  const double none50 = worst(Onset::none, 50.0), none200 = worst(Onset::none, 200.0);
  const double exact50 = worst(Onset::exact, 50.0), exact200 = worst(Onset::exact, 200.0);
  EXPECT_LT(std::log(none50 / none200) / std::log(4.0), 1.3);
  EXPECT_GT(std::log(exact50 / exact200) / std::log(4.0), 1.7);
  EXPECT_LT(exact200, 0.1 * none200);
}

// An oblique collision with friction (b = 1 sigma, mu = 0.5): the corrected force acts on both disks, equal and
// opposite, so the total momentum stays 0 and the angular momentum b v/2, to round-off.
TEST(Onset, MomentumExact) {
  for (const double phase : {0.0, 0.4}) {
    CollisionSetup s;
    s.v = 3.2e-4;
    s.b = 1.0;
    s.law = HertzViscoelastic::make(10.0, 1.0, 0.5);
    s.onset = Onset::exact;
    s.phase = phase;
    s.dt = contact_time(s.v) / 25.0;
    const auto r = collide(s);
    EXPECT_LT(std::abs(r.px_after - r.px_before), 1e-17);
    EXPECT_LT(std::abs(r.py_after - r.py_before), 1e-17);
    EXPECT_NEAR(r.L_before, 0.5 * s.b * s.v, 1e-18);
    EXPECT_LT(std::abs(r.L_after - r.L_before), 1e-14 * r.L_before);
    EXPECT_GT(r.energy_ratio_rotational, 0.0);  // the friction acted
  }
}

// One force pass of a jammed packing with random velocities (seeded), at onset_h = 0 and at onset_h = dt: the
// forces differ exactly on the disks with a pair whose contact opened within the step (touching, approaching,
// and apart at the positions x - h v: found here independently, pair by pair), and nowhere else bit for bit; onset_h = 0 is the pass without the argument.
TEST(Onset, OnlyNewContactsChangeAndOffIsThePlainPass) {
  const auto law = HertzViscoelastic::make(10.0, 1.0, 0.5);
  State s = State::from_initial(make_bench_scene(BenchScene::jammed, 2000, 7).ic);
  NeighborList list(0.3);
  list.build(s);
  s.pvx = s.vx;
  s.pvy = s.vy;
  s.pomega = s.omega;
  const double h = 40.0;  // long enough that some touching pairs count as just opened
  contact::accumulate_forces<HertzViscoelastic>(law, s, list);
  const auto fx0 = s.fx, fy0 = s.fy, tq0 = s.torque;
  contact::accumulate_forces<HertzViscoelastic>(law, s, list, 0, s.size(), nullptr, false, 0.0);
  EXPECT_EQ(fx0, s.fx);
  EXPECT_EQ(tq0, s.torque);
  contact::accumulate_forces<HertzViscoelastic>(law, s, list, 0, s.size(), nullptr, false, h);
  std::vector<char> onset(s.size(), 0);
  std::size_t pairs = 0;
  for (std::size_t i = 0; i < s.size(); ++i) {
    for (auto k = list.start()[i]; k < list.start()[i + 1]; ++k) {
      const std::size_t j = list.neighbors()[k];
      const double dx = s.x[i] - s.x[j], dy = s.y[i] - s.y[j], r = std::hypot(dx, dy);
      const double dvx = s.vx[i] - s.vx[j], dvy = s.vy[i] - s.vy[j];
      const double xi = s.radius[i] + s.radius[j] - r;
      const double xi_prev = s.radius[i] + s.radius[j] - std::hypot(dx - h * dvx, dy - h * dvy);
      if (xi > 0.0 && xi_prev <= 0.0 && dvx * dx + dvy * dy < 0.0) {
        onset[i] = onset[j] = 1;
        ++pairs;
      }
    }
  }
  ASSERT_GT(pairs, 10u);
  std::size_t changed = 0;
  double sum_x = 0.0, sum_y = 0.0, scale = 0.0;
  for (std::size_t i = 0; i < s.size(); ++i) {
    const bool differs = s.fx[i] != fx0[i] || s.fy[i] != fy0[i] || s.torque[i] != tq0[i];
    EXPECT_EQ(differs, onset[i] != 0) << i;
    changed += differs;
    sum_x += s.fx[i];
    sum_y += s.fy[i];
    scale = std::max(scale, std::abs(s.fx[i]));
  }
  EXPECT_GT(changed, 10u);
  // Newton's third law for the corrected pairs too: the forces add up to zero (to round-off)
  EXPECT_LT(std::abs(sum_x), 1e-12 * scale * static_cast<double>(s.size()));
  EXPECT_LT(std::abs(sum_y), 1e-12 * scale * static_cast<double>(s.size()));
}

// The fused OpenMP loop with the treatment: two threads give one thread's state to round-off (the buffered
// shares of foreign pairs carry the corrected force), and the total momentum stays its start value, 0. The
// bench's two touching clusters at t_c/25 (dt = 1 tau): contacts open along their interface from the first step,
// and no disk reaches a wall.
TEST(Onset, ThreadsAgree) {
  const auto setup = make_bench_scene(BenchScene::approach, 600);
  const State s0 = State::from_initial(setup.ic);
  const auto run = [&](int threads) {
    Simulation sim(s0, setup.box, setup.law, 1.0);
    sim.set_onset(Onset::exact);
    sim.set_threads(threads);
    sim.advance(30);
    return sim.state();
  };
  const State a = run(1), b = run(2);
  double px = 0.0, py = 0.0, diff = 0.0, dv_max = 0.0;
  for (std::size_t i = 0; i < a.size(); ++i) {
    px += a.mass[i] * a.vx[i];
    py += a.mass[i] * a.vy[i];
    diff = std::max(diff, std::hypot(a.vx[i] - b.vx[i], a.vy[i] - b.vy[i]));
    dv_max = std::max(dv_max, std::hypot(a.vx[i] - s0.vx[i], a.vy[i] - s0.vy[i]));
  }
  EXPECT_GT(dv_max, 1e-5);  // the collisions happened
  EXPECT_LT(diff, 1e-9 * dv_max);
  EXPECT_LT(std::abs(px), 1e-13 * bench_speed * static_cast<double>(a.size()));
  EXPECT_LT(std::abs(py), 1e-13 * bench_speed * static_cast<double>(a.size()));
}

}  // namespace
}  // namespace gb::sim
