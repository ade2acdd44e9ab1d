// SPDX-License-Identifier: MIT
// The same case with the same seed and thread count gives a bit-identical trajectory: every per-disk array
// of the state at every recorded step, for each thread count this machine has.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstring>
#include <thread>
#include <vector>

#include "sim/contact/laws/hertz_viscoelastic.hpp"
#include "sim/scene.hpp"
#include "sim/simulation.hpp"

namespace gb::sim {
namespace {

constexpr std::int64_t determinism_steps = 4000, record_every = 200;

// Every per-disk array of doubles (positions, velocities, angles, spins, forces, ...) at each recorded step.
std::vector<std::vector<double>> run_collision(int threads) {
  core::ClusterSpec c;
  c.n = 150;
  c.phi0 = 0.71;
  c.jitter = 0.5;
  c.seed = 99;
  c.v0 = 1e-3;
  const core::BoxSpec box{120.0, 120.0, core::Walls::specular};
  const auto ic = generate_clusters(c, box);
  const auto law = contact::HertzViscoelastic::make(10.0, 1.0, 0.5);
  State s = State::from_initial(ic);
  const double dt = auto_time_step(law, s, core::default_steps_per_contact, 0.5);
  Simulation sim(std::move(s), Box{box.width, box.height, true}, law, dt);
  sim.set_threads(threads);
  std::vector<std::vector<double>> trajectory;
  for (std::int64_t k = 0; k < determinism_steps; k += record_every) {
    sim.advance(record_every);
    for (const auto* a : sim.state().double_arrays())
      trajectory.push_back(*a);
  }
  return trajectory;
}

TEST(Determinism, SameCaseSameBitsAtEveryStepForEachThreadCount) {
  const int max_threads = std::max(1, static_cast<int>(std::thread::hardware_concurrency()));
  for (int threads = 1; threads <= max_threads; ++threads) {
    const auto a = run_collision(threads);
    const auto b = run_collision(threads);
    ASSERT_EQ(a.size(), b.size());
    std::size_t differing = 0;
    for (std::size_t k = 0; k < a.size(); ++k) {
      differing += a[k].size() != b[k].size() ||
                   std::memcmp(a[k].data(), b[k].data(), a[k].size() * sizeof(double)) != 0;
    }
    EXPECT_EQ(differing, 0u) << threads << " thread(s): arrays that differ, of " << a.size();
    // and the run did something: the clusters collided and spun disks up (omega: the 6th array of the last
    // record)
    const std::size_t per_record = a.size() / static_cast<std::size_t>(determinism_steps / record_every);
    const auto& omega = a[a.size() - per_record + 5];
    double spin = 0.0;
    for (double w : omega)
      spin += std::abs(w);
    EXPECT_GT(spin, 0.0) << threads << " thread(s)";
  }
}

}  // namespace
}  // namespace gb::sim
