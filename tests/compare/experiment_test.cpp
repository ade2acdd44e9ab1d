// SPDX-License-Identifier: MIT
// Scoring an experiment case: each target on its side, the measured impact as t = 0, and the ensemble's
// spread combined with a metric's own uncertainty.
#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <cmath>

#include "compare/inputs.hpp"
#include "compare/score.hpp"
#include "core/case.hpp"

namespace gb::compare {
namespace {

constexpr const char* experiment_toml = R"(name = "e"
[experiment]
film = "film.h5"
ensemble = 2
[box]
width = 100.0
height = 100.0
[run]
t_end = 100.0
[[target]]
metric = "rotational_fraction"
expected = [0.0, 0.05]
relative_to = "initial"
)";

constexpr const char* side_toml = R"(name = "e"
[box]
width = 100.0
height = 100.0
[initial]
source = "csv"
file = "initial.csv"
[run]
t_end = 100.0
impact_time = 10.0
)";

// A side's run: E_T = 1 throughout, E_R / E0 = f after t = 10, contacts from the start (as in a measured
// close-packed cluster, where the contact rule cannot find the impact).
RunData side_run(double f) {
  RunData r;
  r.resolved = core::parse_case(side_toml, "/run/e/model/case.toml");
  r.dir = "/run/e/model";
  r.side = "model";
  SimData sim;
  for (int i = 0; i <= 100; ++i) {
    const double t = i;
    sim.obs.t.push_back(t);
    sim.obs.E_T.push_back(1.0);
    sim.obs.E_R.push_back(t > 10.0 ? f : 0.0);
    sim.obs.contacts.push_back(5.0);
  }
  r.sim = std::move(sim);
  return r;
}

TEST(ExperimentScore, TheMeasuredImpactIsTimeZero) {
  const RunData r = side_run(0.02);
  core::TargetSpec t;
  t.metric = "rotational_fraction";
  const EnergyCurve c = energy_curve(r, t);
  EXPECT_DOUBLE_EQ(c.t_impact, 10.0);  // run.impact_time, not the first observation with contacts (t = 0)
  EXPECT_DOUBLE_EQ(c.t.front(), -10.0);
}

TEST(ExperimentScore, TheEnsembleSpreadJoinsTheUncertainty) {
  RunData run;
  run.resolved = core::parse_case(experiment_toml, "/cases/e/case.toml");
  run.dir = "/run/e";
  RunData model = side_run(0.02);
  model.ensemble.push_back(side_run(0.01));
  model.ensemble.push_back(side_run(0.03));
  run.sides.push_back(model);
  const core::TargetSpec& target = run.resolved.targets.at(0);
  ASSERT_EQ(target.side, "model");
  const Score alone = evaluate(target, model);  // the nominal run, without its ensemble
  const Score s = evaluate_in_case(target, run);
  ASSERT_EQ(s.status, Status::pass) << s.error;
  EXPECT_NEAR(s.measured.value, 0.02, 1e-15);  // the nominal run's value
  // The sample standard deviation of {0.02, 0.01, 0.03} is 0.01.
  EXPECT_NEAR(s.measured.details.at("ensemble_sd"), 0.01, 1e-15);
  EXPECT_EQ(s.measured.details.at("ensemble_n"), 3.0);
  EXPECT_NEAR(s.measured.details.at("ensemble_min"), 0.01, 1e-15);
  EXPECT_NEAR(s.measured.details.at("ensemble_max"), 0.03, 1e-15);
  EXPECT_NEAR(s.measured.uncertainty, std::hypot(alone.measured.uncertainty, 0.01), 1e-15);
  EXPECT_GE(s.measured.uncertainty, 0.01);
}

TEST(ExperimentScore, TheEnsembleSizeAtWhichTheSpreadSettles) {
  // Values in order {0.02 (nominal), 0.01, 0.03, 0.02, 0.02}: the sd of all five is sqrt(2e-4 / 4) = 0.00707;
  // of the first four sqrt(2e-4 / 3) = 0.00816 (15 % off: within 20 %), of the first three 0.01 (41 % off).
  RunData run;
  run.resolved = core::parse_case(experiment_toml, "/cases/e/case.toml");
  run.dir = "/run/e";
  RunData model = side_run(0.02);
  for (const double f : {0.01, 0.03, 0.02, 0.02})
    model.ensemble.push_back(side_run(f));
  run.sides.push_back(model);
  const Score s = evaluate_in_case(run.resolved.targets.at(0), run);
  ASSERT_EQ(s.status, Status::pass) << s.error;
  EXPECT_NEAR(s.measured.details.at("ensemble_sd"), std::sqrt(2e-4 / 4.0), 1e-15);
  EXPECT_EQ(s.measured.details.at("ensemble_settles_at"), 4.0);
}

TEST(ExperimentScore, AMissingSideIsAnError) {
  RunData run;
  run.resolved = core::parse_case(experiment_toml, "/cases/e/case.toml");
  run.dir = "/run/e";
  const Score s = evaluate_in_case(run.resolved.targets.at(0), run);
  EXPECT_EQ(s.status, Status::error);
  EXPECT_THAT(s.error, testing::HasSubstr("side \"model\" was not run (no /run/e/model)"));
}

}  // namespace
}  // namespace gb::compare
