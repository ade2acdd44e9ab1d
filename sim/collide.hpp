// SPDX-License-Identifier: MIT
// One binary collision of two unit disks, integrated with the same scheme as every run: the calibration tool
// (ε_n against a measured restitution) and the verification bench of the contact law.
//
// Disk 0 starts at (-d/2, -b/2) moving at +v/2 along x, disk 1 at (d/2, b/2) moving at -v/2, with d such that
// the surfaces are a few steps apart. Definitions, with n the unit vector from disk 1 to disk 0 and t = z x n
// at the start (before) and at the end (after) of the overlap:
//   eps_n = -v_n'/v_n,  v_n = (v_0 - v_1).n
//   eps_t = -v_t'/v_t,  v_t = (v_0 - v_1).t - sigma (omega_0 + omega_1)   (-1: smooth disks; 0: rolling)
//   energy ratio = (E_T + E_R) after / (E_T + E_R) before; contact time = duration of overlap (interpolated).
// The conserved quantities are measured on the integrated state (sim::observe), not assumed: at the start the
// total momentum is (0, 0) and the angular momentum about the centre of mass L = m (x vy - y vx) summed over
// the disks = b v / 2 (m = 1); after the contact they differ from that by the integration's round-off only
// (the contact point's lever arms add up to the centre distance, sim/contact/force_loop.hpp).
//   P = sum_i m_i v_i;  L = sum_i m_i (r_i - r_cm) x v_i + I_i omega_i,  I_i = m_i r_i^2 / 2.
#pragma once

#include <cstdint>
#include <optional>

#include "sim/contact/law_list.hpp"
#include "sim/state.hpp"

namespace gb::sim {

struct CollisionSetup {
  double v = 0.0;  // relative speed, sigma/tau
  double b = 0.0;  // impact parameter, sigma (0 <= b < 2)
  contact::AnyLawParams law;
  std::optional<double> dt;  // empty: auto (t_c / steps_per_contact, friction-capped)
  double steps_per_contact = core::default_steps_per_contact;
  double friction_fraction = core::default_friction_dt_fraction;
  core::Integrator integrator = core::Integrator::verlet;  // run.integrator
  core::Onset onset = core::Onset::none;                   // run.onset
  // Where the onset falls in a step: the surfaces start (3 - phase) v dt apart, so they meet phase dt before the
  // third step's end (0 <= phase < 1; 0: at a step, as always before this option).
  double phase = 0.0;
};

struct CollisionResult {
  double eps_n = 0.0;
  double eps_t = 0.0;  // NaN for a head-on collision (no tangential velocity)
  double energy_ratio = 0.0;
  double energy_ratio_translational = 0.0;  // E_T after / E before
  double energy_ratio_rotational = 0.0;     // E_R after / E before
  double contact_time = 0.0;                // tau
  double max_overlap = 0.0;                 // sigma
  double dt = 0.0;
  std::int64_t steps = 0;
  // Total momentum (m sigma/tau) and angular momentum about the pair's centre of mass, spin included
  // (m sigma^2/tau), at the start (before the contact) and at the end (after the separation).
  double px_before = 0.0, py_before = 0.0, px_after = 0.0, py_after = 0.0;
  double L_before = 0.0, L_after = 0.0;
};

CollisionResult collide(const CollisionSetup& setup);

// The two unit disks as collide() starts them: disk 0 at (-d/2, -b/2) moving at +v/2 along x, disk 1 at
// (d/2, b/2) at -v/2, the surfaces (3 - phase) v dt apart; dt the setup's, or the auto step of the pair;
// max_steps collide()'s bound on each phase (until the touch, then until the separation). InputError for a
// bad v, b or phase. The LAMMPS export of a [pairs] case starts its collisions from the same state.
struct CollisionStart {
  State state;
  double dt = 0.0;
  std::int64_t max_steps = 0;
};
CollisionStart collision_start(const CollisionSetup& setup);

}  // namespace gb::sim
