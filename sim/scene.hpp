// SPDX-License-Identifier: MIT
// Scene generators and checks of initial conditions.
//
// Two equal clusters: the left one moves at +v0 along x, the right one (its mirror image in x) at -v0. They
// are placed so that the smallest surface-to-surface distance between a disk of one and a disk of the other
// is `gap`, and the pair is centred in the box. A cluster's size comes from n (the area n pi sigma^2 / phi0
// gives the shape's dimensions) or from its semi-axes. Packings:
//   hex_expanded       triangular lattice of spacing 2 sigma sqrt(phi_hex/phi0), phi_hex = pi/sqrt(12):
//                      no two disks touch; `jitter` displaces each site by up to jitter * (spacing - 2 sigma)/2
//                      in a random direction, so every gap stays open.
//   random_sequential  uniform random positions, each rejected if it overlaps a placed disk (jams near 0.547).
//   hex_vacancies      close-packed lattice (touching, spacing 2 sigma) with random sites left empty so that
//                      the area fraction is phi0: rows of touching disks carry a sound-speed wave.
// half_disk: the flat side faces away from the other cluster (the experiment's clusters rest against the
// rim).
#pragma once

#include "core/case.hpp"
#include "core/initial_conditions.hpp"

namespace gb::sim {

struct SceneReport {
  std::size_t n = 0;
  // Realised area fraction of one cluster, measured from the placed centres on their convex hull (the disks'
  // area inside the hull over the hull's area; scene.cpp): the lattice's or the vacancies' fraction, not the
  // requested phi0 echoed back.
  double phi0 = 0.0;
  double smallest_gap = 0.0;    // min over pairs of |r_ij| - R_i - R_j (negative: overlap), sigma
  double cluster_width = 0.0;   // extent of one cluster along x, sigma
  double cluster_height = 0.0;  // extent along y
};

core::InitialConditions generate_clusters(const core::ClusterSpec& spec, const core::BoxSpec& box,
                                          SceneReport* report = nullptr);

// Smallest gap between any two disks (infinity for fewer than two disks).
double smallest_gap(const core::InitialConditions& ic);

// Throws InputError when a disk lies outside the box (walls on) or two disks overlap by more than
// max_overlap; `where` names the source (the case file or the CSV).
void check_initial(const core::InitialConditions& ic, const core::BoxSpec& box, double max_overlap,
                   const std::string& where);

}  // namespace gb::sim
