// SPDX-License-Identifier: MIT
// What a contact law sees of one touching pair, and what it returns (STYLE G3: pure kernels of typed inputs).
#pragma once

namespace gb::sim::contact {

struct Geometry {
  double delta;      // overlap xi = r_i + r_j - |r_ij| > 0, sigma
  double delta_dot;  // d(xi)/dt, sigma/tau (> 0 while the disks approach)
  double v_t;        // tangential relative velocity at the contact point, rotation included, sigma/tau
  double r_eff;      // effective radius R* = R_i R_j / (R_i + R_j), sigma (1/2 for two unit disks)
};

struct Force {
  double f_n;  // normal force on disk i along n = (r_i - r_j)/|r_i - r_j|, >= 0 (repulsive)
  double f_t;  // tangential force on disk i along t = z x n
};

}  // namespace gb::sim::contact
