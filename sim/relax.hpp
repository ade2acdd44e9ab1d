// SPDX-License-Identifier: MIT
// Minimal relaxation of measured initial states. Centres of close-packed disks detected in a film come with
// small overlaps (detection error ~ 1e-3 sigma and more); each overlap stores elastic energy that a run would
// release as a spurious burst of kinetic energy at t = 0. overlap_report() says how much; relax_overlaps()
// removes the overlaps larger than a tolerance by the smallest displacements.
//
// Elastic energy of an overlapping pair (the paper's Hertz potential, docs/model.md,
// sim/contact/laws/hertz_viscoelastic.hpp), reduced units (V0 = m c^2 = 1):
//   V(xi) = (2 V0 / 5) (xi / 2 sigma)^{5/2},  xi = R_i + R_j - |r_i - r_j|,
// whose derivative is the law's elastic force F_e = (V0 / 2 sigma) (xi / 2 sigma)^{3/2} (for any radii: the
// law has one Hertz constant).
//
// Method: projected Gauss-Seidel over the constraints xi_ij <= max_overlap (and, with walls, R_i <= x_i <=
// W - R_i, likewise y). A sweep visits every pair of a neighbour list (skin 0.5 sigma, rebuilt when a disk
// has moved a quarter sigma); a pair with xi > max_overlap has its two centres moved apart along their line
// of centres by (xi - max_overlap)/2 each, which leaves it at exactly max_overlap. That move is the
// least-norm correction of the one violated constraint: among all displacements (d_i, d_j) that bring the
// pair to xi = max_overlap, |d_i|^2 + |d_j|^2 is smallest for equal and opposite moves along the line of
// centres. A disk across a wall is put back on it (the least move that satisfies a wall constraint). Later
// moves can violate earlier constraints again, so sweeps repeat until one moves nothing (every overlap is
// then at most max_overlap + 1e-10 sigma, the round-off allowance) or max_iterations is reached. Disks that
// satisfy their constraints are never moved; the displacement is of the order of the overlaps, not of the
// packing.
#pragma once

#include <cstddef>

#include "core/case.hpp"
#include "core/initial_conditions.hpp"

namespace gb::sim {

// V(xi) above, m sigma^2/tau^2; 0 for xi <= 0.
double hertz_energy(double xi);

struct OverlapReport {
  std::size_t pairs = 0;         // overlapping pairs (xi > 0)
  double max_overlap = 0.0;      // largest xi, sigma (0 without overlap)
  double elastic_energy = 0.0;   // sum of V over the overlapping pairs, m sigma^2/tau^2
  double kinetic_energy = 0.0;   // the state's E_T (mass r^2), m sigma^2/tau^2
  double energy_fraction = 0.0;  // elastic / kinetic: infinity for a state at rest with overlaps, 0 without
};

OverlapReport overlap_report(const core::InitialConditions& ic);

struct RelaxResult {
  std::size_t moved = 0;          // disks displaced
  double rms_displacement = 0.0;  // over all disks, sigma
  double max_displacement = 0.0;  // sigma
  int iterations = 0;             // sweeps done (the last moves nothing when converged)
  bool converged = false;         // false: max_iterations reached with overlaps left
  OverlapReport before, after;
};

// Moves the centres of `ic` (velocities untouched) so that no overlap exceeds max_overlap (>= 0), keeping
// the disks inside `box` when its walls are specular.
RelaxResult relax_overlaps(core::InitialConditions& ic, double max_overlap, const core::BoxSpec& box,
                           int max_iterations = 100000);
// Without walls.
RelaxResult relax_overlaps(core::InitialConditions& ic, double max_overlap, int max_iterations = 100000);

}  // namespace gb::sim
