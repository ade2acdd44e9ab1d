// SPDX-License-Identifier: MIT
#include "sim/collide.hpp"

#include <cmath>
#include <limits>

#include "core/error.hpp"
#include "sim/simulation.hpp"

namespace gb::sim {

namespace {
struct PairFrame {
  double nx, ny, vn, vt;
};
PairFrame pair_frame(const State& s) {
  const double dx = s.x[0] - s.x[1], dy = s.y[0] - s.y[1];
  const double r = std::hypot(dx, dy);
  const double nx = dx / r, ny = dy / r;
  const double dvx = s.vx[0] - s.vx[1], dvy = s.vy[0] - s.vy[1];
  return {nx, ny, dvx * nx + dvy * ny,
          -dvx * ny + dvy * nx - (s.omega[0] * s.radius[0] + s.omega[1] * s.radius[1])};
}
double overlap(const State& s) {
  return s.radius[0] + s.radius[1] - std::hypot(s.x[0] - s.x[1], s.y[0] - s.y[1]);
}
double energy(const State& s) {
  double e = 0.0;
  for (std::size_t i = 0; i < 2; ++i) {
    e += 0.5 * s.mass[i] * (s.vx[i] * s.vx[i] + s.vy[i] * s.vy[i]) +
         0.5 * s.inertia[i] * s.omega[i] * s.omega[i];
  }
  return e;
}
}  // namespace

CollisionStart collision_start(const CollisionSetup& setup) {
  if (!(setup.v > 0.0) || !std::isfinite(setup.v)) {
    throw InputError(fmt::format("collide: v = {}: the relative speed must be > 0", setup.v));
  }
  if (!(setup.b >= 0.0 && setup.b < 2.0)) {
    throw InputError(fmt::format("collide: b = {}: the impact parameter must be in [0, 2) sigma", setup.b));
  }
  if (!(setup.phase >= 0.0 && setup.phase < 1.0)) {
    throw InputError(
        fmt::format("collide: phase = {}: the onset's place in a step must be in [0, 1)", setup.phase));
  }
  core::InitialConditions ic;
  ic.push_back(0, 0.0, 0.0, 0.5 * setup.v, 0.0, 0.0, 1.0);
  ic.push_back(1, 0.0, 0.0, -0.5 * setup.v, 0.0, 0.0, 1.0);
  State s = State::from_initial(ic);
  const double dt =
      setup.dt ? *setup.dt : auto_time_step(setup.law, s, setup.steps_per_contact, setup.friction_fraction);
  const double start_gap = (3.0 - setup.phase) * setup.v * dt;
  const double d = std::sqrt((2.0 + start_gap) * (2.0 + start_gap) - setup.b * setup.b);
  s.x = {-0.5 * d, 0.5 * d};
  s.y = {-0.5 * setup.b, 0.5 * setup.b};
  const double t_hint = contact::visit_law(setup.law, [&]<class Law>(const typename Law::Params& p) {
    return Law::contact_time(p, 0.5, 0.5, setup.v);
  });
  const auto max_steps = static_cast<std::int64_t>(1000.0 * (t_hint + start_gap / setup.v) / dt) + 100000;
  return {std::move(s), dt, max_steps};
}

CollisionResult collide(const CollisionSetup& setup) {
  auto [s, dt, max_steps] = collision_start(setup);
  Simulation sim(std::move(s), Box{0.0, 0.0, false}, setup.law, dt);
  sim.set_integrator(setup.integrator);
  sim.set_onset(setup.onset);
  const double e0 = energy(sim.state());
  const PairFrame before = pair_frame(sim.state());
  const auto obs_before = sim.observe();

  CollisionResult out;
  out.dt = dt;
  double prev = overlap(sim.state());
  double t_start = std::numeric_limits<double>::quiet_NaN();
  bool touched = false;
  while (sim.step() < max_steps) {
    sim.advance(1);
    const double now = overlap(sim.state());
    if (!touched && now > 0.0) {
      touched = true;
      t_start = sim.time() - dt * now / (now - prev);
    }
    if (touched) out.max_overlap = std::max(out.max_overlap, now);
    if (touched && now <= 0.0) {
      out.contact_time = sim.time() - dt * (-now) / (prev - now) - t_start;
      break;
    }
    prev = now;
  }
  if (!touched || !(out.contact_time > 0.0)) {
    throw NumericalError(fmt::format("collide: the disks did not {} within {} steps of dt = {}",
                                     touched ? "separate" : "touch", max_steps, dt));
  }
  const PairFrame after = pair_frame(sim.state());
  const auto obs = sim.observe();
  out.steps = sim.step();
  out.eps_n = -after.vn / before.vn;
  out.eps_t = std::abs(before.vt) > 0.0 ? -after.vt / before.vt : std::numeric_limits<double>::quiet_NaN();
  out.energy_ratio = energy(sim.state()) / e0;
  out.energy_ratio_translational = obs.E_T / e0;
  out.energy_ratio_rotational = obs.E_R / e0;
  out.px_before = obs_before.momentum_x;
  out.py_before = obs_before.momentum_y;
  out.L_before = obs_before.angular_momentum;
  out.px_after = obs.momentum_x;
  out.py_after = obs.momentum_y;
  out.L_after = obs.angular_momentum;
  return out;
}

}  // namespace gb::sim
