// SPDX-License-Identifier: MIT
// The conservation and collision metrics on synthetic runs whose answers are known by construction: a linear
// momentum drift, a known first wall contact, a PIV energy of exactly 0.9 x the simulation's, collision
// ratios with a known fraction inside the paper's range.
#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <limits>
#include <string>

#include "compare/metric.hpp"
#include "core/error.hpp"
#include "tests/common/temp_dir.hpp"

namespace gb::compare {
namespace {

using core::TargetSource;
using testing::HasSubstr;
using testing::ThrowsMessage;

constexpr double eps = std::numeric_limits<double>::epsilon();

// The representation error of a drift d added to a stored value `base`, relative to `scale`: the tolerance of
// an exact synthetic answer.
double roundoff(double base, double scale) {
  return 2.0 * eps * std::abs(base) / scale;
}

const MetricInfo& metric(const std::string& name) {
  static const auto all = conservation_metrics();
  for (const auto& m : all)
    if (m.name == name) return m;
  throw std::runtime_error("no metric " + name);
}

struct Target {
  core::TargetSpec spec;
  explicit Target(const std::string& name, TargetSource source = TargetSource::simulation,
                  core::Units::System units = core::Units::System::reduced) {
    spec.metric = name;
    spec.source = source;
    spec.units = units;
    spec.index = 0;
  }
  MetricValue evaluate(const RunData& run, std::map<std::string, fits::Window> ranges = {}) const {
    return metric(spec.metric).evaluate(run, MetricArgs(spec, {}, std::move(ranges), {}));
  }
};

// A scene run of unit disks: observables every tau from 0 to t_end, frames as given.
RunData scene_run(std::size_t n_disks, double t_end, bool walls) {
  RunData run;
  run.resolved.name = "synthetic";
  run.dir = "/synthetic";
  SimData s;
  s.radius.assign(n_disks, 1.0);
  s.box_width = 20.0;
  s.box_height = 20.0;
  s.walls = walls;
  s.dt = 0.01;
  for (double t = 0.0; t <= t_end; t += 1.0) {
    s.obs.t.push_back(t);
    s.obs.E_T.push_back(2.0);
    s.obs.E_R.push_back(0.0);
    s.obs.momentum_x.push_back(0.5);
    s.obs.momentum_y.push_back(-0.25);
    s.obs.angular_momentum.push_back(1.5);
    s.obs.contacts.push_back(0.0);
  }
  run.sim = std::move(s);
  return run;
}

// Frame of 4 unit disks at (4 + 3 i, 10) with velocities (0.1 (i + 1), 0): sum |p_i| = 1.0.
SimFrame four_disks(double t, double shift_x_of_disk3 = 0.0) {
  SimFrame f;
  f.t = t;
  for (int i = 0; i < 4; ++i) {
    f.x.push_back(4.0 + 3.0 * i + (i == 3 ? shift_x_of_disk3 : 0.0));
    f.y.push_back(10.0);
    f.vx.push_back(0.1 * (i + 1));
    f.vy.push_back(0.0);
    f.omega.push_back(0.0);
  }
  return f;
}

TEST(ConservationMetricMomentum, LinearDriftWithoutWallsOverTheWholeRun) {
  RunData run = scene_run(4, 10.0, false);
  auto& o = run.sim->obs;
  for (std::size_t i = 0; i < o.t.size(); ++i) {
    o.momentum_x[i] += 3e-9 * o.t[i];
    o.momentum_y[i] -= 4e-9 * o.t[i];  // |dP| = 5e-9 t
  }
  run.sim->frames = {four_disks(0.0)};
  const auto v = Target("momentum_drift").evaluate(run);
  EXPECT_NEAR(v.value, 5e-9 * 10.0 / 1.0, roundoff(0.5, 1.0));
  EXPECT_EQ(v.details.at("scale"), 1.0);
  EXPECT_EQ(v.details.at("window_hi"), 10.0);
  EXPECT_EQ(v.details.at("time_of_max"), 10.0);
  EXPECT_EQ(v.details.at("first_wall_frame"), -1.0);
  // Round-off floor eps sqrt(N steps), N = 4, steps = 10 / 0.01.
  EXPECT_NEAR(v.uncertainty, eps * std::sqrt(4.0 * 1000.0), 1e-6 * eps);
  EXPECT_THAT(v.uncertainty_method, HasSubstr("round-off floor"));
}

// Disk 3 reaches the right wall (x + r >= 20) in frame 3 (x = 13 + 6 = 19 + r = 20); momentum jumps at t
// = 2.5.
RunData wall_run() {
  RunData run = scene_run(4, 4.0, true);
  auto& o = run.sim->obs;
  for (std::size_t i = 0; i < o.t.size(); ++i)
    o.momentum_x[i] += o.t[i] < 2.5 ? 1e-10 * o.t[i] : 0.3;
  for (int k = 0; k < 5; ++k)
    run.sim->frames.push_back(four_disks(k, 2.0 * k));
  return run;
}

TEST(ConservationMetricMomentum, DefaultWindowEndsBeforeTheFirstWallContact) {
  const RunData run = wall_run();
  const auto v = Target("momentum_drift").evaluate(run);
  EXPECT_EQ(v.details.at("first_wall_frame"), 3.0);
  EXPECT_EQ(v.details.at("window_hi"), 2.0);  // frame 2, the last with every disk clear of the walls
  EXPECT_NEAR(v.value, 2e-10, roundoff(0.5, 1.0));
  EXPECT_EQ(v.details.at("rows"), 3.0);
  // The key overrides it, and then the wall's jump counts.
  const auto all = Target("momentum_drift").evaluate(run, {{"window", {0.0, 4.0}}});
  EXPECT_NEAR(all.value, 0.3, 1e-15);
  // The same window in seconds for a physical target.
  const double tau_s = run.resolved.units.tau_s();
  const auto physical = Target("momentum_drift", TargetSource::simulation, core::Units::System::physical)
                            .evaluate(run, {{"window", {0.0, 2.0 * tau_s}}});
  EXPECT_NEAR(physical.value, 2e-10, roundoff(0.5, 1.0));
  EXPECT_NEAR(physical.details.at("window_hi"), 2.0 * tau_s, 1e-12 * tau_s);
}

TEST(ConservationMetricMomentum, AWallHitBetweenTwoFramesIsNotMissed) {
  // Disk 3 (radius 1) runs at 2 sigma/tau towards the right wall of the 20 x 20 box, frames 1 tau apart: x =
  // 6, 10, 14, 18, then it hits the wall at t = 3.5 and is back at x = 18, moving away, in frame 4: no frame
  // shows it touching. The momentum jumps at the hit. Frame 3 is the first from which a disk can reach a wall
  // before the next frame (gap 1 <= 2 x 2 x 1; the slow disks stay 6 away), so the window ends there.
  RunData run = scene_run(4, 4.0, true);
  auto& o = run.sim->obs;
  for (std::size_t i = 0; i < o.t.size(); ++i)
    o.momentum_x[i] += o.t[i] < 3.5 ? 0.0 : 4.0;
  for (int k = 0; k < 5; ++k) {
    SimFrame f = four_disks(k, 0.0);
    for (int i = 0; i < 3; ++i)
      f.x[i] = 7.0 + 3.0 * i;
    f.x[3] = k <= 3 ? 12.0 + 2.0 * k : 18.0;
    f.y[3] = 14.0;
    f.vx[3] = k <= 3 ? 2.0 : -2.0;
    run.sim->frames.push_back(f);
  }
  const auto v = Target("momentum_drift").evaluate(run);
  EXPECT_EQ(v.details.at("window_hi"), 2.0);
  EXPECT_EQ(v.details.at("first_wall_frame"), 3.0);
  EXPECT_LT(v.value, 1e-12);  // the jump is outside the window
  const auto all = Target("momentum_drift").evaluate(run, {{"window", {0.0, 4.0}}});
  EXPECT_GT(all.value, 0.1);  // and inside it when the window says so
}

TEST(ConservationMetricMomentum, WallsWithoutFramesUseTheWholeRunAndTheEnergyScale) {
  RunData run = scene_run(4, 10.0, true);
  run.sim->obs.momentum_x.back() += 1e-8;
  const auto v = Target("momentum_drift").evaluate(run);
  EXPECT_EQ(v.details.at("wall_contact_unknown"), 1.0);
  EXPECT_EQ(v.details.at("scale_from_frames"), 0.0);
  // sqrt(2 N E_T(0)) = sqrt(2 x 4 x 2) = 4.
  EXPECT_NEAR(v.details.at("scale"), 4.0, 1e-15);
  EXPECT_NEAR(v.value, 1e-8 / 4.0, roundoff(0.5, 4.0));
}

TEST(ConservationMetricMomentum, ADiskOnAWallInTheFirstFrameNeedsAWindow) {
  RunData run = scene_run(4, 4.0, true);
  run.sim->frames = {four_disks(0.0, 6.0)};  // disk 3 at x = 19, radius 1: touching
  EXPECT_THAT(
      [&] { Target("momentum_drift").evaluate(run); },
      ThrowsMessage<InputError>(HasSubstr("target 1 (momentum_drift): a disk touches a wall in the first "
                                          "frame")));
}

TEST(ConservationMetricAngularMomentum, ScaleFromTheFirstFrameWithSpin) {
  RunData run = scene_run(2, 6.0, false);
  SimFrame f;
  f.t = 0.0;
  f.x = {5.0, 9.0};
  f.y = {5.0, 5.0};
  f.vx = {0.0, 0.0};
  f.vy = {1.0, -1.0};
  f.omega = {0.2, -0.4};
  run.sim->frames = {f};
  auto& L = run.sim->obs.angular_momentum;
  for (std::size_t i = 0; i < L.size(); ++i)
    L[i] -= 2e-11 * static_cast<double>(i * i);
  // r_cm = (7, 5): 2 x (1 x 2 x 1) + (1/2)(0.2 + 0.4) = 4.3.
  const auto v = Target("angular_momentum_drift").evaluate(run);
  EXPECT_NEAR(v.details.at("scale"), 4.3, 1e-15);
  EXPECT_NEAR(v.value, 2e-11 * 36.0 / 4.3, roundoff(1.5, 4.3));
}

RunData pairs_run() {
  RunData run;
  run.resolved.pairs.count = 4;
  run.resolved.name = "pairs";
  const auto rec = [](bool head_on, double speed, double ratio, double eps_n, double dpx, double dL) {
    PairRecord r;
    r.head_on = head_on;
    r.speed = speed;
    r.impact = head_on ? 0.0 : 0.3;
    r.energy_ratio = ratio;
    r.eps_n = eps_n;
    r.px_after = dpx;
    r.L_before = 0.3 * speed;
    r.L_after = r.L_before + dL;
    return r;
  };
  run.pairs = {rec(false, 2e-4, 0.05, 0.25, 1e-20, 2e-18), rec(false, 1e-4, 0.2, 0.27, 4e-20, -3e-18),
               rec(false, 1.5e-4, 0.35, 0.26, 0.0, 0.0),   rec(false, 1.2e-4, 0.61, 0.28, 0.0, 0.0),
               rec(true, 1e-4, 0.073, 0.27, 0.0, 0.0),     rec(true, 2e-4, 0.05, 0.222, 0.0, 0.0),
               rec(true, 1.5e-4, 0.058, 0.24, 0.0, 0.0)};
  return run;
}

TEST(ConservationMetricPairs, DriftIsTheWorstCollisionOverItsSpeed) {
  const RunData run = pairs_run();
  // Momentum: 4e-20 / 1e-4 (collision 2) beats 1e-20 / 2e-4. Angular momentum: 3e-18 / 1e-4.
  const auto p = Target("momentum_drift").evaluate(run);
  EXPECT_NEAR(p.value, 4e-16, 1e-30);
  EXPECT_EQ(p.details.at("worst_collision"), 2.0);
  EXPECT_NEAR(p.uncertainty, eps * std::sqrt(2.0 * 200.0), 1e-6 * eps);
  const auto L = Target("angular_momentum_drift").evaluate(run);
  EXPECT_NEAR(L.value, 3e-14, roundoff(0.3e-4, 1e-4));
  EXPECT_THAT(
      [&] {
        Target("momentum_drift").evaluate(run, {{"window", {0.0, 1.0}}});
      },
      ThrowsMessage<InputError>(HasSubstr("window: a [pairs] run has no time window")));
}

TEST(ConservationMetricPairs, EnergyRatioFractionInsideThePapersRange) {
  RunData run = pairs_run();
  // Random ratios 0.05, 0.2, 0.35, 0.61: two of four inside [0.1, 0.6]; head-on rows do not count.
  const auto v = Target("pair_energy_ratio").evaluate(run);
  EXPECT_EQ(v.value, 0.5);
  EXPECT_NEAR(v.uncertainty, std::sqrt(0.5 * 0.5 / 4.0), 1e-15);
  EXPECT_EQ(v.details.at("median"), 0.5 * (0.2 + 0.35));
  EXPECT_EQ(v.details.at("min"), 0.05);
  EXPECT_EQ(v.details.at("max"), 0.61);
  EXPECT_EQ(v.details.at("ratio_4"), 0.61);
  EXPECT_EQ(v.details.at("collisions"), 4.0);
  // A range holding all four: f = 1, the binomial error vanishes and the 1/(2n) floor applies.
  const auto all = Target("pair_energy_ratio").evaluate(run, {{"range", {0.0, 1.0}}});
  EXPECT_EQ(all.value, 1.0);
  EXPECT_EQ(all.uncertainty, 1.0 / 8.0);
  EXPECT_THAT(all.uncertainty_method, HasSubstr("floor 1/(2n)"));
}

TEST(ConservationMetricPairs, HeadOnEpsNIsTheLargestOfTheHeadOnRows) {
  const RunData run = pairs_run();
  const auto v = Target("pair_head_on_eps_n").evaluate(run);
  EXPECT_EQ(v.value, 0.27);  // random rows (0.28) are not head-on
  EXPECT_NEAR(v.uncertainty, 2.7e-4, 1e-18);
  EXPECT_EQ(v.details.at("speed_of_max"), 1e-4);
  EXPECT_EQ(v.details.at("head_on"), 3.0);
  RunData none = run;
  for (auto& p : none.pairs)
    p.head_on = false;
  EXPECT_THAT(
      [&] { Target("pair_head_on_eps_n").evaluate(none); },
      ThrowsMessage<InputError>(HasSubstr("target 1 (pair_head_on_eps_n): pairs.csv has no head-on")));
}

// Simulated E_T = 100 - t/2 (tau), observed every tau, first contact at row 20 (impact at t = 19); PIV pairs
// at t = 30, 40, ..., 90 tau (in seconds) with a frame interval of 10 tau and energy `factor(k)` x the exact
// interval mean (linear: the value at the midpoint) in m cm^2/s^2.
template <class Factor>
RunData piv_run(Factor factor) {
  RunData run = scene_run(4, 120.0, false);
  auto& o = run.sim->obs;
  for (std::size_t i = 0; i < o.t.size(); ++i) {
    o.E_T[i] = 100.0 - 0.5 * o.t[i];
    o.contacts[i] = i >= 20 ? 3.0 : 0.0;
  }
  const double tau_s = run.resolved.units.tau_s();
  const double c2 = std::pow(run.resolved.units.sigma_cm / tau_s, 2);
  PivData p;
  p.frame_interval = 10.0 * tau_s;
  for (int k = 0; k < 7; ++k) {
    const double t = 30.0 + 10.0 * k;
    p.t.push_back(t * tau_s);
    p.energy.push_back(factor(k) * (100.0 - 0.5 * t) * c2);
  }
  run.piv = std::move(p);
  return run;
}

TEST(ConservationMetricPiv, ConstantRatioIsRecovered) {
  const RunData run = piv_run([](int) { return 0.9; });
  const auto v = Target("piv_energy_ratio", TargetSource::piv).evaluate(run);
  EXPECT_NEAR(v.value, 0.9, 1e-12);
  EXPECT_NEAR(v.details.at("min"), 0.9, 1e-12);
  EXPECT_NEAR(v.details.at("max"), 0.9, 1e-12);
  EXPECT_NEAR(v.details.at("mean"), 0.9, 1e-12);
  EXPECT_EQ(v.details.at("pairs"), 7.0);
  EXPECT_EQ(v.details.at("t_impact"), 19.0);
  // No scatter: the round-off floor.
  EXPECT_EQ(v.uncertainty, 1e-12);
  EXPECT_THAT(v.uncertainty_method, HasSubstr("round-off floor"));
  // One pair (t = 90 tau, 71 tau after the impact): the relative change of E_T in its interval, 5 / 55, x
  // 0.9.
  const auto one = Target("piv_energy_ratio", TargetSource::piv).evaluate(run, {{"window", {70.0, 72.0}}});
  EXPECT_EQ(one.details.at("pairs"), 1.0);
  EXPECT_NEAR(one.uncertainty, 0.9 * 5.0 / 55.0, 1e-12);
}

TEST(ConservationMetricPiv, WorstPairInTheWindowAndTheScatter) {
  const double f[] = {1.02, 0.95, 1.08, 0.97, 1.01, 0.7, 1.0};
  const RunData run = piv_run([&](int k) { return f[k]; });
  const auto v = Target("piv_energy_ratio", TargetSource::piv).evaluate(run);
  EXPECT_NEAR(v.value, 0.7, 1e-12);
  EXPECT_NEAR(v.details.at("time_of_worst"), 90.0 - 19.0 - 10.0, 1e-12);  // pair 5, t = 80 tau
  // Since the impact (t = 19 tau) the pairs are at 11, 21, ..., 71 tau: [15, 45] holds pairs 1-3.
  const auto w = Target("piv_energy_ratio", TargetSource::piv).evaluate(run, {{"window", {15.0, 45.0}}});
  EXPECT_NEAR(w.value, 1.08, 1e-12);
  EXPECT_EQ(w.details.at("pairs"), 3.0);
  const double mean = (0.95 + 1.08 + 0.97) / 3.0;
  const double sd =
      std::sqrt((std::pow(0.95 - mean, 2) + std::pow(1.08 - mean, 2) + std::pow(0.97 - mean, 2)) / 2.0);
  EXPECT_NEAR(w.uncertainty, sd, 1e-12);
  EXPECT_NEAR(w.details.at("mean"), mean, 1e-12);
  // The same window in seconds for a physical target.
  const double tau_s = run.resolved.units.tau_s();
  const auto s = Target("piv_energy_ratio", TargetSource::piv, core::Units::System::physical)
                     .evaluate(run, {{"window", {15.0 * tau_s, 45.0 * tau_s}}});
  EXPECT_NEAR(s.value, 1.08, 1e-12);
}

// The other engine's pairs.csv of pairs_run()'s collisions with each E_f/E_i multiplied by exp(d_k).
std::filesystem::path write_other_engine(const RunData& run, const std::vector<double>& d) {
  const auto dir = run.dir / "engines" / "lammps";
  std::filesystem::create_directories(dir);
  std::ofstream out(dir / "pairs.csv");
  out << "# the other "
         "engine\nkind,speed,impact,energy_ratio,eps_n,eps_t,px_before,py_before,px_after,py_after,"
         "L_before,L_after\n";
  out.precision(17);
  for (std::size_t k = 0; k < run.pairs.size(); ++k) {
    const auto& p = run.pairs[k];
    out << (p.head_on ? "head_on" : "random") << ',' << p.speed << ',' << p.impact << ','
        << p.energy_ratio * std::exp(d[k]) << ',' << p.eps_n << ",0,0,0,0,0,0,0\n";
  }
  return dir;
}

MetricValue engine_ratio(const RunData& run) {
  Target t("pair_rms_log_energy_ratio");
  return metric(t.spec.metric).evaluate(run, MetricArgs(t.spec, {}, {}, {{"against", "lammps"}}));
}

TEST(ConservationMetricPairs, EnginesEnergyRatiosDifferByTheirRmsLog) {
  RunData run = pairs_run();
  run.dir = gb::test::scratch_dir("gb_pairs_engine", "rms");
  const std::vector<double> d = {0.01, -0.02, 0.0, 0.03, 0.0, 0.01, -0.01};
  write_other_engine(run, d);
  double sum = 0.0;
  for (const double x : d)
    sum += x * x;
  const auto v = engine_ratio(run);
  EXPECT_NEAR(v.value, std::sqrt(sum / 7.0), 1e-12);
  EXPECT_NEAR(v.details.at("max_abs_log_ratio"), 0.03, 1e-12);
  EXPECT_EQ(v.details.at("collisions"), 7.0);
  // The same ratios: 0, and the uncertainty is the integration error's floor.
  write_other_engine(run, std::vector<double>(7, 0.0));
  const auto same = engine_ratio(run);
  EXPECT_NEAR(same.value, 0.0, 1e-15);
  EXPECT_EQ(same.uncertainty, 2e-3);
  // Another case's collisions are refused, naming the collision.
  run.pairs[2].speed *= 1.5;
  EXPECT_THAT([&] { engine_ratio(run); }, ThrowsMessage<InputError>(HasSubstr("collision 3 of ")));
  run.pairs.pop_back();
  EXPECT_THAT([&] { engine_ratio(run); },
              ThrowsMessage<InputError>(HasSubstr("has 7 collisions, this run 6")));
}

TEST(ConservationMetricPairs, AnEngineRunThatWasNotMadeIsSkippedAndAFailedOneAnError) {
  RunData run = pairs_run();
  run.dir = gb::test::scratch_dir("gb_pairs_engine", "skip");
  const auto dir = run.dir / "engines" / "lammps";
  EXPECT_THAT([&] { engine_ratio(run); }, ThrowsMessage<InputError>(HasSubstr("no LAMMPS run of this case")));
  std::filesystem::create_directories(dir);
  std::ofstream(dir / "skipped.txt") << "lmp not found: apt-get install lammps\n";
  EXPECT_THAT([&] { engine_ratio(run); }, ThrowsMessage<Skipped>(HasSubstr("lmp not found")));
  std::filesystem::remove(dir / "skipped.txt");
  std::ofstream(dir / "failed.txt") << "LAMMPS stopped\n";
  EXPECT_THAT([&] { engine_ratio(run); },
              ThrowsMessage<InputError>(HasSubstr("the LAMMPS run failed: LAMMPS stopped")));
}

TEST(ConservationMetricPiv, NeedsThePiv) {
  RunData run = piv_run([](int) { return 1.0; });
  run.piv.reset();
  EXPECT_THAT([&] { Target("piv_energy_ratio", TargetSource::piv).evaluate(run); },
              ThrowsMessage<InputError>(HasSubstr("target 1 (piv_energy_ratio): the run has no PIV")));
}

TEST(ConservationMetricRegistry, SourcesAndWhatEachReads) {
  for (const char* name : {"momentum_drift", "angular_momentum_drift"}) {
    EXPECT_TRUE(metric(name).reads_scene) << name;
    EXPECT_TRUE(metric(name).reads_pairs) << name;
  }
  EXPECT_TRUE(metric("piv_energy_ratio").reads_scene);
  EXPECT_FALSE(metric("piv_energy_ratio").reads_pairs);
  EXPECT_EQ(metric("piv_energy_ratio").sources, std::vector<TargetSource>{TargetSource::piv});
  for (const char* name : {"pair_energy_ratio", "pair_head_on_eps_n", "pair_rms_log_energy_ratio"}) {
    EXPECT_FALSE(metric(name).reads_scene) << name;
    EXPECT_TRUE(metric(name).reads_pairs) << name;
    EXPECT_EQ(metric(name).sources, std::vector<TargetSource>{TargetSource::simulation});
  }
}

}  // namespace
}  // namespace gb::compare
