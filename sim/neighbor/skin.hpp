// SPDX-License-Identifier: MIT
// The neighbour list's skin chosen from the scene (run.skin = "auto", `granbench bench --skin auto`).
//
// A pair (i, j) is listed when its gap g = r - R_i - R_j is below the skin s at the build, and the list is
// rebuilt when a disk has moved more than s/2 since (NeighborList): a small skin lists few pairs that do not
// touch, a large one rebuilds rarely. The rule minimises the cost of a step per disk, in units of one
// free-flight disk-step (a step of a disk with no listed pair: the integrator's pass and the force loop's
// visit; measured, docs/performance.md):
//
//   cost(s) = 1 + c_pair P(s)/N + c_build / n(s),        n(s) = max(1, (s/2) / (v_max dt))
//
//   P(s)     the pairs that do not touch and have 0 < g < s in the current state (the contacts are listed at
//            every skin and cost the same): the state's gap distribution stands for the one at later builds
//   n(s)     the steps between two rebuilds when the fastest disk (speed v_max) flies straight
//   c_pair   the cost of a listed pair that does not touch (the force loop's distance test), per disk-step
//   c_build  the cost of a rebuild per disk (cell list, the pairs, the renumbering by cell), per disk-step
//
// over the geometric grid s_k = 0.01 * 10^(k/20) sigma, k = 0..40 (0.01 to 1 sigma, 12 % apart); ties go to
// the smaller skin. The skin never decides whether a contact is seen (the displacement check does, for any
// skin), only what the run costs. When no disk moves (v_max = 0) the default skin is returned.
#pragma once

#include <cstddef>

#include "sim/state.hpp"

namespace gb::sim {

inline constexpr double skin_grid_min = 0.01;  // sigma
inline constexpr double skin_grid_max = 1.0;   // sigma
inline constexpr int skin_grid_steps = 40;     // grid points after the first: 20 a decade

// The rule's two costs, in free-flight disk-steps (one free-flight disk-step is 8 ns of CPU on this machine),
// measured by `granbench bench` at N = 1e4, one thread (docs/performance.md, "The skin"): a listed pair that
// does not touch 2.3 ns (approach at skin 0.3 against 0.25), a rebuild 53-82 ns per disk on approach and 89 ns
// on jammed (skins of 0.0004 and 0.002 sigma, a rebuild every 11 and 51 steps, against none).
struct SkinCosts {
  double pair = 0.3;    // c_pair: one listed pair that does not touch
  double build = 10.0;  // c_build: one rebuild, per disk
};

struct SkinChoice {
  double skin = 0.0;                  // sigma
  double pairs_per_disk = 0.0;        // P(skin)/N: listed pairs that do not touch, per disk
  double steps_between_builds = 0.0;  // n(skin); infinite when no disk moves
  double cost = 0.0;                  // cost(skin), free-flight disk-steps
};

// The grid point k of the rule, 0 <= k <= skin_grid_steps.
double skin_grid_value(int k) noexcept;

// The rule above for the state `s` at step dt (tau) with v_max (sigma/tau) the fastest speed a disk is
// expected to reach (Simulation passes the fastest disk's, raised by a field's largest drop as auto dt does).
// default_skin is returned (with its P and n) when v_max is 0. O(N): one list build at the largest skin.
SkinChoice choose_skin(const State& s, double dt, double v_max, double default_skin,
                       const SkinCosts& costs = SkinCosts{});

}  // namespace gb::sim
