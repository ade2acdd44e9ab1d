// SPDX-License-Identifier: MIT
#include "sim/neighbor/skin.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <vector>

#include "sim/neighbor/neighbor_list.hpp"

namespace gb::sim {

double skin_grid_value(int k) noexcept {
  return skin_grid_min * std::pow(10.0, static_cast<double>(k) / 20.0);
}

SkinChoice choose_skin(const State& s, double dt, double v_max, double default_skin, const SkinCosts& costs) {
  const std::size_t n = s.size();
  // The gaps of every pair that does not touch and lies within the largest skin considered, sorted.
  NeighborList wide(std::max(skin_grid_max, default_skin));
  wide.build(s);
  std::vector<double> gaps;
  gaps.reserve(wide.pair_count());
  const auto& start = wide.start();
  const auto& nbr = wide.neighbors();
  for (std::size_t i = 0; i < n; ++i) {
    for (auto k = start[i]; k < start[i + 1]; ++k) {
      const std::size_t j = nbr[k];
      const double g = std::hypot(s.x[i] - s.x[j], s.y[i] - s.y[j]) - s.radius[i] - s.radius[j];
      if (g >= 0.0) gaps.push_back(g);
    }
  }
  std::sort(gaps.begin(), gaps.end());
  const double per_disk = n > 0 ? 1.0 / static_cast<double>(n) : 0.0;
  const auto evaluate = [&](double skin) {
    SkinChoice c;
    c.skin = skin;
    const auto listed = std::lower_bound(gaps.begin(), gaps.end(), skin) - gaps.begin();  // gaps < skin
    c.pairs_per_disk = static_cast<double>(listed) * per_disk;
    const double drift = v_max * dt;  // sigma per step of the fastest disk
    c.steps_between_builds =
        drift > 0.0 ? std::max(1.0, 0.5 * skin / drift) : std::numeric_limits<double>::infinity();
    c.cost = 1.0 + costs.pair * c.pairs_per_disk + costs.build / c.steps_between_builds;
    return c;
  };
  if (!(v_max > 0.0)) return evaluate(default_skin);
  SkinChoice best = evaluate(skin_grid_value(0));
  for (int k = 1; k <= skin_grid_steps; ++k) {
    const SkinChoice c = evaluate(skin_grid_value(k));
    if (c.cost < best.cost) best = c;
  }
  return best;
}

}  // namespace gb::sim
