// SPDX-License-Identifier: MIT
// The fast paths of Simulation::advance (batched SIMD force pass, fused kicks, cell order, OpenMP threads)
// against the plain reference: bit-identical where only the arithmetic's packaging changed, equal to
// round-off where the summation order changed, and bit-identical run to run for a given thread count.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <fstream>
#include <memory>

#include <malloc.h>
#include <unistd.h>

#include "sim/bench_scenes.hpp"
#include "sim/contact/force_loop.hpp"
#include "sim/contact/laws/hertz_viscoelastic.hpp"
#include "sim/simulation.hpp"

namespace gb::sim {
namespace {

using Law = contact::HertzViscoelastic;

// The pair loop as first written (one pair at a time, no batching): the reference of the batched kernel.
void reference_forces(const Law::Params& p, State& s, const NeighborList& list) {
  std::fill(s.fx.begin(), s.fx.end(), 0.0);
  std::fill(s.fy.begin(), s.fy.end(), 0.0);
  std::fill(s.torque.begin(), s.torque.end(), 0.0);
  for (std::size_t i = 0; i < s.size(); ++i) {
    double fxi = 0.0, fyi = 0.0, tqi = 0.0;
    for (auto k = list.start()[i]; k < list.start()[i + 1]; ++k) {
      const std::size_t j = list.neighbors()[k];
      const double dx = s.x[i] - s.x[j], dy = s.y[i] - s.y[j];
      const double r2 = dx * dx + dy * dy, rsum = s.radius[i] + s.radius[j];
      if (r2 >= rsum * rsum) continue;
      const double r = std::sqrt(r2), inv_r = 1.0 / r;
      const double nx = dx * inv_r, ny = dy * inv_r;
      const double q = s.radius[i] / rsum;
      const double a_i = r * q, a_j = r - a_i;
      const double dvx = s.pvx[i] - s.pvx[j], dvy = s.pvy[i] - s.pvy[j];
      const contact::Geometry g{rsum - r, -(dvx * nx + dvy * ny),
                                -dvx * ny + dvy * nx - (s.pomega[i] * a_i + s.pomega[j] * a_j),
                                (rsum - s.radius[i]) * q};
      const auto f = Law::evaluate(p, g);
      const double fxij = f.f_n * nx - f.f_t * ny, fyij = f.f_n * ny + f.f_t * nx;
      fxi += fxij;
      fyi += fyij;
      tqi -= a_i * f.f_t;
      s.fx[j] -= fxij;
      s.fy[j] -= fyij;
      s.torque[j] -= a_j * f.f_t;
    }
    s.fx[i] += fxi;
    s.fy[i] += fyi;
    s.torque[i] += tqi;
  }
}

// The time loop as first written: kick-drift-predict, rebuild check, forces, final kick, one pass each.
void reference_advance(State& s, const Box& box, const Law::Params& p, double dt, NeighborList& list,
                       int steps) {
  for (int k = 0; k < steps; ++k) {
    kick_drift_predict(s, dt, box);
    if (list.needs_rebuild(s)) list.build(s);
    reference_forces(p, s, list);
    final_kick(s, dt);
  }
}

bool same_bits(const std::vector<double>& a, const std::vector<double>& b) {
  return a.size() == b.size() && std::memcmp(a.data(), b.data(), a.size() * sizeof(double)) == 0;
}

// A jammed packing with random spins too, so that every branch of the law (sliding both ways) is taken.
BenchSetup jammed(std::size_t n) {
  auto b = make_bench_scene(BenchScene::jammed, n, 5);
  for (std::size_t i = 0; i < b.ic.size(); ++i)
    b.ic.omega[i] = 1e-4 * std::sin(0.7 * static_cast<double>(i));
  return b;
}

Law::Params paper_law() {
  return Law::make(10.0, 1.0, 0.5);
}

TEST(FastPaths, BatchedForcesAreBitIdenticalToThePlainLoop) {
  const auto b = jammed(2000);
  State a = State::from_initial(b.ic), r = a;
  NeighborList list(0.3);
  list.build(a);
  contact::accumulate_forces<Law>(paper_law(), a, list);
  reference_forces(paper_law(), r, list);
  EXPECT_TRUE(same_bits(a.fx, r.fx));
  EXPECT_TRUE(same_bits(a.fy, r.fy));
  EXPECT_TRUE(same_bits(a.torque, r.torque));
}

TEST(FastPaths, OneThreadAdvanceIsBitIdenticalToTheReferenceLoop) {
  const auto b = jammed(1500);
  Simulation sim(State::from_initial(b.ic), b.box, paper_law(), b.dt);
  State r = State::from_initial(b.ic);
  NeighborList list(0.3);
  list.build(r);
  reference_forces(paper_law(), r, list);
  sim.advance(150);
  sim.advance(50);  // two calls: the fused kick must leave the state at whole steps in between
  reference_advance(r, b.box, paper_law(), b.dt, list, 200);
  EXPECT_TRUE(same_bits(sim.state().x, r.x));
  EXPECT_TRUE(same_bits(sim.state().vx, r.vx));
  EXPECT_TRUE(same_bits(sim.state().omega, r.omega));
  EXPECT_TRUE(same_bits(sim.state().angle, r.angle));
}

// The final state in id order.
State by_id(const State& s) {
  State out = s;
  for (std::size_t k = 0; k < s.size(); ++k) {
    const auto i = static_cast<std::size_t>(s.id[k]);
    out.x[i] = s.x[k];
    out.y[i] = s.y[k];
    out.vx[i] = s.vx[k];
    out.vy[i] = s.vy[k];
    out.omega[i] = s.omega[k];
    out.id[i] = s.id[k];
  }
  return out;
}

State run(const BenchSetup& b, int threads, bool cell_order, int steps) {
  Simulation sim(State::from_initial(b.ic), b.box, b.law, b.dt);
  sim.set_threads(threads);
  sim.set_cell_order(cell_order);
  sim.advance(steps);
  return by_id(sim.state());
}

TEST(FastPaths, BitIdenticalRunToRunForEachThreadCount) {
  const auto b = make_bench_scene(BenchScene::jammed, 1200);
  for (int threads : {1, 2, 3}) {
    const State s1 = run(b, threads, true, 100), s2 = run(b, threads, true, 100);
    EXPECT_TRUE(same_bits(s1.x, s2.x)) << threads << " threads";
    EXPECT_TRUE(same_bits(s1.vx, s2.vx)) << threads << " threads";
    EXPECT_TRUE(same_bits(s1.omega, s2.omega)) << threads << " threads";
  }
}

// Summation order differs across thread counts and orderings: the physics agrees to round-off. Velocities are
// compared relative to the r.m.s. speed; positions absolutely (sigma).
TEST(FastPaths, SamePhysicsAcrossThreadCountsAndOrderings) {
  const auto b = make_bench_scene(BenchScene::jammed, 1200);
  const State ref = run(b, 1, false, 150);
  for (auto [threads, order] :
       {std::pair{1, true}, std::pair{2, false}, std::pair{2, true}, std::pair{4, true}}) {
    const State s = run(b, threads, order, 150);
    double dv = 0.0, dx = 0.0;
    for (std::size_t i = 0; i < s.size(); ++i) {
      dx = std::max(dx, std::abs(s.x[i] - ref.x[i]) + std::abs(s.y[i] - ref.y[i]));
      dv = std::max(dv, std::abs(s.vx[i] - ref.vx[i]) + std::abs(s.vy[i] - ref.vy[i]));
    }
    EXPECT_LT(dx, 1e-12) << threads << " threads, cell order " << order;
    EXPECT_LT(dv / bench_speed, 1e-8) << threads << " threads, cell order " << order;
  }
}

TEST(FastPaths, ApproachSceneConservesMomentumWithThreads) {
  auto b = make_bench_scene(BenchScene::approach, 1500);
  for (auto& v : b.ic.vx)
    v *= 10.0;  // faster: the clusters meet and the list is rebuilt within the run
  const double dt = auto_time_step(b.law, State::from_initial(b.ic), core::default_steps_per_contact, 0.5);
  Simulation sim(State::from_initial(b.ic), b.box, b.law, dt);
  sim.set_threads(2);
  sim.set_cell_order(true);
  const auto before = sim.observe();
  const auto builds_before = sim.neighbors().builds();
  sim.advance(2000);  // the clusters meet: contacts, rebuilds, reordering, foreign forces
  const auto after = sim.observe();
  EXPECT_GT(sim.neighbors().builds(), builds_before);  // the list was rebuilt within the run
  EXPECT_NEAR(after.momentum_x, before.momentum_x, 1e-12);
  EXPECT_NEAR(after.momentum_y, before.momentum_y, 1e-12);
  EXPECT_NEAR(after.angular_momentum, before.angular_momentum,
              1e-9 * std::abs(before.angular_momentum) + 1e-12);
}

TEST(FastPaths, TwoThreadsAddTheFieldToTheirOwnDisksOnly) {
  // 48 touching disks at rest on the right ramp, the top row in the corner (it is pushed down into the
  // others): two threads differ from one by the order of the contact-force sums only (round-off), never by a
  // field force added twice or lost.
  core::InitialConditions ic;
  for (int i = 0; i < 48; ++i)
    ic.push_back(i, 31.0 + 2.0 * (i % 4) + (i / 4 % 2), 12.0 + std::sqrt(3.0) * (i / 4), 0.0, 0.0, 0.0, 1.0);
  ASSERT_GT(ic.y[47], 30.0);
  const auto law = contact::HertzViscoelastic::make(10, 1, 0.5);
  // g = 1e-4 sigma/tau^2 on 8 degree ramps around a 20 x 20 plate in a 40 x 40 box (plate [10, 30]^2)
  core::FieldSpec spec;
  spec.enabled = true;
  spec.g = 1e-4;
  spec.ramps = {true, 20.0, 20.0, 8.0};
  const double a_ramp = spec.g * std::sin(8.0 * M_PI / 180.0);
  const auto run = [&](int threads) {
    Simulation sim(State::from_initial(ic), Box{40.0, 40.0, true}, law, 0.2);
    sim.set_field(Field::from_case(spec, core::BoxSpec{40.0, 40.0, core::Walls::specular}));
    sim.set_threads(threads);
    sim.advance(400);
    return sim;
  };
  const Simulation one = run(1), two = run(2);
  const double t = one.time();
  double dx = 0.0;
  for (std::size_t i = 0; i < ic.size(); ++i) {
    const auto a = static_cast<std::size_t>(std::find(one.state().id.begin(), one.state().id.end(), i) -
                                            one.state().id.begin());
    const auto b = static_cast<std::size_t>(std::find(two.state().id.begin(), two.state().id.end(), i) -
                                            two.state().id.begin());
    dx = std::max(
        dx, std::abs(one.state().x[a] - two.state().x[b]) + std::abs(one.state().y[a] - two.state().y[b]));
  }
  EXPECT_LT(dx, 1e-12);
  // Contacts are internal: the total momentum is the field's impulse, -48 m a t along x while every disk
  // stays beyond the plate's edge x = 30 (0.045 sigma of sliding), on both thread counts.
  for (const Simulation* sim : {&one, &two}) {
    EXPECT_GT(*std::min_element(sim->state().x.begin(), sim->state().x.end()), 30.0);
    EXPECT_NEAR(sim->observe().momentum_x, -48.0 * a_ramp * t, 1e-12 * 48.0 * a_ramp * t);
  }
}

// Resident set size of this process, bytes (Linux: /proc/self/statm, second field, in pages).
double resident_bytes() {
  std::ifstream statm("/proc/self/statm");
  double pages = 0.0, resident = 0.0;
  statm >> pages >> resident;
  return resident * static_cast<double>(::sysconf(_SC_PAGESIZE));
}

// The memory per disk is measured, not taken from the simulation's own accounting: the growth of the resident
// set from a live simulation of n1 disks to one of n2 (the first destroyed before the second is made), both
// stepped so that every buffer is touched, over n2 - n1: fixed costs (thread stacks, code) cancel.
// Allocations above 64 KiB are mapped and unmapped directly (no dynamic threshold), so freed arrays (the
// scenes' temporaries, the first simulation) leave the resident set.
TEST(FastPaths, MemoryPerDiskIsUnder300Bytes) {
#if defined(__SANITIZE_ADDRESS__)
  GTEST_SKIP() << "AddressSanitizer's allocator (quarantine, shadow memory) is not the one measured";
#endif
  ASSERT_EQ(::mallopt(M_MMAP_THRESHOLD, 64 * 1024), 1);
  const auto make = [](std::size_t n) {
    auto b = make_bench_scene(BenchScene::jammed, n);
    auto sim = std::make_unique<Simulation>(State::from_initial(b.ic), b.box, b.law, b.dt);
    sim->set_threads(2);
    sim->set_cell_order(true);
    sim->advance(2);
    return sim;
  };
  constexpr std::size_t n1 = 5000, n2 = 25000;
  auto sim = make(n1);
  const double rss1 = resident_bytes();
  sim.reset();
  sim = make(n2);
  const double rss2 = resident_bytes();
  const double per_disk = (rss2 - rss1) / static_cast<double>(n2 - n1);
  std::printf("resident growth %.0f bytes per disk (own accounting %.0f)\n", per_disk,
              static_cast<double>(sim->bytes()) / static_cast<double>(n2));
  EXPECT_LT(per_disk, 300.0);
  // and the measurement sees the simulation at all: its 17 arrays of doubles alone are 136 bytes per disk
  EXPECT_GT(per_disk, 136.0);
}

}  // namespace
}  // namespace gb::sim
