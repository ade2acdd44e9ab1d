// SPDX-License-Identifier: MIT
// The apparatus' field (sim/field.hpp) against the mechanics of a lone disk: on a ramp it decelerates at
// g sin(theta), turns at v^2 / (2 g sin(theta)) beyond the plate's edge and comes back with its speed; in a
// corner both ramps act; the outer wall reflects it; a tilt accelerates it uniformly; E_T + E_P is conserved.
//
// Velocity Verlet integrates a constant force exactly; the ramp's force is a step at the plate's edge, where
// one step sees it partly: the energy error there is at most ~ m a h v (a = g sin(theta), h the step, v the
// speed), i.e. a relative error 2 a h / v per crossing, and the turning point moves by at most ~ v h.
#include <fmt/core.h>
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>

#include "core/error.hpp"
#include "sim/contact/laws/hertz_viscoelastic.hpp"
#include "sim/simulation.hpp"

namespace gb::sim {
namespace {

constexpr double g = 1e-4;  // sigma/tau^2: a scaled-up gravity, so that a lone disk's trip takes ~1e5 steps
constexpr double theta_deg = 8.0;
const double a_ramp = g * std::sin(theta_deg * M_PI / 180.0);

// A 40 x 40 box, a 20 x 20 plate in its middle: ramps 10 sigma wide, plate [10, 30]^2.
core::BoxSpec box_spec() {
  return {40.0, 40.0, core::Walls::specular};
}

core::FieldSpec ramps(double tilt_x = 0.0, double tilt_y = 0.0) {
  core::FieldSpec f;
  f.enabled = true;
  f.g = g;
  f.ramps.enabled = true;
  f.ramps.plate_width = 20.0;
  f.ramps.plate_height = 20.0;
  f.ramps.angle_deg = theta_deg;
  f.tilt_x = tilt_x;
  f.tilt_y = tilt_y;
  return f;
}

Simulation lone_disk(double x, double y, double vx, double vy, const core::FieldSpec& spec, double dt) {
  core::InitialConditions ic;
  ic.push_back(0, x, y, vx, vy, 0.0, 1.0);
  Simulation sim(State::from_initial(ic), Box{40.0, 40.0, true}, contact::HertzViscoelastic::make(10, 1, 0.5),
                 dt);
  sim.set_field(Field::from_case(spec, box_spec()));
  return sim;
}

TEST(Field, FromCaseCentresThePlateAndTakesTheSlopesComponent) {
  const Field f = Field::from_case(ramps(), box_spec());
  EXPECT_TRUE(f.on);
  EXPECT_DOUBLE_EQ(f.x_lo, 10.0);
  EXPECT_DOUBLE_EQ(f.x_hi, 30.0);
  EXPECT_DOUBLE_EQ(f.y_lo, 10.0);
  EXPECT_DOUBLE_EQ(f.y_hi, 30.0);
  EXPECT_DOUBLE_EQ(f.a_ramp, g * 0.13917310096006544);  // sin(8 deg)
  EXPECT_FALSE(Field::from_case(core::FieldSpec{}, box_spec()).on);
  // U: zero on the plate, a depth times g sin(theta) on a ramp, both depths in a corner.
  EXPECT_EQ(f.potential(20.0, 15.0), 0.0);
  EXPECT_DOUBLE_EQ(f.potential(33.0, 15.0), 3.0 * f.a_ramp);
  EXPECT_DOUBLE_EQ(f.potential(7.0, 36.0), 9.0 * f.a_ramp);
  // The largest drop: both ramps' widths, 10 + 10, and the tilt's g |t| over the diagonal.
  const Field t = Field::from_case(ramps(3e-3, -4e-3), box_spec());
  EXPECT_DOUBLE_EQ(t.largest_drop(), 20.0 * f.a_ramp + g * 5e-3 * std::hypot(40.0, 40.0));
}

TEST(Field, ALoneDiskTurnsOnTheRampAtTheTheoreticalHeightAndReturnsWithItsSpeed) {
  const double v = 1e-2, h = 0.02;
  Simulation sim = lone_disk(29.0, 20.0, v, 0.0, ramps(), h);
  double x_max = 0.0;
  bool climbed = false;
  while (!(climbed && sim.state().x[0] < 29.0)) {
    sim.advance(1);
    x_max = std::max(x_max, sim.state().x[0]);
    climbed = climbed || sim.state().x[0] > 30.0;
    ASSERT_LT(sim.step(), 1'000'000);
  }
  const double L = v * v / (2.0 * a_ramp);  // 3.59 sigma beyond the edge
  EXPECT_NEAR(x_max - 30.0, L, v * h) << "turning point";
  const double v_back = -sim.state().vx[0];
  const double rel = std::abs(v_back * v_back - v * v) / (v * v);
  EXPECT_LT(rel, 2.0 * 2.0 * a_ramp * h / v) << "two crossings of the edge";  // measured 1.4e-6
  EXPECT_EQ(sim.state().vy[0], 0.0);
  RecordProperty("energy_relative_error", fmt::format("{:.3g}", rel));
}

TEST(Field, InACornerTheTwoRampsAccelerationsAdd) {
  // At rest at (35, 34): beyond both edges. The force is m (-a, -a); a disk of radius 0.8 has m = 0.64.
  core::InitialConditions ic;
  ic.push_back(0, 35.0, 34.0, 0.0, 0.0, 0.0, 0.8);
  Simulation sim(State::from_initial(ic), Box{40.0, 40.0, true}, contact::HertzViscoelastic::make(10, 1, 0.5),
                 0.5);
  sim.set_field(Field::from_case(ramps(), box_spec()));
  EXPECT_DOUBLE_EQ(sim.state().fx[0], -0.64 * a_ramp);
  EXPECT_DOUBLE_EQ(sim.state().fy[0], -0.64 * a_ramp);
  // Constant acceleration (-a, -a) while it stays in the corner: x = x0 - a t^2 / 2 (Verlet: exact).
  sim.advance(400);
  const double t = sim.time();
  ASSERT_GT(sim.state().x[0], 30.0);
  ASSERT_GT(sim.state().y[0], 30.0);
  EXPECT_NEAR(sim.state().x[0], 35.0 - 0.5 * a_ramp * t * t, 1e-12);
  EXPECT_NEAR(sim.state().y[0], 34.0 - 0.5 * a_ramp * t * t, 1e-12);
  EXPECT_NEAR(std::hypot(sim.state().vx[0], sim.state().vy[0]), std::sqrt(2.0) * a_ramp * t, 1e-15);
}

TEST(Field, AFastDiskIsReflectedByTheOuterWallAndNeverPassesIt) {
  // v^2 / (2a) = 32 sigma, more than the ramp's 9 sigma up to the wall (the centre's x = 39): it hits it.
  const double v = 0.03, h = 0.02;
  Simulation sim = lone_disk(25.0, 20.0, v, 0.0, ramps(), h);
  double x_max = 0.0;
  bool climbed = false;
  while (!(climbed && sim.state().x[0] < 25.0)) {
    sim.advance(1);
    x_max = std::max(x_max, sim.state().x[0]);
    climbed = climbed || sim.state().x[0] > 30.0;
    ASSERT_LE(sim.state().x[0], 39.0);
  }
  // It got to the wall (within one step of travel) and came back with its speed (reflection is exact).
  const double v_wall = std::sqrt(v * v - 2.0 * a_ramp * 9.0);
  EXPECT_GT(x_max, 39.0 - v_wall * h);
  EXPECT_NEAR(-sim.state().vx[0], v, 2.0 * 2.0 * a_ramp * h);
}

TEST(Field, ADiskReleasedUpTheSlopeReachesThePlateAtTheFreeFallSpeed) {
  const double d = 4.0, h = 0.05;
  Simulation sim = lone_disk(10.0 - d, 20.0, 0.0, 0.0, ramps(), h);
  while (sim.state().x[0] < 15.0)
    sim.advance(10);
  // On the plate no force acts: its speed is the speed at the edge.
  const double v_edge = std::sqrt(2.0 * a_ramp * d);  // 1.05e-2
  EXPECT_NEAR(sim.state().vx[0], v_edge, 2.0 * a_ramp * h) << "one step's share of the force at the edge";
  EXPECT_EQ(sim.state().vy[0], 0.0);
}

TEST(Field, ATiltAcceleratesUniformly) {
  core::FieldSpec f;
  f.enabled = true;
  f.g = g;
  f.tilt_x = 2e-3;
  f.tilt_y = -1e-3;
  Simulation sim = lone_disk(20.0, 20.0, 1e-4, 0.0, f, 0.25);
  sim.advance(8000);  // t = 2000 tau
  const double t = sim.time();
  EXPECT_NEAR(sim.state().x[0], 20.0 + 1e-4 * t + 0.5 * g * 2e-3 * t * t, 1e-12);  // 20.6 sigma
  EXPECT_NEAR(sim.state().y[0], 20.0 - 0.5 * g * 1e-3 * t * t, 1e-12);
  EXPECT_NEAR(sim.state().vx[0], 1e-4 + g * 2e-3 * t, 1e-15);
}

TEST(Field, KineticPlusPotentialEnergyIsConservedInACorner) {
  // Into the corner diagonally, up both ramps, back onto the plate; a small tilt on top.
  const double v = 1e-2, h = 0.02;
  Simulation sim = lone_disk(27.0, 28.0, v, 0.8 * v, ramps(3e-4, 1e-4), h);
  const auto energy = [&] {
    const auto o = sim.observe();
    return o.E_T + o.E_P;
  };
  const double e0 = energy();
  EXPECT_NEAR(sim.observe().E_P, -g * (3e-4 * 27.0 + 1e-4 * 28.0), 1e-18);  // on the plate: the tilt's only
  double worst = 0.0, p_max = 0.0;
  for (int k = 0; k < 100; ++k) {  // 2000 tau: up both ramps and back onto the plate
    sim.advance(1000);
    worst = std::max(worst, std::abs(energy() - e0) / e0);
    p_max = std::max(p_max, sim.observe().E_P);
  }
  EXPECT_GT(p_max, 0.5 * e0);  // it did climb
  ASSERT_LT(sim.state().x[0], 30.0);
  ASSERT_LT(sim.state().y[0], 30.0);
  // Four edge crossings, each off by at most m a h |v| (one step's travel in the step force).
  EXPECT_LT(worst, 4.0 * a_ramp * h * std::hypot(v, 0.8 * v) / e0);
  RecordProperty("energy_relative_error", fmt::format("{:.3g}", worst));
}

TEST(Field, OffLeavesTheDynamicsBitIdentical) {
  core::InitialConditions ic;
  for (int i = 0; i < 30; ++i)
    ic.push_back(i, 4.0 + 2.05 * (i % 6), 4.0 + 2.05 * (i / 6), 1e-3 * (i % 3), -1e-3 * (i % 2), 0.0, 1.0);
  const auto law = contact::HertzViscoelastic::make(10, 1, 0.5);
  Simulation a(State::from_initial(ic), Box{40.0, 40.0, true}, law, 0.05);
  Simulation b(State::from_initial(ic), Box{40.0, 40.0, true}, law, 0.05);
  b.set_field(Field{});
  a.advance(5000);
  b.advance(5000);
  EXPECT_EQ(a.state().x, b.state().x);
  EXPECT_EQ(a.state().vy, b.state().vy);
  EXPECT_EQ(b.observe().E_P, 0.0);
}

TEST(Field, AutoTimeStepUsesTheFieldsSpeedBound) {
  core::InitialConditions ic;
  ic.push_back(0, 5.0, 20.0, 0.0, 0.0, 0.0, 1.0);
  ic.push_back(1, 8.0, 20.0, 0.0, 0.0, 0.0, 1.0);
  const State s = State::from_initial(ic);
  const auto law = contact::HertzViscoelastic::make(10, 1, 0.5);
  EXPECT_THROW(auto_time_step(law, s, 200.0, 0.5), InputError);  // at rest, no field
  const Field f = Field::from_case(ramps(), box_spec());
  const double v_bound = std::sqrt(2.0 * 20.0 * a_ramp);  // 2 * a * (10 + 10 sigma of ramps)
  const auto p = contact::HertzViscoelastic::make(10, 1, 0.5);
  const double expected =
      std::min(contact::HertzViscoelastic::contact_time(p, 0.5, 0.5, 2.0 * v_bound) / 200.0,
               0.5 * contact::HertzViscoelastic::max_stable_dt(p, 1.0 / 6.0));
  EXPECT_DOUBLE_EQ(auto_time_step(law, s, 200.0, 0.5, f), expected);
}

}  // namespace
}  // namespace gb::sim
