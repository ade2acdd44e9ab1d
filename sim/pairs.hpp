// SPDX-License-Identifier: MIT
// A [pairs] case (paper Sec. IV A): isolated two-disk collisions, each its own short run through
// sim::collide with the case's [model] law and [run] step settings, written to pairs.csv (docs/formats.md).
//
// The paper tracked 15 collisions of dry-ice disks at relative speeds 30-80 cm/s and found
// E_final/E_initial = 0.1-0.6, momentum and angular momentum conserved (Fig. 2), and eps_n ~ 0.78 for the
// most elastic (head-on) ones. Here `count` collisions are drawn at random and 3 head-on calibration
// collisions (b = 0 at speed_lo, (speed_lo + speed_hi)/2 and speed_hi) are added.
//
// The draws, documented so that they do not depend on the standard library's distributions: one
// std::mt19937_64 seeded with pairs.seed (its output sequence is fixed by the C++ standard); each uniform is
// u = (g() >> 11) * 2^-53 in [0, 1); per collision, in this order,
//   speed  = speed_lo  + (speed_hi  - speed_lo)  u1     (sigma/tau)
//   impact = impact_lo + (impact_hi - impact_lo) u2     (b / (2 sigma); sim::collide gets b = 2 impact sigma)
#pragma once

#include <cstdint>
#include <filesystem>
#include <random>
#include <vector>

#include "core/case.hpp"
#include "sim/collide.hpp"

namespace gb::sim {

struct PairDraw {
  double speed = 0.0;   // sigma/tau
  double impact = 0.0;  // b / (2 sigma)
};

// The `count` random collisions of `pairs`, as documented above.
std::vector<PairDraw> draw_pairs(const core::PairsSpec& pairs);

// One uniform in [0, 1) from the generator: (g() >> 11) * 2^-53.
double uniform01(std::mt19937_64& g);

// One collision of a [pairs] case: the draw (or head-on calibration) and what sim::collide made of it.
struct PairCollision {
  bool head_on = false;
  PairDraw draw;
  CollisionResult result;
};

// Every collision of `c` (c.is_pairs()), in pairs.csv's order: the `count` random draws, then the 3 head-on
// calibrations; each through sim::collide with the case's [model] law and [run] step settings.
std::vector<PairCollision> collide_pairs(const core::Case& c);

// The collision of `c` at relative speed `speed` (sigma/tau) and impact parameter `impact` (b / (2 sigma)) with
// the case's law (`law`, contact::make_law(c.model)) and [run] step settings: what collide_pairs runs.
CollisionSetup pair_setup(const core::Case& c, const contact::AnyLawParams& law, double speed, double impact);

struct PairsReport {
  std::size_t random = 0;      // random collisions run
  std::size_t head_on = 0;     // head-on calibration collisions run
  double seconds = 0.0;        // wall time
  std::filesystem::path file;  // out_dir/pairs.csv
};

// Runs every collision of `c` (c.is_pairs()) and writes out_dir/pairs.csv atomically: a comment line
// `# granbench <version>: case <name>; reduced units`, the header
// `kind,speed,impact,energy_ratio,eps_n,eps_t,px_before,py_before,px_after,py_after,L_before,L_after` and one
// row per collision (kind = random or head_on; %.17g; eps_t is nan for head-on rows). Throws InputError for a
// case that is not a pairs case, NumericalError when a collision does not complete.
PairsReport run_pairs(const core::Case& c, const std::filesystem::path& out_dir);

}  // namespace gb::sim
