// SPDX-License-Identifier: MIT
// Verlet neighbour list with a skin, built from a cell list. Each pair (i, j) within r_i + r_j + skin at
// build time is stored once (a half list, CSR by i). The list stays valid while no disk has moved more than
// skin/2 since the build: then no pair can have closed the gap of `skin` unseen. all_pairs() builds the same
// structure by brute force; it exists as the tests' reference.
#pragma once

#include <cstdint>
#include <vector>

#include "sim/state.hpp"

namespace gb::sim {

class NeighborList {
 public:
  explicit NeighborList(double skin = 0.3) : skin_(skin) {}

  // The cell list only, O(N): cell_order() is then valid. Throws NumericalError naming the disk when a
  // position is not finite (checked before any position is binned).
  void bin(const State& s);
  void build(const State& s);            // bin(), then the pairs, O(N)
  void build_all_pairs(const State& s);  // brute force, O(N^2), for tests

  // True when some disk moved more than skin/2 since the last build (or no build yet).
  bool needs_rebuild(const State& s) const;

  double skin() const { return skin_; }
  // A new skin (sigma, >= 0): the list is invalid until the next build (needs_rebuild() is true).
  void set_skin(double skin);
  std::size_t pair_count() const { return neighbors_.size(); }
  std::size_t builds() const { return builds_; }
  const std::vector<std::uint32_t>& start() const { return start_; }
  const std::vector<std::uint32_t>& neighbors() const { return neighbors_; }

  // Positions at the last build and the squared displacement (skin/2)^2 beyond which needs_rebuild() is true:
  // the integrator checks the displacement in its own pass over the disks (sim/simulation.cpp).
  const double* reference_x() const { return x0_.data(); }
  const double* reference_y() const { return y0_.data(); }
  double rebuild_limit2() const { return 0.25 * skin_ * skin_; }

  // After bin() or build(): the disks ordered by cell (rows of cells bottom to top, each left to right; by
  // index within a cell). Renumbering the disks in this order puts neighbours close in memory
  // (Simulation::set_cell_order).
  const std::vector<std::uint32_t>& cell_order() const { return cell_items_; }

  // Heap bytes held (capacity), scratch included.
  std::size_t bytes() const {
    return 4 * (start_.capacity() + neighbors_.capacity() + cell_start_.capacity() + cell_items_.capacity() +
                cell_of_.capacity()) +
           8 * (x0_.capacity() + y0_.capacity());
  }

 private:
  void remember_positions(const State& s);

  double skin_;
  std::vector<std::uint32_t> start_;  // pairs of i are neighbors_[start_[i] .. start_[i+1])
  std::vector<std::uint32_t> neighbors_;
  std::vector<double> x0_, y0_;  // positions at the last build
  std::vector<std::uint32_t> cell_start_, cell_items_,
      cell_of_;                  // cell list scratch, kept to avoid reallocation
  std::size_t nx_ = 0, ny_ = 0;  // cells of the last bin()
  std::size_t builds_ = 0;
};

}  // namespace gb::sim
