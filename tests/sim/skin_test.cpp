// SPDX-License-Identifier: MIT
// The skin chosen from the scene (sim/neighbor/skin.hpp): the rule against costs computed by hand on a lattice
// whose gaps are known, and the list it gives against the all-pairs reference at every step of a run in which
// disks approach at the scene's largest speed.
#include "sim/neighbor/skin.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <random>
#include <set>
#include <utility>
#include <vector>

#include "core/case.hpp"
#include "core/error.hpp"
#include "sim/contact/force_loop.hpp"
#include "sim/contact/laws/hertz_viscoelastic.hpp"
#include "sim/simulation.hpp"

namespace gb::sim {
namespace {

using contact::HertzViscoelastic;

// A hexagonal patch of unit disks at spacing 2 + gap (every nearest-neighbour pair has that gap; the next
// neighbours are at (2 + gap) sqrt(3) - 2 > 1.5 sigma), all moving at (vx, 0).
State lattice(std::size_t rows, std::size_t cols, double gap, double vx) {
  const double d = 2.0 + gap;
  core::InitialConditions ic;
  std::int64_t id = 0;
  for (std::size_t r = 0; r < rows; ++r) {
    for (std::size_t c = 0; c < cols; ++c) {
      const double x = 10.0 + d * (static_cast<double>(c) + 0.5 * static_cast<double>(r % 2));
      const double y = 10.0 + d * std::sqrt(3.0) / 2.0 * static_cast<double>(r);
      ic.push_back(id++, x, y, vx, 0.0, 0.0, 1.0);
    }
  }
  return State::from_initial(ic);
}

// Nearest-neighbour pairs of the lattice (each once): 3 per disk in the bulk, fewer on the edges.
double lattice_pairs_per_disk(std::size_t rows, std::size_t cols) {
  const double n = static_cast<double>(rows * cols);
  const double horizontal = static_cast<double>(rows * (cols - 1));
  const double diagonal = static_cast<double>((rows - 1) * (2 * cols - 1));
  return (horizontal + diagonal) / n;
}

TEST(SkinRule, TheGridIsGeometricFromOneHundredthToOneSigma) {
  EXPECT_DOUBLE_EQ(skin_grid_value(0), 0.01);
  EXPECT_DOUBLE_EQ(skin_grid_value(20), 0.1);
  EXPECT_DOUBLE_EQ(skin_grid_value(skin_grid_steps), 1.0);
  EXPECT_NEAR(skin_grid_value(28), 0.01 * std::pow(10.0, 1.4), 1e-15);  // 0.2512, the point below gap 0.26
}

// Slow disks: rebuilds are rare, so the rule keeps the lattice's pairs (gap 0.26) out of the list with the
// largest grid skin below the gap. By hand: below the gap cost(s) = 1 + c_build 2 v dt / s falls with s; at
// s >= 0.26 every neighbour pair joins (c_pair * about 2.8 per disk), far more than the rebuilds saved.
TEST(SkinRule, SlowLatticeKeepsItsPairsOut) {
  const double v = 1.6e-4, dt = 0.12, gap = 0.26;
  const State s = lattice(12, 10, gap, v);
  const SkinCosts costs{0.5, 25.0};  // not the defaults: the rule with costs of its own
  const SkinChoice c = choose_skin(s, dt, v, core::default_skin, costs);
  EXPECT_EQ(c.skin, skin_grid_value(28));
  EXPECT_EQ(c.pairs_per_disk, 0.0);
  EXPECT_DOUBLE_EQ(c.steps_between_builds, 0.5 * skin_grid_value(28) / (v * dt));
  EXPECT_DOUBLE_EQ(c.cost, 1.0 + 25.0 * v * dt * 2.0 / skin_grid_value(28));
}

// Fast disks: with v dt = 0.05 sigma a skin of 0.25 rebuilds every 2.5 steps (cost 1 + 25/2.5 = 11); at 1 sigma
// every 10 steps with the lattice's pairs listed (1 + 0.5 * 2.8 + 2.5 = 4.9): the largest grid skin wins, and
// it lists exactly the nearest-neighbour pairs.
TEST(SkinRule, FastLatticeTakesTheLargestSkin) {
  const std::size_t rows = 12, cols = 10;
  const State s = lattice(rows, cols, 0.26, 0.5);
  const SkinChoice c = choose_skin(s, 0.1, 0.5, core::default_skin, SkinCosts{0.5, 25.0});
  EXPECT_EQ(c.skin, skin_grid_value(skin_grid_steps));
  EXPECT_NEAR(c.pairs_per_disk, lattice_pairs_per_disk(rows, cols), 1e-12);
  EXPECT_DOUBLE_EQ(c.steps_between_builds, 10.0);
  EXPECT_NEAR(c.cost, 1.0 + 0.5 * lattice_pairs_per_disk(rows, cols) + 2.5, 1e-12);
}

TEST(SkinRule, DisksAtRestKeepTheDefault) {
  const State s = lattice(4, 4, 0.26, 0.0);
  const SkinChoice c = choose_skin(s, 0.1, 0.0, 0.3);
  EXPECT_EQ(c.skin, 0.3);
  EXPECT_NEAR(c.pairs_per_disk, lattice_pairs_per_disk(4, 4), 1e-12);  // gap 0.26 < 0.3: all listed
  EXPECT_TRUE(std::isinf(c.steps_between_builds));
}

// A gas of n disks (phi ~ 0.3, random speeds up to v_max, seeded) with two extra disks flying head-on at
// v_max each: the auto skin's list, rebuilt as the run goes, gives at every step exactly the touching pairs
// and the forces of the all-pairs reference (forces to round-off: the sums run in another order).
State gas(std::size_t n, double box, double v_max, std::uint64_t seed) {
  std::mt19937_64 rng(seed);
  std::uniform_real_distribution<double> pos(2.0, box - 2.0), unit(-1.0, 1.0);
  core::InitialConditions ic;
  std::vector<std::pair<double, double>> placed;
  const auto free_at = [&](double x, double y) {
    return std::all_of(placed.begin(), placed.end(),
                       [&](const auto& p) { return std::hypot(p.first - x, p.second - y) > 2.02; });
  };
  // The head-on pair in the middle, 0.5 sigma apart.
  placed.push_back({0.5 * box - 1.25, 0.5 * box});
  placed.push_back({0.5 * box + 1.25, 0.5 * box});
  ic.push_back(0, placed[0].first, placed[0].second, v_max, 0.0, 0.0, 1.0);
  ic.push_back(1, placed[1].first, placed[1].second, -v_max, 0.0, 0.0, 1.0);
  while (ic.size() < n + 2) {
    const double x = pos(rng), y = pos(rng);
    if (!free_at(x, y)) continue;
    placed.push_back({x, y});
    double vx = 0.0, vy = 0.0;
    do {
      vx = unit(rng);
      vy = unit(rng);
    } while (vx * vx + vy * vy > 1.0);
    ic.push_back(static_cast<std::int64_t>(ic.size()), x, y, 0.7 * v_max * vx, 0.7 * v_max * vy,
                 1e-4 * unit(rng), 1.0);
  }
  return State::from_initial(ic);
}

std::set<std::pair<std::int64_t, std::int64_t>> touching(const State& s, const NeighborList& list) {
  std::set<std::pair<std::int64_t, std::int64_t>> out;
  for (std::size_t i = 0; i + 1 < list.start().size(); ++i) {
    for (auto k = list.start()[i]; k < list.start()[i + 1]; ++k) {
      const std::size_t j = list.neighbors()[k];
      const double rsum = s.radius[i] + s.radius[j];
      const double dx = s.x[i] - s.x[j], dy = s.y[i] - s.y[j];
      if (dx * dx + dy * dy < rsum * rsum)
        out.insert({std::min(s.id[i], s.id[j]), std::max(s.id[i], s.id[j])});
    }
  }
  return out;
}

// 150 disks: with 100, a list rebuilt only after a disk moved the full skin (instead of half of it) happens to
// miss no contact in this run; with 150 it misses one at step 1013.
TEST(AutoSkin, NeverMissesAContactAgainstAllPairs) {
  const double v_max = 2e-3, box = 40.0;
  State s0 = gas(150, box, v_max, 3);
  const contact::AnyLawParams law = HertzViscoelastic::Params{};
  const double dt = auto_time_step(law, s0, 200.0, 0.5);
  Simulation sim(s0, Box{box, box, true}, law, dt, std::nullopt);
  sim.set_cell_order(true);
  ASSERT_TRUE(sim.auto_skin());
  EXPECT_LT(sim.skin(), core::default_skin);  // a gas this slow gets a thinner skin than the default
  const std::size_t builds0 = sim.neighbors().builds();
  std::size_t contact_steps = 0;
  const auto& p = std::get<HertzViscoelastic::Params>(law);
  for (int step = 0; step < 1500; ++step) {
    sim.advance(1);
    const State& s = sim.state();
    NeighborList all(0.0);  // brute force, no skin: exactly the touching pairs
    all.build_all_pairs(s);
    const auto expected = touching(s, all);
    ASSERT_EQ(touching(s, sim.neighbors()), expected) << "step " << step;
    contact_steps += expected.empty() ? 0 : 1;
    State ref = s;
    contact::accumulate_forces<HertzViscoelastic>(p, ref, all, 0, ref.size(), nullptr);
    double f_max = 1e-300;
    for (std::size_t i = 0; i < s.size(); ++i)
      f_max = std::max({f_max, std::abs(ref.fx[i]), std::abs(ref.fy[i])});
    for (std::size_t i = 0; i < s.size(); ++i) {
      ASSERT_NEAR(s.fx[i], ref.fx[i], 1e-12 * f_max) << "step " << step << " disk " << i;
      ASSERT_NEAR(s.fy[i], ref.fy[i], 1e-12 * f_max) << "step " << step << " disk " << i;
      ASSERT_NEAR(s.torque[i], ref.torque[i], 1e-12 * f_max) << "step " << step << " disk " << i;
    }
  }
  EXPECT_GT(contact_steps, 300u);                     // the head-on pair and others did collide
  EXPECT_GE(sim.neighbors().builds() - builds0, 3u);  // and the list was rebuilt along the way
}

// The same gas with the auto skin and with a 1.5 sigma skin (every pair of the run listed from the start):
// the same trajectory to round-off.
TEST(AutoSkin, SameStateAsAWideSkin) {
  const double v_max = 2e-3, box = 40.0;
  const State s0 = gas(150, box, v_max, 5);
  const contact::AnyLawParams law = HertzViscoelastic::Params{};
  const double dt = auto_time_step(law, s0, 200.0, 0.5);
  Simulation a(s0, Box{box, box, true}, law, dt, std::nullopt);
  Simulation b(s0, Box{box, box, true}, law, dt, 1.5);
  a.advance(1500);
  b.advance(1500);
  EXPECT_GT(a.neighbors().builds(), b.neighbors().builds());
  for (std::size_t i = 0; i < s0.size(); ++i) {
    ASSERT_NEAR(a.state().x[i], b.state().x[i], 1e-10) << i;
    ASSERT_NEAR(a.state().y[i], b.state().y[i], 1e-10) << i;
    ASSERT_NEAR(a.state().vx[i], b.state().vx[i], 1e-10 * v_max) << i;
    ASSERT_NEAR(a.state().vy[i], b.state().vy[i], 1e-10 * v_max) << i;
  }
}

// A run resumed from a checkpoint (Simulation::restore) chooses its auto skin from the same initial state, so it
// rebuilds the very list the interrupted run held and continues bit for bit (as with a fixed skin).
TEST(AutoSkin, RestoreContinuesBitForBit) {
  const double v_max = 2e-3, box = 40.0;
  const State s0 = gas(150, box, v_max, 9);
  const contact::AnyLawParams law = HertzViscoelastic::Params{};
  const double dt = auto_time_step(law, s0, 200.0, 0.5);
  Simulation whole(s0, Box{box, box, true}, law, dt, std::nullopt);
  whole.set_cell_order(true);
  Simulation first(s0, Box{box, box, true}, law, dt, std::nullopt);
  first.set_cell_order(true);
  whole.advance(1200);
  first.advance(700);
  const auto& l = first.neighbors();
  const std::vector<double> x0(l.reference_x(), l.reference_x() + s0.size());
  const std::vector<double> y0(l.reference_y(), l.reference_y() + s0.size());
  Simulation resumed(s0, Box{box, box, true}, law, dt, std::nullopt);
  resumed.set_cell_order(true);
  resumed.restore(first.state(), first.step(), x0, y0);
  resumed.advance(500);
  EXPECT_EQ(resumed.skin(), whole.skin());
  EXPECT_GE(whole.neighbors().builds(), 3u);
  EXPECT_EQ(resumed.state().x, whole.state().x);
  EXPECT_EQ(resumed.state().vx, whole.state().vx);
  EXPECT_EQ(resumed.state().omega, whole.state().omega);
}

// Adaptive steps are bounded by skin/(4 v_max): an auto skin gives way to the default there.
TEST(AutoSkin, AdaptiveStepsKeepTheDefaultSkin) {
  const State s0 = lattice(6, 6, 0.26, 1.6e-4);
  Simulation sim(s0, Box{200.0, 200.0, true}, HertzViscoelastic::Params{}, 0.12, std::nullopt);
  EXPECT_EQ(sim.skin(), skin_grid_value(28));
  sim.adaptive_dt(AdaptiveRule{});
  EXPECT_EQ(sim.skin(), core::default_skin);
  EXPECT_FALSE(sim.auto_skin());
}

core::Case case_with_skin(const std::string& line) {
  return core::parse_case(
      "name = \"t\"\n[box]\nwidth = 400.0\nheight = 300.0\n[initial.clusters]\nn = 100\n"
      "v0 = 1.6e-4\n[run]\nt_end = 1000.0\n" +
          line,
      "skin.toml");
}

TEST(SkinKey, AutoOrAPositiveNumberEchoedOnlyWhenNotTheDefault) {
  EXPECT_EQ(case_with_skin("").run.skin, std::optional<double>(0.3));
  EXPECT_FALSE(case_with_skin("skin = \"auto\"\n").run.skin.has_value());
  EXPECT_EQ(case_with_skin("skin = 0.12\n").run.skin, std::optional<double>(0.12));
  EXPECT_EQ(case_with_skin("").resolved_toml().find("skin"), std::string::npos);
  EXPECT_NE(case_with_skin("skin = \"auto\"\n").resolved_toml().find("skin = 'auto'"), std::string::npos)
      << case_with_skin("skin = \"auto\"\n").resolved_toml();
  for (const char* bad : {"skin = 0.0\n", "skin = -1.0\n", "skin = \"wide\"\n"}) {
    try {
      case_with_skin(bad);
      FAIL() << "no InputError for " << bad;
    } catch (const InputError& e) {
      EXPECT_NE(std::string(e.what()).find("run.skin"), std::string::npos) << e.what();
      EXPECT_NE(std::string(e.what()).find("skin.toml:"), std::string::npos) << e.what();
    }
  }
}

}  // namespace
}  // namespace gb::sim
