// SPDX-License-Identifier: MIT
// The apparatus' external field (paper Sec. II; case file [field], core::FieldSpec): the ramps at the plate's
// edges and a slight tilt of the whole plate. Reduced units: length sigma, time tau, acceleration
// sigma/tau^2.
//
// The flat plate [x_lo, x_hi] x [y_lo, y_hi] is centred in the box; the rest of the box, out to its specular
// walls (the silicone strips at the ramps' outer edges), is the four ramps, bent up at theta (about 8 deg).
// The simulation is the motion projected on the plate's plane: a disk on a ramp feels the component of
// gravity along the ramp, g sin(theta), applied to its projected position. The projection uses g sin(theta)
// and neglects cos(theta) = 0.990 (for 8 deg) between a distance along the ramp and its projection (the exact
// projected acceleration is g sin(theta) cos(theta)): the disks are "specularly reflected by gravity", as the
// paper says, with a turning point off by 1 %.
//
// Acceleration of a disk whose centre is at (x, y):
//   a_x = g t_x + g sin(theta) ([x < x_lo] - [x > x_hi]),   a_y = g t_y + g sin(theta) ([y < y_lo] - [y >
//   y_hi])
// so in a corner both ramps act. The force on disk i is m_i a(x_i, y_i). Potential energy per unit mass:
//   U(x, y) = g sin(theta) (max(0, x_lo - x) + max(0, x - x_hi) + max(0, y_lo - y) + max(0, y - y_hi))
//             - g (t_x x + t_y y)                            (x, y from the box's corner (0, 0))
// The ramp force is a step at the plate's edge: velocity Verlet's energy error there is first order, of
// relative size ~ 2 g sin(theta) h / v per crossing (not O(h^2)); with the contact steps of the experiment's
// scenes (h ~ 0.1 tau, v ~ 1.7e-4 sigma/tau, g sin(theta) = 1.2e-9 sigma/tau^2) that is ~ 1e-6.
#pragma once

#include <algorithm>
#include <cmath>
#include <cstddef>

#include "core/case.hpp"
#include "sim/state.hpp"

namespace gb::sim {

struct Field {
  bool on = false;
  double a_ramp = 0.0;                                    // g sin(theta); 0 without ramps
  double x_lo = 0.0, x_hi = 0.0, y_lo = 0.0, y_hi = 0.0;  // the plate (the box without ramps)
  double ax = 0.0, ay = 0.0;                              // g (t_x, t_y)
  double ramp_width_x = 0.0, ramp_width_y = 0.0;          // one ramp's width in x and in y, sigma
  double diagonal = 0.0;                                  // the box's diagonal, sigma

  // The case's field in its box (off when spec.enabled is false).
  static Field from_case(const core::FieldSpec& spec, const core::BoxSpec& box);

  double acceleration_x(double x) const noexcept {
    return ax + a_ramp * (static_cast<double>(x < x_lo) - static_cast<double>(x > x_hi));
  }
  double acceleration_y(double y) const noexcept {
    return ay + a_ramp * (static_cast<double>(y < y_lo) - static_cast<double>(y > y_hi));
  }

  // U(x, y) above, sigma^2/tau^2.
  double potential(double x, double y) const noexcept {
    const double depth =
        std::max(0.0, x_lo - x) + std::max(0.0, x - x_hi) + std::max(0.0, y_lo - y) + std::max(0.0, y - y_hi);
    return a_ramp * depth - (ax * x + ay * y);
  }

  // The largest drop of U a disk can fall through inside the box (an upper bound), sigma^2/tau^2:
  // g sin(theta) (ramp width in x + ramp width in y) + g |t| (box diagonal).
  double largest_drop() const noexcept {
    return a_ramp * (ramp_width_x + ramp_width_y) + std::hypot(ax, ay) * diagonal;
  }
};

// Adds m_i a(x_i, y_i) to the forces of disks [lo, hi).
inline void add_field_forces(State& s, const Field& f, std::size_t lo, std::size_t hi) noexcept {
  // hot loop: no allocation, no virtual calls
  const Field g = f;  // a local copy: no aliasing with the outputs
  double* __restrict fx = s.fx.data();
  double* __restrict fy = s.fy.data();
  const double* __restrict x = s.x.data();
  const double* __restrict y = s.y.data();
  const double* __restrict m = s.mass.data();
  for (std::size_t i = lo; i < hi; ++i) {
    fx[i] += m[i] * g.acceleration_x(x[i]);
    fy[i] += m[i] * g.acceleration_y(y[i]);
  }
}

// Total potential energy of the field, sum_i m_i U(x_i, y_i), m sigma^2/tau^2 (0 when the field is off).
inline double field_energy(const State& s, const Field& f) {
  if (!f.on) return 0.0;
  double e = 0.0;
  for (std::size_t i = 0; i < s.size(); ++i)
    e += s.mass[i] * f.potential(s.x[i], s.y[i]);
  return e;
}

}  // namespace gb::sim
