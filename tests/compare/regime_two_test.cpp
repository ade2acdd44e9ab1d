// SPDX-License-Identifier: MIT
// Regime II from the physics: the fit starts when the disks first reach the plate's edges (start = "edges"),
// one run's gamma and the joint gamma of a group of runs, with the jackknife over the members and the
// ensemble's spread.
#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <cmath>
#include <string>
#include <vector>

#include "compare/inputs.hpp"
#include "compare/metric.hpp"
#include "compare/score.hpp"
#include "compare/scorecard.hpp"
#include "core/case.hpp"
#include "core/error.hpp"

namespace gb::compare {
namespace {

// A 100 x 100 box with walls; targets read reduced time.
constexpr const char* box_toml = R"(name = "m"
[box]
width = 100.0
height = 100.0
[initial]
source = "csv"
file = "initial.csv"
[run]
t_end = 1000.0
impact_time = 0.0
frame_interval = 1.0
)";

constexpr double t_jam = 2.0;

// One disk (radius 1), framed every 5 tau, at the box's centre until t_edge, then at x = 99 (its rim on the right wall). E_T/E0 =
// 1 before t = 1, then 0.3 until t_edge (the flat stretch after the jam), then 0.3 ((t - t_jam)/(t_edge -
// t_jam))^-gamma: a pure power law from the edges on, continuous at t_edge.
RunData decay_run(const std::string& name, double gamma, double t_edge) {
  RunData r;
  r.resolved = core::parse_case(box_toml, "/run/" + name + "/case.toml");
  r.resolved.name = name;
  r.dir = "/run/" + name;
  SimData sim;
  sim.radius = {1.0};
  sim.box_width = sim.box_height = 100.0;
  for (int i = 0; i <= 2000; ++i) {
    const double t = 0.5 * i;
    sim.obs.t.push_back(t);
    double e = t < 1.0 ? 1.0 : 0.3;
    if (t > t_edge) e = 0.3 * std::pow((t - t_jam) / (t_edge - t_jam), -gamma);
    sim.obs.E_T.push_back(e);
    sim.obs.E_R.push_back(0.0);
    sim.obs.contacts.push_back(t > 0.0 ? 3.0 : 0.0);
  }
  for (int k = 0; k <= 200; ++k) {
    SimFrame f;
    f.t = 5.0 * k;
    f.x = {f.t >= t_edge ? 99.0 : 50.0};
    f.y = {50.0};
    f.vx = f.vy = f.omega = {0.0};
    sim.frames.push_back(std::move(f));
  }
  r.sim = std::move(sim);
  return r;
}

core::TargetSpec gamma_target(const std::string& metric, const std::string& start) {
  core::TargetSpec t;
  t.metric = metric;
  t.expected_lo = t.expected_hi = 1.8;
  t.tolerance = 0.2;
  t.keys["t_jam"] = core::TargetKey{t_jam, 1};
  if (!start.empty()) t.keys["start"] = core::TargetKey{start, 1};
  return t;
}

MetricValue value_of(const core::TargetSpec& t, const RunData& run) {
  const Score s = evaluate(t, run);
  EXPECT_NE(s.status, Status::error) << s.error;
  return s.measured;
}

TEST(EdgeTime, TheFirstFrameWithADiskAtAWall) {
  const RunData r = decay_run("m", 1.8, 40.0);
  const auto t = gamma_target("late_decay_gamma", "edges");
  const auto when = edge_time(r, t, energy_curve(r, t));
  ASSERT_TRUE(when.has_value());
  EXPECT_DOUBLE_EQ(*when, 40.0);  // the frame at t = 40 is the first with the disk's rim at x = 100
}

TEST(EdgeTime, APivWindowAtTheExperimentsPlateEdge) {
  // An experiment's film: the plate (100 x 100 sigma) at plate_origin (10, 10) sigma; sigma = 0.8 cm.
  RunData r;
  r.resolved = core::parse_case(R"(name = "e"
[units]
system = "physical"
sigma_cm = 0.8
[experiment]
film = "film.h5"
plate_origin = [8.0, 8.0]
[box]
width = 80.0
height = 80.0
[run]
t_end = 10.0
impact_time = 0.0
)",
                                "/cases/e/case.toml");
  r.dir = "/run/e/experiment";
  PivData piv;
  piv.frame_interval = 0.01;
  piv.grid_step = 1.0;  // cm
  for (int j = 0; j < 100; ++j) {
    PivField f;
    f.t = 0.01 * j + 0.005;
    piv.t.push_back(f.t);
    piv.energy.push_back(1.0);
    // A full window at the plate's centre (48 cm), and from pair 60 on one at 0.5 cm inside the left edge
    // (x = 8.5 cm); before that a sliver (a tenth as full) there, which is not a disk.
    f.x = {48.0, 8.5};
    f.y = {48.0, 48.0};
    f.u = f.v = {0.0, 0.0};
    f.mass = {256.0, j >= 60 ? 200.0 : 25.0};
    piv.fields.push_back(std::move(f));
  }
  r.piv = std::move(piv);
  core::TargetSpec t = gamma_target("late_decay_gamma", "edges");
  t.source = core::TargetSource::piv;
  t.units = core::Units::System::physical;
  const EnergyCurve c = energy_curve(r, t);
  const auto when = edge_time(r, t, c);
  ASSERT_TRUE(when.has_value());
  EXPECT_NEAR(*when, 0.605 - c.t_impact, 1e-12);
}

TEST(LateDecayGamma, StartingAtTheEdgesFitsTheDecayNotTheFlatStretch) {
  const RunData r = decay_run("m", 1.8, 40.0);
  const MetricValue edges = value_of(gamma_target("late_decay_gamma", "edges"), r);
  EXPECT_NEAR(edges.value, 1.8, 1e-6);  // a pure power law from t_edge on
  // The uncertainty is the window's systematics: moved 10 % earlier, the window takes in the flat stretch.
  EXPECT_LT(edges.uncertainty, 0.05);
  EXPECT_DOUBLE_EQ(edges.details.at("t_edge"), 40.0);
  EXPECT_DOUBLE_EQ(edges.details.at("window_lo"), 40.0 - t_jam);
  // A window over the flat stretch [3, 30] after t_jam reads its slope, 0: what the physics window avoids.
  core::TargetSpec flat = gamma_target("late_decay_gamma", "");
  flat.keys["window"] = core::TargetKey{std::vector<double>{3.0, 30.0}, 1};
  EXPECT_NEAR(value_of(flat, r).value, 0.0, 1e-6);
}

TEST(LateDecayGamma, NoEdgeReachedIsAnError) {
  const RunData r = decay_run("m", 1.8, 5000.0);  // after the run's end
  const Score s = evaluate(gamma_target("late_decay_gamma", "edges"), r);
  EXPECT_EQ(s.status, Status::error);
  EXPECT_THAT(s.error, testing::HasSubstr("never reach the plate's edges"));
}

TEST(LateDecayGammaJoint, EqualSpansGiveTheMeanSlopeAndItsStandardError) {
  // With every member covering the same span of ln(t - t_jam), the common slope with one prefactor per member
  // is the mean of the members' slopes, and the jackknife of a mean is its standard error, sd / sqrt(n).
  const std::vector<double> gammas = {1.6, 1.75, 1.9, 2.05};
  std::vector<RunData> members;
  for (std::size_t k = 0; k < gammas.size(); ++k)
    members.push_back(decay_run("exp" + std::to_string(k + 1), gammas[k], 40.0));
  core::Group g;
  g.file = "/cases/group.toml";
  g.name = "experiments";
  g.members = {"exp1", "exp2", "exp3", "exp4"};
  g.targets.push_back(gamma_target("late_decay_gamma_joint", "edges"));
  const CaseScore c = score_group(g, members, "/run/experiments");
  ASSERT_EQ(c.targets.size(), 1u);
  const Score& s = c.targets[0].score;
  ASSERT_NE(s.status, Status::error) << s.error;
  double mean = 0.0, ss = 0.0;
  for (double x : gammas)
    mean += x / 4.0;
  for (double x : gammas)
    ss += (x - mean) * (x - mean);
  const double se = std::sqrt(ss / 3.0) / 2.0;
  EXPECT_NEAR(s.measured.value, mean, 1e-9);
  EXPECT_NEAR(s.measured.details.at("jackknife"), se, 1e-9);
  EXPECT_NEAR(s.measured.uncertainty, se, 1e-9);  // no ensemble
  EXPECT_NEAR(s.measured.details.at("gamma_exp3"), 1.9, 1e-9);
  EXPECT_EQ(s.status, Status::pass);  // 1.825 within 1.8 +- 0.2
  EXPECT_EQ(c.members, g.members);
}

TEST(LateDecayGammaJoint, TheEnsemblesSpreadJoinsTheUncertainty) {
  // Four identical members (jackknife 0); the k-th ensemble run of every member has gamma 1.8 + d_k, so the
  // joint fits over the draws are 1.8 + d_k and their spread with the nominal 1.8 is the sd of {0, d_k}.
  const std::vector<double> shifts = {-0.1, 0.05, 0.2};
  std::vector<RunData> members;
  for (int k = 0; k < 4; ++k) {
    RunData m = decay_run("exp" + std::to_string(k + 1), 1.8, 40.0);
    for (double d : shifts)
      m.ensemble.push_back(decay_run(m.resolved.name, 1.8 + d, 40.0));
    members.push_back(std::move(m));
  }
  core::Group g;
  g.file = "/cases/group.toml";
  g.name = "experiments";
  g.members = {"exp1", "exp2", "exp3", "exp4"};
  g.targets.push_back(gamma_target("late_decay_gamma_joint", "edges"));
  const Score s = score_group(g, members, "/run/experiments").targets.at(0).score;
  ASSERT_NE(s.status, Status::error) << s.error;
  const std::vector<double> all = {0.0, -0.1, 0.05, 0.2};
  double mean = 0.0, ss = 0.0;
  for (double x : all)
    mean += x / 4.0;
  for (double x : all)
    ss += (x - mean) * (x - mean);
  EXPECT_NEAR(s.measured.value, 1.8, 1e-9);
  EXPECT_NEAR(s.measured.details.at("ensemble_sd"), std::sqrt(ss / 3.0), 1e-9);
  EXPECT_DOUBLE_EQ(s.measured.details.at("ensemble_n"), 4.0);
  EXPECT_NEAR(s.measured.details.at("ensemble_max"), 2.0, 1e-9);
}

TEST(Group, ParsedWithItsTargetsAndChecked) {
  const core::Group g = core::parse_group(R"(name = "experiments"
members = ["exp1", "exp2"]
[[target]]
metric = "late_decay_gamma_joint"
side = "model"
start = "edges"
expected = 1.8
tolerance = 0.2
[[target]]
metric = "late_decay_gamma_joint"
expected = 1.8
variants = ["full"]
)",
                                          "/cases/experiments/group.toml", "ci");
  EXPECT_EQ(g.members, (std::vector<std::string>{"exp1", "exp2"}));
  ASSERT_EQ(g.targets.size(), 1u);  // the second is for the full variant only
  EXPECT_EQ(g.targets[0].side, "model");
  EXPECT_NO_THROW(check_targets(g));
}

TEST(Group, BadGroupsNameTheFileAndWhatIsWrong) {
  const auto message = [](const char* text) {
    try {
      const core::Group g = core::parse_group(text, "/cases/experiments/group.toml");
      check_targets(g);
    } catch (const InputError& e) {
      return std::string(e.what());
    }
    return std::string("no error");
  };
  EXPECT_THAT(
      message("members = [\"exp1\"]\n[[target]]\nmetric = \"late_decay_gamma_joint\"\nexpected = 1.8\n"),
      testing::AllOf(testing::HasSubstr("group.toml"), testing::HasSubstr("at least two")));
  EXPECT_THAT(
      message("members = [\"a\", \"a\"]\n[[target]]\nmetric = \"late_decay_gamma_joint\"\nexpected = 1\n"),
      testing::HasSubstr("listed twice"));
  EXPECT_THAT(message("members = [\"a\", \"b\"]\n"),
              testing::AllOf(testing::HasSubstr("group.toml"), testing::HasSubstr("[[target]]")));
  // A one-case metric in a group, and a group metric in a case.
  EXPECT_THAT(
      message("members = [\"a\", \"b\"]\n[[target]]\nmetric = \"late_decay_gamma\"\nexpected = 1.8\n"),
      testing::HasSubstr("scores one case's run"));
  core::Case c = core::parse_case(
      std::string(box_toml) + "[[target]]\nmetric = \"late_decay_gamma_joint\"\nexpected = 1.8\n",
      "/cases/m/case.toml");
  try {
    check_targets(c);
    ADD_FAILURE() << "a group metric in a case was accepted";
  } catch (const InputError& e) {
    EXPECT_THAT(e.what(), testing::HasSubstr("group file"));
  }
}

}  // namespace
}  // namespace gb::compare
