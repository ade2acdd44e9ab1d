// SPDX-License-Identifier: MIT
// The experiment's release scene (paper Sec. II; case file [initial] source = "release"): clusters of
// close-packed disks held at rest a few cm up the ramps ([field.ramps], sim/field.hpp) and released at t = 0.
//
// One cluster (core::ReleaseClusterSpec) in its own frame: u across the ramp, from the cluster's flat side
// toward the plate; w along the ramp's edge. The sites of a triangular lattice of spacing d = 2 sigma (1 +
// gap) with rows parallel to the edge, row k at u = k d sqrt(3)/2, w = (j + (k mod 2)/2) d (k >= 0: the
// plate's side of the flat line u = 0, the line included). The cluster is the n sites nearest the flat side's
// middle point (0, 0), ranked by the integer 4 |site|^2 / d^2 = (2j + k mod 2)^2 + 3 k^2 (ties by k, then j),
// so that the choice is exact and repeatable: a half-disk, flat side toward the ramp's outer wall, round side
// toward the plate. Its lowest disk (largest u) sits up_slope beyond the plate's edge, the flat side's middle
// at `offset` from the edge's middle. Every disk at rest (v = 0, omega = 0). Radii uniform in [1 -
// radius_spread, 1] sigma (mt19937_64 seeded by `seed`; all 1 when radius_spread = 0), masses r^2
// (sim/state.hpp); since no radius exceeds sigma, neighbours at spacing 2 sigma (1 + gap) never overlap.
#pragma once

#include <string>
#include <vector>

#include "core/case.hpp"
#include "core/initial_conditions.hpp"
#include "sim/scene.hpp"

namespace gb::sim {

// The clusters in the order given, ids 0, 1, ... cluster after cluster. Throws InputError naming
// `where`:line and the cluster (initial.release.cluster[k]) when a disk lies outside the box or off its ramp
// (beyond the plate's edge across the ramp, and within the plate's extent along it: not in a corner).
core::InitialConditions generate_release(const std::vector<core::ReleaseClusterSpec>& clusters,
                                         const core::BoxSpec& box, const core::FieldSpec& field,
                                         const std::string& where, SceneReport* report = nullptr);

}  // namespace gb::sim
