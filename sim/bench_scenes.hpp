// SPDX-License-Identifier: MIT
// The two scenes of `granbench bench` (docs/performance.md), both with the paper's model (the law's own
// defaults, sim/contact/laws/hertz_viscoelastic.hpp) and unit disks:
//   approach  two circular clusters of n/2 disks each (hexagonal lattice expanded to phi0 = 0.71, no disk
//             touches another) moving at +-1.6e-4 along x, just touching (gap 0), centred in a box four
//             times their extent with specular walls: the cost of free flight and neighbour search.
//   jammed    a hexagonal packing of n disks (rows of `cols` disks, the box about square) at spacing
//             2 (1 - 5e-4), so every neighbour pair overlaps by 1e-3 sigma, with random velocities of r.m.s.
//             speed 1.6e-4 (zero mean), filling a box with specular walls (the outer disks touch the walls).
// The disks are in generation order (id = index); the simulation may reorder them.
#pragma once

#include <cstdint>
#include <string_view>

#include "core/initial_conditions.hpp"
#include "core/keyword.hpp"
#include "sim/contact/law_list.hpp"
#include "sim/integrate/velocity_verlet.hpp"

namespace gb::sim {

enum class BenchScene { approach, jammed };

struct BenchSetup {
  core::InitialConditions ic;
  Box box;
  contact::AnyLawParams law;
  double dt = 0.0;  // auto_time_step(law, state, default_steps_per_contact, default_friction_dt_fraction)
};

inline constexpr double bench_speed = 1.6e-4;  // sigma/tau: cluster speed (approach), r.m.s. speed (jammed)
inline constexpr double bench_phi0 = 0.71;     // approach: area fraction inside a cluster
inline constexpr double bench_jammed_spacing = 2.0 * (1.0 - 5e-4);  // jammed: lattice spacing, sigma

inline constexpr core::Keyword<BenchScene> bench_scenes[] = {{"approach", BenchScene::approach},
                                                             {"jammed", BenchScene::jammed}};

// Throws InputError ("scene = ...", with the valid names) for an unknown name.
BenchScene parse_bench_scene(std::string_view name);
std::string_view bench_scene_name(BenchScene s);

// n >= 2 disks (approach: n rounded down to even); throws InputError naming `n` otherwise. seed: the jammed
// scene's velocities.
BenchSetup make_bench_scene(BenchScene scene, std::size_t n, std::uint64_t seed = 1);

}  // namespace gb::sim
