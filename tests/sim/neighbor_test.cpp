// SPDX-License-Identifier: MIT
// The cell-list neighbour list against the all-pairs reference (STYLE G12).
#include "sim/neighbor/neighbor_list.hpp"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <algorithm>
#include <limits>
#include <random>
#include <set>

#include "core/error.hpp"
#include "sim/contact/force_loop.hpp"
#include "sim/contact/laws/hertz_viscoelastic.hpp"
#include "sim/simulation.hpp"

namespace gb::sim {
namespace {

// A random dense packing: disks on a jittered triangular lattice of spacing 1.99 sigma (most pairs overlap),
// with random velocities and spins, seeded.
State random_dense_packing(std::size_t rows, std::size_t cols, std::uint64_t seed) {
  std::mt19937_64 rng(seed);
  std::uniform_real_distribution<double> jitter(-0.02, 0.02), vel(-1e-4, 1e-4), rad(0.9, 1.1);
  core::InitialConditions ic;
  std::int64_t id = 0;
  for (std::size_t r = 0; r < rows; ++r) {
    for (std::size_t c = 0; c < cols; ++c) {
      const double x = 1.99 * (static_cast<double>(c) + 0.5 * static_cast<double>(r % 2)) + jitter(rng);
      const double y = 1.99 * std::sqrt(3.0) / 2.0 * static_cast<double>(r) + jitter(rng);
      ic.push_back(id++, x, y, vel(rng), vel(rng), vel(rng), rad(rng));
    }
  }
  return State::from_initial(ic);
}

std::set<std::pair<std::uint32_t, std::uint32_t>> pairs_of(const NeighborList& list) {
  std::set<std::pair<std::uint32_t, std::uint32_t>> out;
  for (std::uint32_t i = 0; i + 1 < list.start().size(); ++i) {
    for (auto k = list.start()[i]; k < list.start()[i + 1]; ++k) {
      const auto j = list.neighbors()[k];
      out.insert({std::min(i, j), std::max(i, j)});
    }
  }
  return out;
}

TEST(NeighborList, CellListFindsExactlyTheAllPairsSet) {
  const State s = random_dense_packing(30, 40, 7);
  NeighborList cells(0.3), brute(0.3);
  cells.build(s);
  brute.build_all_pairs(s);
  EXPECT_EQ(cells.pair_count(), brute.pair_count());
  EXPECT_EQ(pairs_of(cells), pairs_of(brute));
  EXPECT_GT(cells.pair_count(), 3 * s.size() - 200);  // a dense packing: about 3 pairs per disk
}

TEST(NeighborList, CellListGivesTheAllPairsForces) {
  State a = random_dense_packing(30, 40, 11);
  State b = a;
  NeighborList cells(0.3), brute(0.3);
  cells.build(a);
  brute.build_all_pairs(b);
  const auto law = contact::HertzViscoelastic::make(10.0, 1.0, 0.5);
  contact::accumulate_forces<contact::HertzViscoelastic>(law, a, cells);
  contact::accumulate_forces<contact::HertzViscoelastic>(law, b, brute);
  double scale = 0.0;
  for (std::size_t i = 0; i < a.size(); ++i)
    scale = std::max(scale, std::hypot(b.fx[i], b.fy[i]));
  ASSERT_GT(scale, 0.0);
  for (std::size_t i = 0; i < a.size(); ++i) {
    EXPECT_NEAR(a.fx[i], b.fx[i], 1e-13 * scale) << "disk " << i;
    EXPECT_NEAR(a.fy[i], b.fy[i], 1e-13 * scale) << "disk " << i;
    EXPECT_NEAR(a.torque[i], b.torque[i], 1e-13 * scale) << "disk " << i;
  }
}

TEST(NeighborList, RebuildIsRequestedOnlyAfterHalfTheSkin) {
  State s = random_dense_packing(5, 5, 3);
  NeighborList list(0.4);
  list.build(s);
  EXPECT_FALSE(list.needs_rebuild(s));
  s.x[7] += 0.19;
  EXPECT_FALSE(list.needs_rebuild(s));
  s.x[7] += 0.02;
  EXPECT_TRUE(list.needs_rebuild(s));
}

// A non-finite position is reported before it is binned (casting it to a cell index would be undefined
// behaviour), naming the disk by its input id; inside advance() it stops the run with the step, on one
// thread or several (an exception must not leave the OpenMP region).
TEST(NeighborList, ANonFinitePositionIsANumericalErrorNamingTheDisk) {
  core::InitialConditions ic;
  for (int i = 0; i < 6; ++i)
    ic.push_back(10 + i, 3.0 * i, 0.0, 0.0, 0.0, 0.0, 1.0);
  State s = State::from_initial(ic);
  s.x[4] = std::numeric_limits<double>::quiet_NaN();
  NeighborList list;
  EXPECT_THAT([&] { list.build(s); },
              testing::ThrowsMessage<NumericalError>(testing::HasSubstr("disk 4 (id 14) is at (nan, 0)")));
  s.x[4] = 12.0;
  s.y[2] = -std::numeric_limits<double>::infinity();
  EXPECT_THAT([&] { list.build(s); }, testing::ThrowsMessage<NumericalError>(testing::HasSubstr("id 12")));

  for (int threads : {1, 2}) {
    ic.vx[3] = std::numeric_limits<double>::infinity();  // the first drift takes it to infinity
    Simulation sim(State::from_initial(ic), Box{0.0, 0.0, false},
                   contact::HertzViscoelastic::make(10, 1, 0.5), 0.1);
    sim.set_threads(threads);
    EXPECT_THAT([&] { sim.advance(10); },
                testing::ThrowsMessage<NumericalError>(testing::AllOf(
                    testing::HasSubstr("step 1 (t = 0.1 tau)"), testing::HasSubstr("(id 13)"))))
        << threads << " thread(s)";
    EXPECT_EQ(sim.step(), 0) << "no step completed";
  }
  // finite but flung far away: the cell grid would need more than 2^31 cells
  State far = State::from_initial(ic);
  far.x[5] = 1e300;
  EXPECT_THAT([&] { list.build(far); },
              testing::ThrowsMessage<NumericalError>(testing::HasSubstr("disk 5 (id 15) is at (1e+300, 0)")));
}

}  // namespace
}  // namespace gb::sim
