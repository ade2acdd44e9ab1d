// SPDX-License-Identifier: MIT
#include "sim/neighbor/neighbor_list.hpp"

#include <algorithm>
#include <cmath>

#include "core/error.hpp"

namespace gb::sim {

void NeighborList::remember_positions(const State& s) {
  x0_ = s.x;
  y0_ = s.y;
  ++builds_;
}

void NeighborList::set_skin(double skin) {
  GB_ASSERT(skin >= 0.0 && std::isfinite(skin), "skin = {}", skin);
  skin_ = skin;
  x0_.clear();
  y0_.clear();
}

bool NeighborList::needs_rebuild(const State& s) const {
  const std::size_t n = s.size();
  if (x0_.size() != n) return true;
  const double limit2 = rebuild_limit2();
  for (std::size_t i = 0; i < n; ++i) {
    const double dx = s.x[i] - x0_[i];
    const double dy = s.y[i] - y0_[i];
    if (dx * dx + dy * dy > limit2) return true;
  }
  return false;
}

void NeighborList::build_all_pairs(const State& s) {
  const std::size_t n = s.size();
  cell_items_.resize(n);
  for (std::size_t i = 0; i < n; ++i)
    cell_items_[i] = static_cast<std::uint32_t>(i);
  start_.assign(n + 1, 0);
  neighbors_.clear();
  for (std::size_t i = 0; i < n; ++i) {
    start_[i] = static_cast<std::uint32_t>(neighbors_.size());
    for (std::size_t j = i + 1; j < n; ++j) {
      const double dx = s.x[i] - s.x[j];
      const double dy = s.y[i] - s.y[j];
      const double cut = s.radius[i] + s.radius[j] + skin_;
      if (dx * dx + dy * dy < cut * cut) neighbors_.push_back(static_cast<std::uint32_t>(j));
    }
  }
  start_[n] = static_cast<std::uint32_t>(neighbors_.size());
  remember_positions(s);
}

void NeighborList::bin(const State& s) {
  const std::size_t n = s.size();
  GB_ASSERT(n < (std::size_t{1} << 31), "too many disks for 32-bit indices: {}", n);
  cell_of_.resize(n);
  cell_items_.resize(n);
  if (n == 0) {
    nx_ = ny_ = 0;
    cell_start_.assign(1, 0);
    return;
  }
  // Before any arithmetic on the positions: a NaN or infinite coordinate cast to a cell index is undefined
  // behaviour, and would make the grid's bounding box meaningless.
  for (std::size_t i = 0; i < n; ++i) {
    if (!std::isfinite(s.x[i]) || !std::isfinite(s.y[i])) {
      throw NumericalError(fmt::format("disk {} (id {}) is at ({}, {}): a position that is not finite", i,
                                       i < s.id.size() ? s.id[i] : static_cast<std::int64_t>(i), s.x[i],
                                       s.y[i]));
    }
  }
  const auto [xmin_it, xmax_it] = std::minmax_element(s.x.begin(), s.x.end());
  const auto [ymin_it, ymax_it] = std::minmax_element(s.y.begin(), s.y.end());
  const double r_max = *std::max_element(s.radius.begin(), s.radius.end());
  const double cell = 2.0 * r_max + skin_;
  const double xmin = *xmin_it, ymin = *ymin_it;
  // The grid covers the disks' bounding box, not the box: a scene in a huge box costs no empty cells. A disk
  // flung far away (finite, but a grid of more than 2^31 cells) is a numerical failure too, checked before
  // the cell counts are cast to integers.
  const double cells_x = std::floor((*xmax_it - xmin) / cell) + 1.0;
  const double cells_y = std::floor((*ymax_it - ymin) / cell) + 1.0;
  if (!(cells_x * cells_y < 0x1p31)) {
    const auto far = cells_x >= cells_y ? (std::abs(*xmax_it) > std::abs(xmin) ? xmax_it : xmin_it)
                                        : (std::abs(*ymax_it) > std::abs(ymin) ? ymax_it : ymin_it);
    const auto i = static_cast<std::size_t>(far - (cells_x >= cells_y ? s.x.begin() : s.y.begin()));
    throw NumericalError(
        fmt::format("disk {} (id {}) is at ({:.6g}, {:.6g}): the disks span {:.3g} x {:.3g} "
                    "sigma, too far apart for the cell grid",
                    i, i < s.id.size() ? s.id[i] : static_cast<std::int64_t>(i), s.x[i], s.y[i],
                    *xmax_it - xmin, *ymax_it - ymin));
  }
  nx_ = static_cast<std::size_t>(cells_x);
  ny_ = static_cast<std::size_t>(cells_y);

  cell_start_.assign(nx_ * ny_ + 1, 0);
  for (std::size_t i = 0; i < n; ++i) {
    const auto cx = std::min(nx_ - 1, static_cast<std::size_t>((s.x[i] - xmin) / cell));
    const auto cy = std::min(ny_ - 1, static_cast<std::size_t>((s.y[i] - ymin) / cell));
    cell_of_[i] = static_cast<std::uint32_t>(cy * nx_ + cx);
    ++cell_start_[cell_of_[i] + 1];
  }
  for (std::size_t c = 0; c < nx_ * ny_; ++c)
    cell_start_[c + 1] += cell_start_[c];
  std::vector<std::uint32_t> fill(cell_start_.begin(), cell_start_.end() - 1);
  for (std::size_t i = 0; i < n; ++i)
    cell_items_[fill[cell_of_[i]]++] = static_cast<std::uint32_t>(i);
}

void NeighborList::build(const State& s) {
  bin(s);
  const std::size_t n = s.size();
  const std::size_t nx = nx_, ny = ny_;
  start_.assign(n + 1, 0);
  neighbors_.clear();
  if (n == 0) {
    remember_positions(s);
    return;
  }

  // Each pair once: j in the same cell with j > i, or in one of the four "forward" cells.
  static constexpr int forward[4][2] = {{1, 0}, {-1, 1}, {0, 1}, {1, 1}};
  for (std::size_t i = 0; i < n; ++i) {
    start_[i] = static_cast<std::uint32_t>(neighbors_.size());
    const std::size_t c = cell_of_[i];
    const auto cx = static_cast<long>(c % nx);
    const auto cy = static_cast<long>(c / nx);
    const auto consider = [&](std::size_t j) {
      const double dx = s.x[i] - s.x[j];
      const double dy = s.y[i] - s.y[j];
      const double cut = s.radius[i] + s.radius[j] + skin_;
      if (dx * dx + dy * dy < cut * cut) neighbors_.push_back(static_cast<std::uint32_t>(j));
    };
    for (auto k = cell_start_[c]; k < cell_start_[c + 1]; ++k) {
      if (cell_items_[k] > i) consider(cell_items_[k]);
    }
    for (const auto& d : forward) {
      const long ox = cx + d[0], oy = cy + d[1];
      if (ox < 0 || oy < 0 || ox >= static_cast<long>(nx) || oy >= static_cast<long>(ny)) continue;
      const auto o = static_cast<std::size_t>(oy) * nx + static_cast<std::size_t>(ox);
      for (auto k = cell_start_[o]; k < cell_start_[o + 1]; ++k)
        consider(cell_items_[k]);
    }
  }
  start_[n] = static_cast<std::uint32_t>(neighbors_.size());
  remember_positions(s);
}

}  // namespace gb::sim
