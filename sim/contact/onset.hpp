// SPDX-License-Identifier: MIT
// The contact's onset (run.onset = "exact"): the impulse of a pair's first step of contact, corrected so that the
// step's sum of forces integrates the force's singular rise exactly.
//
// Velocity Verlet (integrate/velocity_verlet.hpp) changes a pair's relative velocity over a contact by
// h sum_k F(t_k), the forces sampled at the steps: a rectangle (trapezoidal) rule for the impulse Int F dt. At the
// onset the force is not smooth: with tau the time since the surfaces met, and u the approach speed,
//   Hertz + viscoelastic   F = sqrt(2R* xi) (k xi + (3/2) k A xi') = a tau^{1/2} + b tau^{3/2} + O(tau^2),
//                          a = sqrt(2R*) (3/2) k A u^{3/2},  b = sqrt(2R*) k u^{5/2}
//   linear spring-dashpot  F = gamma u + O(tau)                      (a jump)
// and the rule's error is set by where the onset falls between two steps. For F = tau^alpha near tau = 0 and the
// first sample at tau = theta h (0 < theta <= 1), the generalised Euler-Maclaurin formula (Navot, J. Math. Phys.
// 40, 271 (1961); Lyness & Ninham, Math. Comp. 21, 162 (1967)) gives
//   h sum_{k>=0} F((k + theta) h) - Int_0 F dtau = h^{1+alpha} zeta(-alpha, theta) + (terms of the far end)
// with zeta(s, theta) = sum_{k>=0} (k + theta)^{-s} the Hurwitz zeta function (analytically continued): an error
// of order h^{3/2} for the square root (h for a jump), a fraction of the contact's whole impulse whatever the step.
// That is the dt^1.2 convergence of eps_n at "none" (docs/model.md, "Time step").
//
// The treatment removes those terms at the pair's first sample in contact: its normal force becomes
//   F_n + dF,  dF = -(a h^{1/2} zeta(-1/2, theta) + b h^{3/2} zeta(-3/2, theta))      (Hertz)
//              dF = -gamma u (1/2 - theta)                     (dashpot; zeta(0, theta) = 1/2 - theta)
// so that the steps' sum of impulses equals Int F dt up to O(h^2) (Hertz) and O(h^2) (dashpot: the tau^1 term
// needs the pair's mass, not a law input). The friction sees the corrected normal force (F_t = mu F_n while the
// contact slides, as it does at its onset). dF acts along n on i and -n on j like the pair's force: momentum and
// angular momentum stay exact.
//
// The first sample is found without history (contact/force_loop.hpp, detail::correct_onsets): the pair touches
// at the step's end and did not at its start (the positions x - h v, v the step's drift velocity), and theta is
// the overlap's linear interpolation between the two, xi / (xi - xi_prev). Exactly one sample per contact is
// corrected; a pair that separates and touches again is a new contact. A disk mirrored at a wall within the step
// is not moved back through the wall for the test (its pairs there are judged from the mirrored position).
#pragma once

#include <cmath>

namespace gb::sim::contact {

// The Hurwitz zeta function zeta(s, x) = sum_{k>=0} (k + x)^{-s} at s = -1/2 and s = -3/2 (analytic
// continuation), x > 0: the first `terms` summands, then the Euler-Maclaurin tail at y = x + terms (DLMF 25.11.43),
//   zeta(s, y) = y^{1-s}/(s-1) + y^{-s}/2 + sum_{j=1..4} B_2j/(2j)! s(s+1)...(s+2j-2) y^{-s-2j+1},
// B_2 = 1/6, B_4 = -1/30, B_6 = 1/42, B_8 = -1/30. Both values share the square roots of x + k (square roots and
// products only, no pow: it runs once per new contact); absolute error about 1e-11 with 6 summands.
// zeta(-1/2, 1) = zeta(-1/2) = -0.2078862250, zeta(-3/2, 1) = -0.0254852019 (DLMF 25.11.2, 25.6).
struct ZetaHalves {
  double m_half;        // zeta(-1/2, x)
  double m_three_half;  // zeta(-3/2, x)
};
inline ZetaHalves hurwitz_zeta_halves(double x) noexcept {
  constexpr int terms = 6;
  double s1 = 0.0, s3 = 0.0;
  for (int k = 0; k < terms; ++k) {
    const double z = x + k, r = std::sqrt(z);
    s1 += r;      // z^{1/2}
    s3 += z * r;  // z^{3/2}
  }
  const double y = x + terms, r = std::sqrt(y), iy = 1.0 / y;
  const double b2 = 1.0 / 6.0, b4 = -1.0 / 30.0, b6 = 1.0 / 42.0, b8 = -1.0 / 30.0;
  // the tail's terms: y^{1-s}/(s-1) + y^{-s}/2 + sum_j c_j(s) y^{-s-2j+1}, with y^{-s} = r (s = -1/2) or y r
  const auto tail = [&](double s, double y_ms) {
    double t = y_ms * y / (s - 1.0) + 0.5 * y_ms;
    double coeff = s, pw = y_ms * iy;  // s (s+1)...(s+2j-2) and y^{-s-2j+1}
    t += b2 / 2.0 * coeff * pw;
    coeff *= (s + 1.0) * (s + 2.0);
    pw *= iy * iy;
    t += b4 / 24.0 * coeff * pw;
    coeff *= (s + 3.0) * (s + 4.0);
    pw *= iy * iy;
    t += b6 / 720.0 * coeff * pw;
    coeff *= (s + 5.0) * (s + 6.0);
    pw *= iy * iy;
    t += b8 / 40320.0 * coeff * pw;
    return t;
  };
  return {s1 + tail(-0.5, r), s3 + tail(-1.5, y * r)};
}

}  // namespace gb::sim::contact
