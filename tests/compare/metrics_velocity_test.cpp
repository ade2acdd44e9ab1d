// SPDX-License-Identifier: MIT
// Tests of the velocity metrics (compare/metrics_velocity.cpp) and their inputs
// (compare/inputs_velocity.cpp). Runs are built in memory: a parsed case (clusters at v0 = 52 cm/s, physical
// units), observables whose contacts put the impact at t = 0.09 s, and frames or PIV pairs whose velocities
// are seeded draws times v0. Independent expectations: alpha = 1 (Laplace) and 2 (Gaussian); the kurtosis 6
// and 3 and their asymptotic standard errors sqrt(1188/n) and sqrt(24/n) (delta method, beta8 - beta4^2 - 4
// beta4 beta6 + 4 beta4^3 for a symmetric law); the sup-distance 2 Phi(d/2) - 1 between N(0,1) and N(d,1)
// with the binomial SD of the ECDF difference at the crossing; exact D of two integer grids; Kolmogorov's
// Q_KS from its series evaluated with mpmath at 40 digits.
#include <fmt/format.h>
#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <cmath>
#include <cstdint>
#include <filesystem>
#include <fstream>
#include <numbers>
#include <random>
#include <string>
#include <vector>

#include "compare/inputs.hpp"
#include "compare/metric.hpp"
#include "core/case.hpp"
#include "core/error.hpp"

namespace gb::compare {
namespace {

using ::testing::AllOf;
using ::testing::HasSubstr;
using ::testing::ThrowsMessage;

constexpr double v0_cm_s = 52.0;
constexpr double c_cm_s = 3.0e5;
constexpr double v0 = v0_cm_s / c_cm_s;  // sigma/tau
constexpr double tau_s = 0.8 / c_cm_s;
constexpr double t_impact_s = 0.09;  // the observation before the first contact, see make_run()
const std::string case_file = "/tmp/granbench_velocity_test/case.toml";

const std::string case_head = R"(name = "velocity_test"
[units]
system = "physical"
sigma_cm = 0.8
sound_speed_cm_s = 3.0e5
[box]
width = 61.0
height = 61.0
[initial]
source = "clusters"
[initial.clusters]
shape = "circle"
n = 80
v0 = 52.0
gap = 1.0
[run]
t_end = 2.0
observe_interval = 0.01
frame_interval = 0.1
[film]
)";

// Seeded draws; mt19937_64 is fully specified by the standard, and the transforms are written out, so every
// platform draws the same numbers.
class Draws {
 public:
  explicit Draws(std::uint64_t seed) : g_(seed) {}
  double uniform() { return (static_cast<double>(g_() >> 11) + 0.5) * 0x1p-53; }  // in (0, 1)
  double laplace(double b) {
    const double u = uniform() - 0.5;
    return (u < 0.0 ? b : -b) * std::log(1.0 - 2.0 * std::abs(u));
  }
  double gaussian(double mean, double sd) {  // Box-Muller
    const double r = std::sqrt(-2.0 * std::log(uniform()));
    return mean + sd * r * std::cos(2.0 * std::numbers::pi * uniform());
  }
  std::vector<double> laplace(double b, std::size_t n) {
    std::vector<double> v(n);
    for (double& x : v)
      x = laplace(b);
    return v;
  }
  std::vector<double> gaussian(double mean, double sd, std::size_t n) {
    std::vector<double> v(n);
    for (double& x : v)
      x = gaussian(mean, sd);
    return v;
  }

 private:
  std::mt19937_64 g_;
};

// A run with observables (no contact before t = 0.1 s, so the impact is the observation at 0.09 s) and no
// frames yet. `targets` are [[target]] tables appended to the case.
RunData make_run(const std::string& targets, const std::string& head = case_head) {
  RunData run;
  run.resolved = core::parse_case(head + targets, case_file);
  SimData sim;
  for (int k = 0; k <= 200; ++k) {
    sim.obs.t.push_back(0.01 * k / tau_s);
    sim.obs.E_T.push_back(k < 10 ? 1.0 : 0.5);
    sim.obs.E_R.push_back(0.0);
    sim.obs.contacts.push_back(k < 10 ? 0.0 : 5.0);
  }
  run.sim = std::move(sim);
  return run;
}

// A frame `time` s after the impact whose vx are v_x * v0 (v_x in units of v0) and vy = v_y * v0.
void add_frame(RunData& run, double time, const std::vector<double>& v_x, std::vector<double> v_y = {}) {
  if (v_y.empty()) v_y.assign(v_x.size(), 0.0);
  SimFrame f;
  f.t = (t_impact_s + time) / tau_s;
  for (std::size_t i = 0; i < v_x.size(); ++i) {
    f.x.push_back(0.0);
    f.y.push_back(0.0);
    f.omega.push_back(0.0);
    f.vx.push_back(v_x[i] * v0);
    f.vy.push_back(v_y[i] * v0);
  }
  run.sim->frames.push_back(std::move(f));
}

// A PIV pair `time` s after the impact with u = v_x * v0 (cm/s) and the windows' masses (default 1).
void add_field(RunData& run, double time, const std::vector<double>& v_x, std::vector<double> mass = {}) {
  if (mass.empty()) mass.assign(v_x.size(), 1.0);
  if (!run.piv) {
    run.piv.emplace();
    run.piv->frame_interval = 0.01;
  }
  PivField f;
  f.t = t_impact_s + time;
  for (const double v : v_x) {
    f.u.push_back(v * v0_cm_s);
    f.v.push_back(0.0);
  }
  f.mass = std::move(mass);
  run.piv->t.push_back(f.t);
  run.piv->energy.push_back(1.0);
  run.piv->fields.push_back(std::move(f));
}

MetricValue evaluate(const RunData& run, std::size_t target) {
  const core::TargetSpec& t = run.resolved.targets.at(target);
  const MetricArgs args = check_target(t, case_file);
  return metric_of(t, case_file).evaluate(run, args);
}

std::string target(const std::string& metric, const std::string& keys,
                   const std::string& source = "simulation") {
  return "[[target]]\nmetric = \"" + metric + "\"\nsource = \"" + source + "\"\nexpected = 0.0\n" + keys +
         "\n";
}

// ---- the registry ----

TEST(VelocityMetricRegistry, FourSceneMetricsReadingBothSources) {
  const auto all = velocity_metrics();
  std::vector<std::string> names;
  for (const auto& m : all) {
    names.push_back(m.name);
    EXPECT_TRUE(m.reads_scene) << m.name;
    EXPECT_FALSE(m.reads_pairs) << m.name;
    EXPECT_FALSE(m.value_is_time) << m.name;
    EXPECT_EQ(m.sources.size(), 2u) << m.name;
    for (const auto& k : m.keys)
      EXPECT_FALSE(k.doc.empty()) << m.name << "." << k.name;
  }
  EXPECT_THAT(names, ::testing::ElementsAre("tail_alpha", "tail_kurtosis",
                                            "tail_aic_exponential_minus_gaussian", "ks_velocity"));
}

// ---- tail_alpha ----

// n = 5000: alpha's error is about 0.03 (exponential) and 0.06 (Gaussian), so 1 and 2 are told apart by
// some 15 sigma; each assertion allows 2 sigma.
TEST(VelocityMetricTailAlpha, LaplaceSamplesGiveOne) {
  RunData run = make_run(target("tail_alpha", "time = 0.5\nbootstrap = 0"));
  add_frame(run, 0.5, Draws(11).laplace(0.3, 5000));
  const MetricValue m = evaluate(run, 0);
  EXPECT_LT(m.uncertainty, 0.06);
  EXPECT_LT(std::abs(m.value - 1.0), 2.0 * m.uncertainty) << m.value << " +- " << m.uncertainty;
  EXPECT_EQ(m.details.at("n_tail"), 5000.0);
  EXPECT_THAT(m.uncertainty_method, HasSubstr("Fisher"));
}

TEST(VelocityMetricTailAlpha, GaussianSamplesGiveTwo) {
  RunData run = make_run(target("tail_alpha", "time = 0.5\nbootstrap = 0"));
  add_frame(run, 0.5, Draws(12).gaussian(0.0, 0.3, 5000));
  const MetricValue m = evaluate(run, 0);
  EXPECT_LT(m.uncertainty, 0.12);
  EXPECT_LT(std::abs(m.value - 2.0), 2.0 * m.uncertainty) << m.value << " +- " << m.uncertainty;
}

// The tail beyond v_min of a Laplace law is exponential again; v_c = b.
TEST(VelocityMetricTailAlpha, TailBeyondVMinAboutZero) {
  RunData run = make_run(target("tail_alpha", "time = 0.5\nbootstrap = 0\nv_min = 0.3\ncenter = \"zero\""));
  add_frame(run, 0.5, Draws(13).laplace(0.3, 8000));
  const MetricValue m = evaluate(run, 0);
  EXPECT_LT(std::abs(m.value - 1.0), 2.0 * m.uncertainty) << m.value << " +- " << m.uncertainty;
  EXPECT_EQ(m.details.at("center"), 0.0);
  EXPECT_NEAR(m.details.at("n_tail"), 8000.0 * std::exp(-1.0), 4.0 * std::sqrt(8000.0 * 0.37 * 0.63));
  EXPECT_NEAR(m.details.at("v_c"), 0.3, 0.3 * 0.1);
}

// A bootstrap of 100 resamples against the Fisher information: two estimates of the same error (the
// bootstrap SD of 100 replicates is itself uncertain by about 7 %).
TEST(VelocityMetricTailAlpha, BootstrapErrorAgreesWithFisher) {
  RunData run = make_run(target("tail_alpha", "time = 0.5\nbootstrap = 100"));
  add_frame(run, 0.5, Draws(14).laplace(0.3, 1000));
  const MetricValue m = evaluate(run, 0);
  EXPECT_THAT(m.uncertainty_method, HasSubstr("bootstrap"));
  EXPECT_NEAR(m.details.at("alpha_stat"), m.details.at("alpha_fisher"), 0.25 * m.details.at("alpha_fisher"));
  EXPECT_LT(std::abs(m.value - 1.0), 2.0 * m.uncertainty);
}

// Calibration: over 30 seeded replicates of n = 1000, |alpha - alpha_true| < 2 sigma in at least 90 % (95 %
// expected for an honest 1-sigma error; the window systematics only make it more).
int inside_two_sigma(double alpha_true) {
  int inside = 0;
  for (int r = 0; r < 30; ++r) {
    RunData run = make_run(target("tail_alpha", "time = 0.5\nbootstrap = 0"));
    Draws d(1000 + static_cast<std::uint64_t>(r));
    add_frame(run, 0.5, alpha_true == 1.0 ? d.laplace(0.3, 1000) : d.gaussian(0.0, 0.3, 1000));
    const MetricValue m = evaluate(run, 0);
    if (std::abs(m.value - alpha_true) < 2.0 * m.uncertainty) ++inside;
  }
  return inside;
}

TEST(VelocityMetricTailAlpha, ErrorIsCalibratedOverLaplaceReplicates) {
  EXPECT_GE(inside_two_sigma(1.0), 27);
}

TEST(VelocityMetricTailAlpha, ErrorIsCalibratedOverGaussianReplicates) {
  EXPECT_GE(inside_two_sigma(2.0), 27);
}

// ---- tail_kurtosis ----

// The bootstrap SD of a heavy-tailed kurtosis runs low and follows the sample's own tail (a sample with a
// light tail has both a low kurtosis and a low SD: here 5.58 +- 0.22 against 6 +- 0.34 analytic, 0.33 over
// 300 Monte Carlo replicates), hence the loose lower bound.
TEST(VelocityMetricKurtosis, LaplaceGivesSix) {
  const std::size_t n = 10000;
  RunData run = make_run(target("tail_kurtosis", "time = 0.5"));
  add_frame(run, 0.5, Draws(21).laplace(0.3, n));
  const MetricValue m = evaluate(run, 0);
  const double se = std::sqrt(1188.0 / static_cast<double>(n));  // 0.34
  EXPECT_GT(m.uncertainty, 0.5 * se);
  EXPECT_LT(m.uncertainty, 1.6 * se);
  EXPECT_LT(std::abs(m.value - 6.0), 3.0 * m.uncertainty) << m.value << " +- " << m.uncertainty;
}

TEST(VelocityMetricKurtosis, GaussianGivesThree) {
  const std::size_t n = 10000;
  RunData run = make_run(target("tail_kurtosis", "time = 0.5"));
  add_frame(run, 0.5, Draws(22).gaussian(0.1, 0.3, n));
  const MetricValue m = evaluate(run, 0);
  const double se = std::sqrt(24.0 / static_cast<double>(n));  // 0.049
  EXPECT_NEAR(m.uncertainty, se, 0.25 * se);
  EXPECT_LT(std::abs(m.value - 3.0), 3.0 * m.uncertainty) << m.value << " +- " << m.uncertainty;
}

// ---- tail_aic_exponential_minus_gaussian ----

TEST(VelocityMetricAic, NegativeForLaplacePositiveForGaussian) {
  RunData run = make_run(target("tail_aic_exponential_minus_gaussian", "time = 0.5") +
                         target("tail_aic_exponential_minus_gaussian", "time = 0.5", "piv"));
  add_frame(run, 0.5, Draws(31).laplace(0.3, 3000));
  add_field(run, 0.5, Draws(32).gaussian(0.0, 0.3, 3000));
  const MetricValue lap = evaluate(run, 0);
  const MetricValue gau = evaluate(run, 1);
  EXPECT_LT(lap.value + 3.0 * lap.uncertainty, 0.0) << lap.value << " +- " << lap.uncertainty;
  EXPECT_GT(gau.value - 3.0 * gau.uncertainty, 0.0) << gau.value << " +- " << gau.uncertainty;
  EXPECT_THAT(lap.uncertainty_method, HasSubstr("200 resamples"));
  // The pointwise log-densities the uncertainty is built from sum to fits::fit_tail's AIC difference, and
  // the bootstrap agrees with Vuong's analytic SD.
  for (const MetricValue* m : {&lap, &gau}) {
    EXPECT_NEAR(m->details.at("pointwise_sum"), m->value, 1e-6 * std::abs(m->value));
    EXPECT_NEAR(m->uncertainty, m->details.at("vuong_sd"), 0.15 * m->details.at("vuong_sd"));
  }
}

// The same tail fitted above v_min = 0.3 (one Laplace scale): the exponential still wins, and the spread of
// the difference over 40 seeded replicates matches the mean reported uncertainty (a replicate SD of 40
// values is itself uncertain by about 11 %).
TEST(VelocityMetricAic, UncertaintyMatchesTheSpreadOverReplicates) {
  std::vector<double> values, errors;
  for (int r = 0; r < 40; ++r) {
    RunData run = make_run(target("tail_aic_exponential_minus_gaussian",
                                  "time = 0.5\nv_min = 0.3\ncenter = \"zero\"\nbootstrap = 50"));
    add_frame(run, 0.5, Draws(2000 + static_cast<std::uint64_t>(r)).laplace(0.3, 1000));
    const MetricValue m = evaluate(run, 0);
    values.push_back(m.value);
    errors.push_back(m.uncertainty);
  }
  double mean = 0.0, var = 0.0, err = 0.0;
  for (std::size_t i = 0; i < values.size(); ++i) {
    mean += values[i] / 40.0;
    err += errors[i] / 40.0;
  }
  for (const double v : values)
    var += (v - mean) * (v - mean) / 39.0;
  EXPECT_LT(mean, 0.0);
  EXPECT_NEAR(err, std::sqrt(var), 0.35 * std::sqrt(var)) << "mean " << mean;
}

// ---- ks_velocity ----

// Same law, n = 4000 each: D stays below the 1 % critical value 1.628/sqrt(n) of Kolmogorov's distribution
// (n = n1 n2/(n1 + n2) = 2000), and is within a few of its bootstrap SDs of 0 (D >= 0 is biased up by about
// 0.87/sqrt(n), some 3 SD).
TEST(VelocityMetricKs, SameLawGivesNearZero) {
  RunData run = make_run(target("ks_velocity", "time = 0.5\nagainst = \"piv\""));
  add_frame(run, 0.5, Draws(41).laplace(0.3, 4000));
  add_field(run, 0.5, Draws(42).laplace(0.3, 4000));
  const MetricValue m = evaluate(run, 0);
  EXPECT_EQ(m.details.at("n_eff_combined"), 2000.0);
  EXPECT_LT(m.value, 1.628 / std::sqrt(2000.0));
  EXPECT_LT(m.value, 5.0 * m.uncertainty) << m.value << " +- " << m.uncertainty;
  EXPECT_GT(m.details.at("p_value"), 0.01);
}

// N(0,1) against N(0.5,1) (in units of 0.3 v0): D = 2 Phi(0.25) - 1, reached at the midpoint where the ECDF
// difference has the binomial SD sqrt(p (1 - p) (1/n1 + 1/n2)), p = Phi(0.25).
TEST(VelocityMetricKs, ShiftedGaussiansGiveTheAnalyticDistance) {
  const double D_exact = 0.19741265136584745, p = 0.59870632568292372, n = 4000.0;
  RunData run = make_run(target("ks_velocity", "time = 0.5\nagainst = \"simulation\"", "piv"));
  add_frame(run, 0.5, Draws(43).gaussian(0.0, 0.3, 4000));
  add_field(run, 0.5, Draws(44).gaussian(0.15, 0.3, 4000));
  const MetricValue m = evaluate(run, 0);
  const double sd = std::sqrt(p * (1.0 - p) * 2.0 / n);  // 0.011
  EXPECT_NEAR(m.uncertainty, sd, 0.3 * sd);
  EXPECT_LT(std::abs(m.value - D_exact), 2.0 * m.uncertainty) << m.value << " +- " << m.uncertainty;
  EXPECT_LT(m.details.at("p_value"), 1e-20);
}

std::filesystem::path write_csv(const std::string& name, const std::string& header,
                                const std::vector<double>& v) {
  const auto dir = std::filesystem::temp_directory_path() / "granbench_velocity_test";
  std::filesystem::create_directories(dir);
  const auto path = dir / name;
  std::ofstream out(path);
  out << "# reference sample, units of v0\n\n" << header << "\n";
  for (const double x : v)
    out << fmt::format("{:.17g}", x) << (header == "v" ? "" : ",1") << "\n";
  return path;
}

TEST(VelocityMetricKs, AgainstAReferenceCsv) {
  const double D_exact = 0.19741265136584745;
  const std::vector<double> ref = Draws(46).gaussian(0.15, 0.3, 4000);
  const auto weighted = write_csv("ref_weighted.csv", "v,weight", ref);
  const auto plain = write_csv("ref_plain.csv", "v", ref);
  RunData run = make_run(
      target("ks_velocity",
             "time = 0.5\nagainst = \"reference\"\nreference = \"" + weighted.string() + "\"") +
      target("ks_velocity", "time = 0.5\nagainst = \"reference\"\nreference = \"" + plain.string() + "\""));
  add_frame(run, 0.5, Draws(45).gaussian(0.0, 0.3, 4000));
  const MetricValue a = evaluate(run, 0);
  const MetricValue b = evaluate(run, 1);
  EXPECT_LT(std::abs(a.value - D_exact), 2.0 * a.uncertainty) << a.value << " +- " << a.uncertainty;
  EXPECT_DOUBLE_EQ(a.value, b.value);
  EXPECT_EQ(a.details.at("n_samples_other"), 4000.0);
  EXPECT_FALSE(a.details.contains("time_used_other"));
}

// Two grids j and j + k + 1/2 (j = 0 .. 999): D = (k + 1)/1000 exactly, and the p-value is Q_KS at
// lambda = (sqrt(500) + 0.12 + 0.11/sqrt(500)) D (mpmath: 0.0524861211 for D = 0.06 on the series branch,
// 0.3935265460 for D = 0.04 on the small-lambda branch).
TEST(VelocityMetricKs, ExactDistanceAndPValueOfTwoGrids) {
  std::vector<double> a(1000);
  for (std::size_t j = 0; j < a.size(); ++j)
    a[j] = 0.001 * static_cast<double>(j);
  const auto shifted = [&](double k) {
    std::vector<double> b = a;
    for (double& x : b)
      x += 0.001 * (k + 0.5);
    return b;
  };
  const auto b59 = write_csv("grid59.csv", "v", shifted(59.0));
  const auto b39 = write_csv("grid39.csv", "v", shifted(39.0));
  RunData run = make_run(
      target("ks_velocity", "time = 0.5\nagainst = \"reference\"\nreference = \"" + b59.string() + "\"") +
      target("ks_velocity", "time = 0.5\nagainst = \"reference\"\nreference = \"" + b39.string() + "\""));
  add_frame(run, 0.5, a);
  const MetricValue m59 = evaluate(run, 0);
  const MetricValue m39 = evaluate(run, 1);
  EXPECT_NEAR(m59.value, 0.06, 1e-12);
  EXPECT_NEAR(m39.value, 0.04, 1e-12);
  EXPECT_NEAR(m59.details.at("p_value"), 0.0524861211, 1e-9);
  EXPECT_NEAR(m39.details.at("p_value"), 0.3935265460, 1e-9);
}

TEST(VelocityMetricKs, BadAgainstOrReferenceNameTheTarget) {
  RunData run =
      make_run(target("ks_velocity", "time = 0.5\nagainst = \"simulation\"") +
               target("ks_velocity", "time = 0.5\nagainst = \"piv\"\nreference = \"x.csv\"") +
               target("ks_velocity", "time = 0.5\nagainst = \"reference\"") +
               target("ks_velocity", "time = 0.5\nagainst = \"reference\"\nreference = \"nope.csv\""));
  add_frame(run, 0.5, Draws(47).gaussian(0.0, 0.3, 100));
  EXPECT_THAT([&] { evaluate(run, 0); },
              ThrowsMessage<InputError>(AllOf(HasSubstr("target 1 (ks_velocity)"), HasSubstr("own source"))));
  EXPECT_THAT([&] { evaluate(run, 1); },
              ThrowsMessage<InputError>(AllOf(HasSubstr("target 2 (ks_velocity)"), HasSubstr("only with"))));
  EXPECT_THAT([&] { evaluate(run, 2); }, ThrowsMessage<InputError>(AllOf(HasSubstr("target 3 (ks_velocity)"),
                                                                         HasSubstr("needs reference"))));
  EXPECT_THAT([&] { evaluate(run, 3); },
              ThrowsMessage<InputError>(AllOf(HasSubstr("target 4 (ks_velocity)"), HasSubstr("nope.csv"))));
}

// ---- weights ----

// A PIV pair whose windows carry masses 1, 2 or 3 against a frame in which each value is repeated as often:
// the same distribution. The ECDFs coincide (D = 0), the tail fit's maximum is the same (the likelihood of
// rescaled weights has the same maximiser), and the kurtosis agrees up to GSL's normalisations, which differ
// at O(1/N): the weighted variance carries (sum w)^2 / ((sum w)^2 - sum w^2), the plain one N/(N - 1).
TEST(VelocityMetricWeights, MassWeightsEqualRepeatedSamples) {
  Draws d(51);
  const std::vector<double> v = d.laplace(0.3, 2000);
  std::vector<double> mass, repeated;
  for (const double x : v) {
    const double m = 1.0 + std::floor(3.0 * d.uniform());
    mass.push_back(m);
    for (int k = 0; k < static_cast<int>(m); ++k)
      repeated.push_back(x);
  }
  const std::string keys = "time = 0.5";
  RunData run = make_run(target("tail_kurtosis", keys, "piv") + target("tail_kurtosis", keys) +
                         target("tail_alpha", keys + "\nbootstrap = 0", "piv") +
                         target("tail_alpha", keys + "\nbootstrap = 0") +
                         target("ks_velocity", keys + "\nagainst = \"simulation\"", "piv"));
  add_field(run, 0.5, v, mass);
  add_frame(run, 0.5, repeated);
  const double N = static_cast<double>(repeated.size());
  const MetricValue k_piv = evaluate(run, 0), k_sim = evaluate(run, 1);
  EXPECT_NEAR(k_piv.value, k_sim.value, 5.0 / N * k_sim.value);
  const MetricValue a_piv = evaluate(run, 2), a_sim = evaluate(run, 3);
  EXPECT_NEAR(a_piv.value, a_sim.value, 1e-5);
  // The PIV fit counts n_eff windows, not the sum of the masses: a larger error than the repeated samples'.
  EXPECT_GT(a_piv.details.at("alpha_fisher"), a_sim.details.at("alpha_fisher"));
  // The two sides' values differ by rounding (v0 in sigma/tau and in cm/s), so tied values may be passed one
  // before the other: the ECDFs then part by at most one window's weight for a moment.
  EXPECT_LE(evaluate(run, 4).value, 3.0 / N + 1e-12);
  EXPECT_LT(k_piv.details.at("n_eff"), 2000.0);
}

// ---- inputs ----

TEST(VelocityMetricInputs, ReferenceSpeedIsTheClustersV0) {
  const RunData run = make_run("");
  EXPECT_NEAR(reference_speed(run), v0, 1e-12 * v0);
}

// Without clusters, v0 is the RMS speed |v| at the impact: of the frame nearest it, or, with PIV alone, of
// the mass-weighted windows of the pair nearest it (the pair whose energy first falls 2 % below the first's).
TEST(VelocityMetricInputs, ReferenceSpeedWithoutClustersIsTheRmsSpeedAtTheImpact) {
  std::string head = case_head;
  const std::string clusters =
      "source = \"clusters\"\n[initial.clusters]\nshape = \"circle\"\nn = 80\nv0 = 52.0\n"
      "gap = 1.0\n";
  ASSERT_NE(head.find(clusters), std::string::npos);
  head.replace(head.find(clusters), clusters.size(), "source = \"csv\"\nfile = \"disks.csv\"\n");
  RunData run = make_run(target("tail_kurtosis", "time = 0.5"), head);
  // |v| = 5 v0 and 1 v0 at the impact (RMS sqrt(13) v0); another frame far from it.
  add_frame(run, 0.0, {3.0, 0.6}, {4.0, 0.8});
  add_frame(run, 0.5, {9.0, 9.0}, {9.0, 9.0});
  EXPECT_NEAR(reference_speed(run), std::sqrt(13.0) * v0, 1e-12 * v0);
  const fits::Samples s = velocity_samples(run, run.resolved.targets[0], 0.0, 'x');
  EXPECT_NEAR(s.v[0], 3.0 / std::sqrt(13.0), 1e-12);

  run.sim.reset();
  add_field(run, -0.2, {9.0, 9.0}, {1.0, 1.0});  // before the impact: energy 1
  add_field(run, -0.1, {9.0, 9.0}, {1.0, 1.0});  // energy 0.99: not yet 2 % below
  add_field(run, 0.0, {2.0, 1.0}, {1.0, 3.0});   // energy 0.5: the impact; RMS sqrt((4 + 3) / 4) v0
  add_field(run, 0.1, {9.0, 9.0}, {1.0, 1.0});
  run.piv->energy = {1.0, 0.99, 0.5, 0.4};
  EXPECT_NEAR(reference_speed(run), std::sqrt(7.0 / 4.0) * v0, 1e-9 * v0);
}

// Frames every 0.1 s after the impact, Gaussian except the one at 0.5 s (Laplace): time = 0.53 s picks it,
// in seconds and, for a target in reduced units, in tau.
TEST(VelocityMetricInputs, TheFrameNearestTheTimeIsPicked) {
  const double t_tau = 0.53 / tau_s;
  RunData run = make_run(target("tail_kurtosis", "time = 0.53") +
                         target("tail_kurtosis", fmt::format("time = {:.17g}\nunits = \"reduced\"", t_tau)) +
                         target("tail_kurtosis", "time = 0.53\ncomponent = \"y\""));
  Draws d(61);
  std::vector<double> vx_at_half, vy_at_half;
  for (int j = 0; j <= 10; ++j) {
    std::vector<double> vx = j == 5 ? d.laplace(0.3, 4000) : d.gaussian(0.0, 0.3, 4000);
    std::vector<double> vy = d.gaussian(0.0, 0.1, 4000);
    if (j == 5) {
      vx_at_half = vx;
      vy_at_half = vy;
    }
    add_frame(run, 0.1 * j, vx, vy);
  }
  const MetricValue s = evaluate(run, 0), r = evaluate(run, 1), y = evaluate(run, 2);
  EXPECT_NEAR(s.details.at("time_used"), 0.5, 1e-9);
  EXPECT_NEAR(r.details.at("time_used"), 0.5 / tau_s, 1e-6);
  EXPECT_GT(s.value, 4.5);  // Laplace (6), not the neighbours' Gaussian (3)
  EXPECT_DOUBLE_EQ(s.value, r.value);
  EXPECT_LT(y.value, 3.5);

  double actual = 0.0;
  const fits::Samples sx = velocity_samples(run, run.resolved.targets[0], 0.53, 'x', &actual);
  const fits::Samples sy = velocity_samples(run, run.resolved.targets[0], 0.53, 'y');
  EXPECT_NEAR(actual, 0.5, 1e-9);
  ASSERT_EQ(sx.v.size(), vx_at_half.size());
  EXPECT_TRUE(sx.w.empty());
  for (std::size_t i = 0; i < sx.v.size(); ++i) {
    EXPECT_NEAR(sx.v[i], vx_at_half[i], 1e-12 * std::abs(vx_at_half[i]));
    EXPECT_NEAR(sy.v[i], vy_at_half[i], 1e-12 * std::abs(vy_at_half[i]));
  }
}

TEST(VelocityMetricInputs, PivPairNearestTheTimeInUnitsOfV0WithMassWeights) {
  RunData run = make_run(target("tail_kurtosis", "time = 0.5", "piv"));
  add_field(run, 0.4, {1.0, 2.0}, {3.0, 4.0});
  add_field(run, 0.52, {-0.5, 0.25, 0.75}, {1.0, 2.0, 5.0});
  double actual = 0.0;
  const fits::Samples s = velocity_samples(run, run.resolved.targets[0], 0.5, 'x', &actual);
  EXPECT_NEAR(actual, 0.52, 1e-9);
  ASSERT_EQ(s.v.size(), 3u);
  EXPECT_NEAR(s.v[0], -0.5, 1e-12);
  EXPECT_NEAR(s.v[2], 0.75, 1e-12);
  EXPECT_EQ(s.w, (std::vector<double>{1.0, 2.0, 5.0}));
}

TEST(VelocityMetricInputs, TimeOutsideTheFramesIsAnError) {
  RunData run = make_run(target("tail_kurtosis", "time = 5.0"));
  add_frame(run, 0.4, Draws(62).gaussian(0.0, 0.3, 100));
  add_frame(run, 0.5, Draws(63).gaussian(0.0, 0.3, 100));
  EXPECT_THAT([&] { evaluate(run, 0); },
              ThrowsMessage<InputError>(AllOf(HasSubstr("target 1 (tail_kurtosis)"), HasSubstr("outside"))));
}

TEST(VelocityMetricInputs, MissingTimeKeyNamesTheTarget) {
  RunData run = make_run(target("tail_kurtosis", ""));
  add_frame(run, 0.5, Draws(64).gaussian(0.0, 0.3, 100));
  const core::TargetSpec& t = run.resolved.targets[0];
  EXPECT_THAT([&] { check_target(t, case_file); },
              ThrowsMessage<InputError>(AllOf(HasSubstr("target 1 (tail_kurtosis)"), HasSubstr("time"))));
  // Arguments that skipped the schema check still fail on the missing key, naming the target.
  const MetricArgs args(t, {{"bootstrap", 200.0}}, {}, {{"component", "x"}});
  EXPECT_THAT([&] { metric_of(t, case_file).evaluate(run, args); },
              ThrowsMessage<InputError>(AllOf(HasSubstr("target 1 (tail_kurtosis)"), HasSubstr("time"))));
}

TEST(VelocityMetricInputs, NoPivDataNamesTheTarget) {
  RunData run = make_run(target("tail_alpha", "time = 0.5", "piv") +
                         target("ks_velocity", "time = 0.5\nagainst = \"piv\""));
  add_frame(run, 0.5, Draws(65).gaussian(0.0, 0.3, 100));
  EXPECT_THAT([&] { evaluate(run, 0); },
              ThrowsMessage<InputError>(AllOf(HasSubstr("target 1 (tail_alpha)"), HasSubstr("no PIV"))));
  EXPECT_THAT([&] { evaluate(run, 1); },
              ThrowsMessage<InputError>(AllOf(HasSubstr("target 2 (ks_velocity)"), HasSubstr("no PIV"))));
}

TEST(VelocityMetricInputs, TooFewResamplesIsAnError) {
  RunData run = make_run(target("tail_kurtosis", "time = 0.5\nbootstrap = 5") +
                         target("tail_alpha", "time = 0.5\nbootstrap = 20.5"));
  add_frame(run, 0.5, Draws(66).gaussian(0.0, 0.3, 100));
  EXPECT_THAT(
      [&] { evaluate(run, 0); },
      ThrowsMessage<InputError>(AllOf(HasSubstr("target 1 (tail_kurtosis)"), HasSubstr("bootstrap = 5"))));
  EXPECT_THAT([&] { evaluate(run, 1); }, ThrowsMessage<InputError>(AllOf(HasSubstr("target 2 (tail_alpha)"),
                                                                         HasSubstr("bootstrap = 20.5"))));
}

}  // namespace
}  // namespace gb::compare
