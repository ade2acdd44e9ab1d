// SPDX-License-Identifier: MIT
// The energy metrics (compare/metrics_energy.cpp) and their inputs (compare/inputs.cpp) on synthetic runs
// built in memory, each against a known answer: Sigma = K t^{3/2} (Burton, Lu & Nagel, PRE 88, 062204 (2013),
// Eq. 4) with K exactly Eq. (4)'s, a loss that stops at t*, a late decay (t - t_jam)^{-1.8} (Fig. 7), a known
// peak of E_R / E, curves that differ by a factor 2.
#include <fmt/format.h>
#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <map>
#include <random>
#include <string>
#include <vector>

#include "compare/inputs.hpp"
#include "compare/metric.hpp"
#include "compare/score.hpp"
#include "core/case.hpp"
#include "core/error.hpp"

namespace gb::compare {
namespace {

using ::testing::HasSubstr;

constexpr double pi = 3.14159265358979323846;
constexpr double phi_hex = 0.9068996821171089;  // pi / sqrt(12)

// Two circular clusters of 2000 disks at phi0 = 0.71, v0 = 1.6e-4 (the paper's Fig. 6b values, smaller n).
constexpr const char* clusters_toml = R"(
name = "energy_test"
[box]
width = 400.0
height = 400.0
[initial]
source = "clusters"
[initial.clusters]
shape = "circle"
n = 2000
phi0 = 0.71
v0 = 1.6e-4
[run]
t_end = 1.0e6
)";

constexpr int n_disks = 2000;
constexpr double phi0 = 0.71;
constexpr double v0 = 1.6e-4;
const double a_case = std::sqrt(n_disks / phi0);  // sigma: pi a^2 = n pi / phi0

// Eq. (4)'s prefactor, reduced units (1/tau^{3/2}).
double k_eq4(double phi, double v, double a, double phi_j = 0.907) {
  return 4.0 * std::sqrt(2.0) / (3.0 * pi) * (phi_j / (phi_j - phi)) * std::pow(v / a, 1.5);
}

std::vector<double> log_grid(double lo, double hi, int n) {
  std::vector<double> t(static_cast<std::size_t>(n));
  for (int i = 0; i < n; ++i)
    t[static_cast<std::size_t>(i)] = lo * std::pow(hi / lo, i / (n - 1.0));
  return t;
}

// A run whose simulation's clock has the impact at t_impact (tau): observations at 0 and t_impact with no
// contact (E = E0), then one per `since` (time since the impact, tau) with contacts and E_T = E0 e_t[i],
// E_R = E0 e_r[i].
constexpr double sim_impact = 1000.0;
constexpr double sim_e0 = 2.5;  // m sigma^2 / tau^2

RunData make_run(const std::vector<double>& since, const std::vector<double>& e_t,
                 const std::vector<double>& e_r = {}, const char* toml = clusters_toml) {
  RunData run;
  run.resolved = core::parse_case(toml, "energy_test.toml");
  run.dir = "run/energy_test";
  SimData sim;
  sim.box_width = run.resolved.box.width;
  sim.box_height = run.resolved.box.height;
  auto& o = sim.obs;
  for (const double t0 : {0.0, sim_impact}) {
    o.t.push_back(t0);
    o.E_T.push_back(sim_e0);
    o.E_R.push_back(0.0);
    o.contacts.push_back(0.0);
  }
  for (std::size_t i = 0; i < since.size(); ++i) {
    o.t.push_back(sim_impact + since[i]);
    o.E_T.push_back(sim_e0 * e_t[i]);
    o.E_R.push_back(e_r.empty() ? 0.0 : sim_e0 * e_r[i]);
    o.contacts.push_back(10.0);
  }
  run.sim = std::move(sim);
  return run;
}

// A target of `metric` with its own keys, checked against the metric's schema (as compare does at load).
struct Target {
  core::TargetSpec spec;
  MetricArgs args;
  Target(const std::string& metric, std::map<std::string, core::TargetKey> keys = {},
         core::TargetSource source = core::TargetSource::simulation,
         core::Units::System units = core::Units::System::reduced) {
    spec.metric = metric;
    spec.source = source;
    spec.units = units;
    spec.keys = std::move(keys);
    spec.line = 1;
  }
  MetricValue evaluate(const RunData& run) {
    args = check_target(spec, "energy_test.toml");
    return metric_of(spec, "energy_test.toml").evaluate(run, args);
  }
};

core::TargetKey number(double v) {
  return {v, 2};
}
core::TargetKey range(double lo, double hi) {
  return {std::vector<double>{lo, hi}, 2};
}
core::TargetKey text(std::string s) {
  return {std::move(s), 2};
}

// Sigma = K t^{3/2} exp(noise z) on [100, 1e5] tau (100 points, log-spaced), K = Eq. (4)'s for the case.
struct LossCurve {
  std::vector<double> t, e_t;
};
LossCurve power_loss(double noise, std::uint64_t seed, double k = k_eq4(phi0, v0, a_case)) {
  LossCurve c;
  c.t = log_grid(100.0, 1.0e5, 100);
  std::mt19937_64 rng(seed);
  std::normal_distribution<double> z(0.0, 1.0);
  for (const double t : c.t)
    c.e_t.push_back(1.0 - k * std::pow(t, 1.5) * std::exp(noise * z(rng)));
  return c;
}

// Sigma = 0.85 (t/t*)^{3/2} up to t* = 1e4 tau, flat after (fits/regime.hpp's synthetic curve).
constexpr double t_star = 1.0e4;
// 200 rows on [100, t_end]; with t_end = 1e6, t* lies midway (in ln t) between two rows.
LossCurve loss_then_flat(double t_end = 1.0e6) {
  LossCurve c;
  c.t = log_grid(100.0, t_end, 200);
  for (const double t : c.t)
    c.e_t.push_back(1.0 - 0.85 * std::pow(std::min(t, t_star) / t_star, 1.5));
  return c;
}

// --- inputs ------------------------------------------------------------------------------------------------

TEST(EnergyMetricInputs, SimulationImpactIsTheLastRowWithoutContactAndE0IsItsEnergy) {
  const std::vector<double> since = {10.0, 20.0, 40.0};
  RunData run = make_run(since, {0.9, 0.8, 0.7}, {0.05, 0.04, 0.03});
  run.sim->obs.E_R[1] = 0.5;  // energy in rotation at the impact counts in E0
  Target tg("t_jam");
  const EnergyCurve c = energy_curve(run, tg.spec);
  EXPECT_DOUBLE_EQ(c.t_impact, sim_impact);
  EXPECT_DOUBLE_EQ(c.E0, sim_e0 + 0.5);
  ASSERT_EQ(c.t.size(), 5u);
  EXPECT_DOUBLE_EQ(c.t[0], -sim_impact);
  EXPECT_DOUBLE_EQ(c.t[1], 0.0);
  EXPECT_DOUBLE_EQ(c.t[4], 40.0);
  EXPECT_DOUBLE_EQ(c.E_T[4], sim_e0 * 0.7 / (sim_e0 + 0.5));
  EXPECT_DOUBLE_EQ(c.E_R[2], sim_e0 * 0.05 / (sim_e0 + 0.5));
  const fits::Series s = sigma_series(c);  // t > 0 and Sigma > 0 only
  ASSERT_EQ(s.t.size(), 3u);
  EXPECT_DOUBLE_EQ(s.y[0], 1.0 - sim_e0 * 0.9 / (sim_e0 + 0.5));

  // Physical target: the same rows, times in seconds.
  Target phys("t_jam", {}, core::TargetSource::simulation, core::Units::System::physical);
  const double tau_s = run.resolved.units.tau_s();
  const EnergyCurve p = energy_curve(run, phys.spec);
  EXPECT_DOUBLE_EQ(p.t_impact, sim_impact * tau_s);
  EXPECT_DOUBLE_EQ(p.t[4], 40.0 * tau_s);
  EXPECT_DOUBLE_EQ(to_target_time(run, phys.spec, 3.0), 3.0 * tau_s);
  EXPECT_DOUBLE_EQ(to_target_time(run, tg.spec, 3.0), 3.0);
}

TEST(EnergyMetricInputs, PivE0IsTheMeanOfThePairsBeforeTheImpact) {
  RunData run = make_run({10.0, 20.0}, {0.9, 0.8});
  const double tau_s = run.resolved.units.tau_s();
  PivData piv;
  piv.frame_interval = 200.0 * tau_s;
  // Midpoints at 300, 700, 1100, 1500 tau: the first two end (at 400 and 800) before the impact at 1000.
  for (const double t : {300.0, 700.0, 1100.0, 1500.0})
    piv.t.push_back(t * tau_s);
  piv.energy = {4.0, 6.0, 3.0, 1.0};
  run.piv = piv;
  Target tg("t_jam", {}, core::TargetSource::piv);
  const EnergyCurve c = energy_curve(run, tg.spec);
  EXPECT_DOUBLE_EQ(c.E0, 5.0);
  EXPECT_NEAR(c.t_impact, sim_impact, 1e-9);
  EXPECT_NEAR(c.t[2], 100.0, 1e-9);
  EXPECT_DOUBLE_EQ(c.E_T[3], 0.2);
  EXPECT_TRUE(c.E_R.empty());

  // Without a simulation: the impact is the first pair 2 % below the first pair's energy.
  run.sim.reset();
  run.piv->energy = {4.0, 3.95, 3.5, 1.0};  // 3.95 is only 1.25 % below
  Target phys("t_jam", {}, core::TargetSource::piv, core::Units::System::physical);
  const EnergyCurve q = energy_curve(run, phys.spec);
  EXPECT_DOUBLE_EQ(q.t_impact, 1100.0 * tau_s);
  EXPECT_DOUBLE_EQ(q.E0, (4.0 + 3.95) / 2.0);  // the pairs ending at 400 and 800 tau
  EXPECT_NEAR(q.t[3], 400.0 * tau_s, 1e-15);
}

// --- sigma_exponent ----------------------------------------------------------------------------------------

TEST(EnergyMetricSigmaExponent, ExactPowerLawGivesThreeHalves) {
  const LossCurve c = power_loss(0.0, 1);
  const RunData run = make_run(c.t, c.e_t);
  Target tg("sigma_exponent");
  const MetricValue v = tg.evaluate(run);
  EXPECT_NEAR(v.value, 1.5, 1e-9);
  EXPECT_GT(v.uncertainty, 0.0);
  EXPECT_LT(v.uncertainty, 1e-6);
  EXPECT_GE(v.details.at("n_points"), 50.0);  // the plateau covers most of the three decades
}

TEST(EnergyMetricSigmaExponent, NoisyPowerLawWithinItsUncertainty) {
  const LossCurve c = power_loss(0.02, 7);
  const RunData run = make_run(c.t, c.e_t);
  Target tg("sigma_exponent");
  const MetricValue v = tg.evaluate(run);
  EXPECT_LT(std::abs(v.value - 1.5), v.uncertainty) << v.value << " +- " << v.uncertainty;
  EXPECT_LT(v.uncertainty, 0.02);  // 2 % noise over ~3 decades: alpha to about 0.01
  EXPECT_GT(v.details.at("stat"), 0.0);
}

// Coverage: over 50 seeded replicates of 2 % log-normal noise, |alpha - 3/2| / uncertainty < 2 in at least
// 90 % of them (a Gaussian 2-sigma interval covers 95.4 %; the window systematics make the total
// conservative, so more is expected) and the uncertainty is not inflated beyond use (1 sigma covers < 100 %).
TEST(EnergyMetricSigmaExponent, UncertaintyCoverageOverReplicates) {
  int within_2 = 0, within_1 = 0;
  constexpr int replicates = 50;
  for (int r = 0; r < replicates; ++r) {
    const LossCurve c = power_loss(0.02, 100 + static_cast<std::uint64_t>(r));
    const RunData run = make_run(c.t, c.e_t);
    Target tg("sigma_exponent");
    const MetricValue v = tg.evaluate(run);
    const double z = std::abs(v.value - 1.5) / v.uncertainty;
    within_2 += z < 2.0 ? 1 : 0;
    within_1 += z < 1.0 ? 1 : 0;
  }
  std::printf("[ coverage ] |z| < 1: %d/%d, |z| < 2: %d/%d\n", within_1, replicates, within_2, replicates);
  EXPECT_GE(within_2, 45);
  EXPECT_LT(within_1, replicates);
}

TEST(EnergyMetricSigmaExponent, GivenWindowIsUsed) {
  const LossCurve c = power_loss(0.0, 1);
  const RunData run = make_run(c.t, c.e_t);
  Target tg("sigma_exponent", {{"window", range(999.0, 1.0001e4)}});
  const MetricValue v = tg.evaluate(run);
  EXPECT_NEAR(v.value, 1.5, 1e-9);
  EXPECT_EQ(v.details.at("n_points"), 34.0);  // 33 rows per decade: rows 33 to 66 of the grid
  EXPECT_DOUBLE_EQ(v.details.at("window_lo"), 999.0);
}

// --- sigma_prefactor_ratio ---------------------------------------------------------------------------------

TEST(EnergyMetricSigmaPrefactor, ExactEq4PrefactorGivesRatioOne) {
  const LossCurve c = power_loss(0.0, 1);
  const RunData run = make_run(c.t, c.e_t);  // no frames: the case's phi0
  Target tg("sigma_prefactor_ratio");
  const MetricValue v = tg.evaluate(run);
  EXPECT_NEAR(v.value, 1.0, 1e-9);
  EXPECT_DOUBLE_EQ(v.details.at("phi0_measured"), 0.0);
  EXPECT_DOUBLE_EQ(v.details.at("phi0"), phi0);
  EXPECT_NEAR(v.details.at("a"), a_case, 1e-12);
  EXPECT_NEAR(v.details.at("K_eq4"), k_eq4(phi0, v0, a_case), 1e-12 * k_eq4(phi0, v0, a_case));
  EXPECT_GT(v.uncertainty, 0.0);
}

TEST(EnergyMetricSigmaPrefactor, NoisyPrefactorWithinItsUncertainty) {
  const LossCurve c = power_loss(0.02, 11);
  const RunData run = make_run(c.t, c.e_t);
  Target tg("sigma_prefactor_ratio");
  const MetricValue v = tg.evaluate(run);
  EXPECT_LT(std::abs(v.value - 1.0), 2.0 * v.uncertainty) << v.value << " +- " << v.uncertainty;
  EXPECT_LT(v.uncertainty, 0.02);  // 2 % noise, ~80 points: ln K to ~0.3 %, plus the window's
}

TEST(EnergyMetricSigmaPrefactor, KeysOverrideTheCase) {
  // Sigma made with a = 40, v0 = 2e-4, phi0 = 0.6: the ratio is 1 only with all three keys.
  const double k = k_eq4(0.6, 2e-4, 40.0);
  const LossCurve c = power_loss(0.0, 1, k);
  const RunData run = make_run(c.t, c.e_t);
  Target tg("sigma_prefactor_ratio", {{"a", number(40.0)}, {"v0", number(2e-4)}, {"phi0", number(0.6)}});
  EXPECT_NEAR(tg.evaluate(run).value, 1.0, 1e-9);
  Target only_a("sigma_prefactor_ratio", {{"a", number(40.0)}});
  EXPECT_NEAR(only_a.evaluate(run).value, k / k_eq4(phi0, v0, 40.0), 1e-9);
}

// A frame of two clusters on a triangular lattice of spacing 2 sqrt(phi_hex / phi) (area per site pi / phi):
// the n sites nearest each cluster's centre, the left cluster moving at +v0.
// half: only the sites with x >= 0 (a half disk, flat side at x = 0, round side towards the other cluster).
SimFrame lattice_frame(double phi, int n, bool half = false) {
  const double d = 2.0 * std::sqrt(phi_hex / phi), row = d * std::sqrt(3.0) / 2.0;
  std::vector<std::pair<double, double>> sites;
  for (int r = -60; r <= 60; ++r) {
    for (int c = -60; c <= 60; ++c)
      sites.emplace_back(c * d + ((r % 2 != 0) ? 0.5 * d : 0.0), r * row);
  }
  if (half) std::erase_if(sites, [](const auto& p) { return p.first < 0.0; });
  std::sort(sites.begin(), sites.end(), [](const auto& p, const auto& q) {
    return std::hypot(p.first, p.second) < std::hypot(q.first, q.second);
  });
  sites.resize(static_cast<std::size_t>(n));
  SimFrame f;
  for (const double side : {-1.0, 1.0}) {
    for (const auto& [x, y] : sites) {
      f.x.push_back(200.0 + side * ((half ? 85.0 : 70.0) - x));  // the right cluster mirrored in x
      f.y.push_back(200.0 + y);
      f.vx.push_back(-side * v0);
      f.vy.push_back(0.0);
      f.omega.push_back(0.0);
    }
  }
  return f;
}

TEST(EnergyMetricSigmaPrefactor, MeasuresPhi0OnAHexLattice) {
  const LossCurve c = power_loss(0.0, 1);
  for (const double phi : {0.71, 0.6}) {
    RunData run = make_run(c.t, c.e_t);
    run.sim->frames.push_back(lattice_frame(phi, n_disks));
    run.sim->radius.assign(2 * n_disks, 1.0);
    Target tg("sigma_prefactor_ratio");
    const MetricValue v = tg.evaluate(run);
    EXPECT_DOUBLE_EQ(v.details.at("phi0_measured"), 1.0);
    EXPECT_NEAR(v.details.at("phi0"), phi, 0.02 * phi) << "lattice at phi = " << phi;
    // The ratio uses the measured phi0 in Eq. (4).
    const double measured = v.details.at("phi0");
    EXPECT_NEAR(v.value, k_eq4(phi0, v0, a_case) / k_eq4(measured, v0, a_case), 1e-9);
    std::printf("[ phi0 ] lattice %.2f: measured %.4f from %g disks\n", phi, measured,
                v.details.at("phi0_disks_counted"));
  }
}

TEST(EnergyMetricSigmaPrefactor, MeasuresPhi0OnAHalfDisk) {
  // A half disk of n disks: pi a^2 / 2 = n pi / phi0, so a = sqrt(2 n / phi0); the region counted is the
  // ellipse about the centroid that fits inside the half disk.
  std::string toml = clusters_toml;
  toml.replace(toml.find("\"circle\""), 8, "\"half_disk\"");
  const LossCurve c = power_loss(0.0, 1);
  RunData run = make_run(c.t, c.e_t, {}, toml.c_str());
  run.sim->frames.push_back(lattice_frame(phi0, n_disks, true));
  Target tg("sigma_prefactor_ratio");
  const MetricValue v = tg.evaluate(run);
  EXPECT_NEAR(v.details.at("a"), std::sqrt(2.0 * n_disks / phi0), 1e-9);
  EXPECT_NEAR(v.details.at("phi0"), phi0, 0.02 * phi0);
  std::printf("[ phi0 ] half disk, lattice %.2f: measured %.4f from %g disks\n", phi0, v.details.at("phi0"),
              v.details.at("phi0_disks_counted"));
}

TEST(EnergyMetricSigmaPrefactor, CsvCaseWithoutKeysIsAnError) {
  const std::string csv_case =
      std::string(clusters_toml).substr(0, std::string(clusters_toml).find("[initial]")) +
      "[initial]\nsource = \"csv\"\nfile = \"ic.csv\"\n[run]\nt_end = 1.0e6\n";
  const auto dir = std::filesystem::temp_directory_path() / "gb_energy_metric_test";
  std::filesystem::create_directories(dir);
  {
    std::ofstream(dir / "ic.csv") << "# units: length=sigma velocity=sigma/tau angular_velocity=rad/tau\n"
                                     "id,x,y,vx,vy,omega,radius\n0,10,10,1e-4,0,0,1\n1,30,10,-1e-4,0,0,1\n";
  }
  const LossCurve c = power_loss(0.0, 1);
  RunData run = make_run(c.t, c.e_t);
  run.resolved = core::parse_case(csv_case, dir / "case.toml");
  Target tg("sigma_prefactor_ratio", {{"a", number(40.0)}});
  EXPECT_THAT(
      [&] { tg.evaluate(run); },
      ThrowsMessage<InputError>(AllOf(HasSubstr("target 1 (sigma_prefactor_ratio)"), HasSubstr("v0"))));
  // With a, v0 and phi0 given it needs nothing from the case.
  Target keyed("sigma_prefactor_ratio", {{"a", number(a_case)}, {"v0", number(v0)}, {"phi0", number(phi0)}});
  EXPECT_NEAR(keyed.evaluate(run).value, 1.0, 1e-9);
  std::filesystem::remove_all(dir);
}

// --- t_jam, energy_after_jam -------------------------------------------------------------------------------

TEST(EnergyMetricTJam, LossThatStopsAtTStarGivesTStar) {
  // With drop = 0.5 (fits' definition): exact curves: ln Sigma is 1.5 ln t up to t*, then flat, so the
  // stencil slope at offset d (in ln t) from t* satisfies s(d) + s(-d) = 1.5 and is linear in d between rows:
  // the half-peak crossing interpolated between the two nodes around t* is t* itself, whether t* lies midway
  // between rows (rows to 1e6) or not (rows to 1.7e6: 0.08 of a row past row 94). With 1 % log-normal noise
  // on Sigma, fits/regime.hpp's bound holds: t* within the stencil's half-width, 0.1 decade; and the stated
  // uncertainty covers it.
  struct Variant {
    double t_end, noise;
  };
  for (const auto [t_end, noise] : {Variant{1.0e6, 0.0}, Variant{1.7e6, 0.0}, Variant{1.0e6, 0.01}}) {
    LossCurve c = loss_then_flat(t_end);
    std::mt19937_64 rng(9);
    std::normal_distribution<double> z(0.0, 1.0);
    for (auto& e : c.e_t)
      e = 1.0 - (1.0 - e) * std::exp(noise * z(rng));
    const RunData run = make_run(c.t, c.e_t);
    Target tg("t_jam", {{"drop", number(0.5)}});
    const MetricValue v = tg.evaluate(run);
    // The default drop, 0.2: the least-squares slope over a stencil of half-width h whose centre is q h past
    // the kink (points uniform in ln t) is 1.5 f(q), f(q) = 1/2 - 3q/4 + q^3/4; f(q) = 0.2 at q = 0.4257
    // (root of q^3 - 3q + 1.2), so t_jam = t* 10^(0.4257 x 0.1 decade), to the rows' discreteness.
    if (noise == 0.0) {
      const MetricValue d = Target("t_jam").evaluate(run);
      EXPECT_NEAR(std::log10(d.value / t_star), 0.04257, 0.005);
    }
    std::printf("[ t_jam ] rows to %g, noise %g: %.3f +- %.1f (t* = %.0f)\n", t_end, noise, v.value,
                v.uncertainty, t_star);
    if (noise == 0.0) {
      EXPECT_NEAR(v.value, t_star, 1e-9 * t_star);
    }
    EXPECT_LT(std::abs(std::log10(v.value / t_star)), 0.1);
    EXPECT_GT(v.uncertainty, 0.0);
    EXPECT_LT(std::abs(v.value - t_star), 2.0 * v.uncertainty);
    // The peak is the largest of ~50 stencil slopes; with noise each scatters by ~0.024 (1 % over ~10 rows
    // spanning 0.2 decade), so the largest sits ~2-3 of those above 1.5.
    EXPECT_NEAR(v.details.at("peak_slope"), 1.5, noise == 0.0 ? 0.05 : 0.1);
    EXPECT_EQ(v.details.at("variants"), 9.0);
  }
}

TEST(EnergyMetricEnergyAfterJam, EnergyLeftIsOneMinusSigmaAtTStar) {
  // 1 - Sigma(t*) = 0.15; linear interpolation across the kink at t* lifts E(t*) above it by up to a row's
  // chord, which the uncertainty (the curve over t_jam +- its uncertainty) covers.
  for (const double t_end : {1.0e6, 1.7e6}) {
    const LossCurve c = loss_then_flat(t_end);
    const RunData run = make_run(c.t, c.e_t);
    Target tg("energy_after_jam");
    const MetricValue v = tg.evaluate(run);
    std::printf("[ energy_after_jam ] rows to %g: %.4f +- %.4f (t_jam %.1f)\n", t_end, v.value, v.uncertainty,
                v.details.at("t_jam"));
    EXPECT_LT(std::abs(v.value - 0.15), v.uncertainty + 1e-12);
    EXPECT_LT(v.uncertainty, 0.05);
  }
  const LossCurve c = loss_then_flat();
  const RunData run = make_run(c.t, c.e_t);
  // With t_jam given past t*, on the flat part: exactly 0.15, and the uncertainty the floor (a flat curve).
  Target given("energy_after_jam", {{"t_jam", number(2.0 * t_star)}});
  const MetricValue g = given.evaluate(run);
  EXPECT_NEAR(g.value, 0.15, 1e-12);
  EXPECT_GT(g.uncertainty, 0.0);
  EXPECT_LT(g.uncertainty, 1e-10);
}

TEST(EnergyMetricEnergyAfterJam, ScatterFloorsTheUncertainty) {
  // 1 % Gaussian scatter on the flat part: with t_jam given, the uncertainty is that scatter.
  LossCurve c = loss_then_flat();
  std::mt19937_64 rng(5);
  std::normal_distribution<double> z(0.0, 0.01 * 0.15);
  for (std::size_t i = 0; i < c.t.size(); ++i) {
    if (c.t[i] > t_star) c.e_t[i] += z(rng);
  }
  const RunData run = make_run(c.t, c.e_t);
  Target given("energy_after_jam", {{"t_jam", number(1.0e5)}});
  const MetricValue g = given.evaluate(run);
  EXPECT_NEAR(g.value, 0.15, 3.0 * 0.0015);
  // 10 second differences estimate the standard deviation 0.0015 to about +-25 %.
  EXPECT_NEAR(g.details.at("scatter"), 0.0015, 0.0008);
  EXPECT_DOUBLE_EQ(g.uncertainty, g.details.at("scatter"));
}

// --- sigma_min: the default window from the front's forming on ------------------------------------------

// Sigma = max(s0, K t^{3/2}), K = Eq. (4)'s, s0 = K (1e4 tau)^{3/2}: two decades flat (the first pairs colliding
// one by one, a slope-0 plateau wider than the power law's one decade after it), then Eq. (4) exactly.
LossCurve flat_then_eq4() {
  LossCurve c;
  c.t = log_grid(100.0, 1.0e5, 100);
  const double k = k_eq4(phi0, v0, a_case);
  const double s0 = k * std::pow(1.0e4, 1.5);
  for (const double t : c.t)
    c.e_t.push_back(1.0 - std::max(s0, k * std::pow(t, 1.5)));
  return c;
}

TEST(EnergyMetricSigmaMin, WindowStartsWhereSigmaReachesIt) {
  const LossCurve c = flat_then_eq4();
  const RunData run = make_run(c.t, c.e_t);
  // Without it the widest plateau of the local slope is the flat start: an exponent near 0.
  const MetricValue flat = Target("sigma_exponent").evaluate(run);
  EXPECT_LT(flat.value, 0.2) << flat.value;
  // sigma_min = 2 s0 (Sigma reaches it at 1e4 x 2^{2/3} = 1.59e4 tau): only the t^{3/2} rows are left.
  const double s0 = k_eq4(phi0, v0, a_case) * std::pow(1.0e4, 1.5);
  Target tg("sigma_exponent", {{"sigma_min", number(2.0 * s0)}});
  const MetricValue v = tg.evaluate(run);
  EXPECT_NEAR(v.value, 1.5, 1e-9);
  EXPECT_GE(v.details.at("window_lo"), 1.0e4 * std::pow(2.0, 2.0 / 3.0) * (1.0 - 1e-12));
  // The prefactor at fixed 3/2 over the same rows is Eq. (4)'s; over the default window it is not.
  Target ratio("sigma_prefactor_ratio", {{"sigma_min", number(2.0 * s0)}});
  EXPECT_NEAR(ratio.evaluate(run).value, 1.0, 1e-9);
  EXPECT_GT(std::abs(Target("sigma_prefactor_ratio").evaluate(run).value - 1.0), 0.5);
  // Out of range, or never reached: errors naming the key.
  Target bad("sigma_exponent", {{"sigma_min", number(1.5)}});
  EXPECT_THAT([&] { bad.evaluate(run); }, ThrowsMessage<InputError>(HasSubstr("sigma_min = 1.5")));
  Target never("sigma_exponent", {{"sigma_min", number(0.9)}});
  EXPECT_THAT([&] { never.evaluate(run); }, ThrowsMessage<InputError>(HasSubstr("reaches sigma_min = 0.9")));
}

// --- min_plateau_decades -----------------------------------------------------------------------------------

// Sigma whose local slope falls steadily, by 1/3 per decade, from 2 at t = 100 to 1 at 1e5 tau: ln Sigma is
// quadratic in ln t, no range is a power law. The widest range within +-0.1 (fits' tolerance) of its median
// spans ~0.2 / (1/3) = 0.6 decades, which the plateau rule returns when no width is asked for.
LossCurve falling_slope_loss() {
  LossCurve c;
  c.t = log_grid(100.0, 1.0e5, 100);
  for (const double t : c.t) {
    const double X = std::log(t / 100.0);
    c.e_t.push_back(1.0 - std::exp(-12.0 + 2.0 * X - X * X / (6.0 * std::log(10.0))));
  }
  return c;
}

TEST(EnergyMetricMinPlateauDecades, AFallingSlopeIsNoPlateauAndScoresError) {
  const LossCurve c = falling_slope_loss();
  const RunData run = make_run(c.t, c.e_t);
  // Without the key (the default, 0): an exponent from the widest range, ~0.6 decades wide.
  const MetricValue v = Target("sigma_exponent").evaluate(run);
  const double decades = std::log10(v.details.at("window_hi") / v.details.at("window_lo"));
  EXPECT_NEAR(decades, 0.6, 0.15);
  // With 1 decade asked for: no exponent, an error that names the window found, why, and the key.
  for (const char* metric : {"sigma_exponent", "sigma_prefactor_ratio"}) {
    Target tg(metric, {{"min_plateau_decades", number(1.0)}});
    EXPECT_THAT(
        [&] { tg.evaluate(run); },
        ThrowsMessage<InputError>(AllOf(
            HasSubstr(fmt::format("target 1 ({})", metric)), HasSubstr("no power-law plateau (too narrow)"),
            HasSubstr("fewer than min_decades = 1"), HasSubstr("min_plateau_decades = 1"))))
        << metric;
    const Score s = compare::evaluate(tg.spec, run);
    EXPECT_EQ(s.status, Status::error) << metric;
    EXPECT_THAT(s.error, HasSubstr("no exponent is reported"));
  }
  // Out of range: an error naming the key.
  Target bad("sigma_exponent", {{"min_plateau_decades", number(-1.0)}});
  EXPECT_THAT([&] { bad.evaluate(run); }, ThrowsMessage<InputError>(HasSubstr("min_plateau_decades = -1")));
}

TEST(EnergyMetricMinPlateauDecades, AnExactPowerLawPassesIt) {
  // Sigma = K t^{3/2} over three decades: a plateau of ~3 decades, the exponent exact.
  const LossCurve c = power_loss(0.0, 1);
  const RunData run = make_run(c.t, c.e_t);
  Target tg("sigma_exponent", {{"min_plateau_decades", number(2.0)}});
  const MetricValue v = tg.evaluate(run);
  EXPECT_NEAR(v.value, 1.5, 1e-9);
  EXPECT_GT(std::log10(v.details.at("window_hi") / v.details.at("window_lo")), 2.0);
  tg.spec.expected_lo = 1.5;
  tg.spec.tolerance = 0.01;
  EXPECT_EQ(compare::evaluate(tg.spec, run).status, Status::pass);
}

// --- sigma_at ----------------------------------------------------------------------------------------------

TEST(EnergyMetricSigmaAt, EqualsTheCurveAtTheTime) {
  const LossCurve c = power_loss(0.0, 1);
  const RunData run = make_run(c.t, c.e_t);
  const double k = k_eq4(phi0, v0, a_case);
  // On a row: exact. Between rows: linear interpolation of K t^{3/2}, off by at most the chord's sag
  // (dt^2 / 8) max Sigma'' = (dt^2 / 8) (3/4) K t^{-1/2} over the interval.
  const double on_row = c.t[60];
  EXPECT_NEAR(Target("sigma_at", {{"time", number(on_row)}}).evaluate(run).value, k * std::pow(on_row, 1.5),
              1e-12);
  const double between = std::sqrt(c.t[70] * c.t[71]);
  const double dt = c.t[71] - c.t[70];
  const double sag = dt * dt / 8.0 * 0.75 * k / std::sqrt(c.t[70]);
  const MetricValue v = Target("sigma_at", {{"time", number(between)}}).evaluate(run);
  EXPECT_NEAR(v.value, k * std::pow(between, 1.5), sag);
  EXPECT_GT(v.value, k * std::pow(between, 1.5));  // a chord of a convex curve lies above it
  EXPECT_GT(v.uncertainty, 0.0);
  EXPECT_DOUBLE_EQ(v.details.at("time"), between);
  // A time outside the data, and a missing time, are errors that name the key.
  Target late("sigma_at", {{"time", number(2.0e5)}});
  EXPECT_THAT([&] { late.evaluate(run); }, ThrowsMessage<InputError>(HasSubstr("time = 200000")));
  Target none("sigma_at");
  EXPECT_THAT([&] { none.evaluate(run); }, ThrowsMessage<InputError>(HasSubstr("time")));
}

// --- late_decay_gamma --------------------------------------------------------------------------------------

TEST(EnergyMetricLateDecay, OffsetPowerLawWithNoiseGivesGamma) {
  // Fast loss to 0.15 at t_j = 1e4, then E = 0.15 ((t - t_j)/1e3)^-1.8 for t - t_j in [1e3, 1e6], 2 % noise.
  const double t_j = 1.0e4, delta = 1.0e3;
  LossCurve c;
  std::mt19937_64 rng(3);
  std::normal_distribution<double> z(0.0, 1.0);
  for (const double t : log_grid(100.0, t_j, 40)) {
    c.t.push_back(t);
    c.e_t.push_back(1.0 - 0.85 * std::pow(t / t_j, 1.5));
  }
  for (const double dt : log_grid(delta, 1.0e3 * delta, 120)) {
    c.t.push_back(t_j + dt);
    c.e_t.push_back(0.15 * std::pow(dt / delta, -1.8) * std::exp(0.02 * z(rng)));
  }
  const RunData run = make_run(c.t, c.e_t);
  Target tg("late_decay_gamma", {{"t_jam", number(t_j)}});
  const MetricValue v = tg.evaluate(run);
  std::printf("[ late_decay_gamma ] %.4f +- %.4f over [%g, %g]\n", v.value, v.uncertainty,
              v.details.at("window_lo"), v.details.at("window_hi"));
  EXPECT_LT(std::abs(v.value - 1.8), 2.0 * v.uncertainty);
  EXPECT_LT(v.uncertainty, 0.05);
  EXPECT_DOUBLE_EQ(v.details.at("t_jam"), t_j);
  // A window of t - t_jam.
  Target windowed("late_decay_gamma", {{"t_jam", number(t_j)}, {"window", range(1.0e4, 1.0e5)}});
  const MetricValue w = windowed.evaluate(run);
  EXPECT_LT(std::abs(w.value - 1.8), 2.0 * w.uncertainty);
  EXPECT_NEAR(w.details.at("n_points"), 40.0, 1.0);  // 120 points over 3 decades
}

// --- rotational_fraction -----------------------------------------------------------------------------------

// f = E_R / E = 0.2 exp(-(ln(t / t_p))^2 / 0.5) on a log grid; E itself decays (it must not matter).
LossCurve rotation_share(double t_p, std::vector<double>* e_r, const std::vector<double>& grid) {
  LossCurve c;
  c.t = grid;
  for (const double t : grid) {
    const double e = 1.0 / (1.0 + t / 1e4);
    const double f = 0.2 * std::exp(-std::pow(std::log(t / t_p), 2) / 0.5);
    c.e_t.push_back((1.0 - f) * e);
    e_r->push_back(f * e);
  }
  return c;
}

TEST(EnergyMetricRotationalFraction, PeakOnARowIsExact) {
  const std::vector<double> grid = log_grid(10.0, 1.0e5, 81);  // 20 per decade: 1e3 is a row
  std::vector<double> e_r;
  const LossCurve c = rotation_share(1.0e3, &e_r, grid);
  const RunData run = make_run(c.t, c.e_t, e_r);
  Target tg("rotational_fraction");
  const MetricValue v = tg.evaluate(run);
  EXPECT_NEAR(v.value, 0.2, 1e-12);
  EXPECT_NEAR(v.details.at("t_peak"), 1.0e3, 1e-9);
  // Sampling: the neighbours (one row = ln(10)/20 away in ln t) are 0.2 exp(-step^2 / 0.5); half the
  // difference is the sampling term (the parabola through the three rows rises less above the row).
  const double step = std::log(10.0) / 20.0;
  EXPECT_NEAR(v.details.at("sampling"), 0.5 * 0.2 * (1.0 - std::exp(-step * step / 0.5)), 1e-6);
  EXPECT_DOUBLE_EQ(v.details.at("sys"), 0.0);  // the peak is well inside the run: no moved edge reaches it
}

TEST(EnergyMetricRotationalFraction, PeakBetweenRowsWithinTheUncertainty) {
  // The peak a quarter and a half of a step between rows (the half: the two rows are equal).
  for (const double offset : {0.25, 0.5}) {
    const double step = 1.0 / 20.0;  // decades
    const double t_p = 1.0e3 * std::pow(10.0, offset * step);
    std::vector<double> e_r;
    const LossCurve c = rotation_share(t_p, &e_r, log_grid(10.0, 1.0e5, 81));
    const RunData run = make_run(c.t, c.e_t, e_r);
    Target tg("rotational_fraction");
    const MetricValue v = tg.evaluate(run);
    EXPECT_LT(v.value, 0.2);
    EXPECT_LT(0.2 - v.value, v.uncertainty) << "offset " << offset;
    EXPECT_LT(v.uncertainty, 0.01);
  }
}

TEST(EnergyMetricRotationalFraction, WindowSelectsTheLocalMaximum) {
  // A window after the peak: the largest share there is at its start, and moving that edge changes it.
  const std::vector<double> grid = log_grid(10.0, 1.0e5, 81);
  std::vector<double> e_r;
  const LossCurve c = rotation_share(1.0e3, &e_r, grid);
  const RunData run = make_run(c.t, c.e_t, e_r);
  Target tg("rotational_fraction", {{"window", range(1.0e4, 1.0e5)}});
  const MetricValue v = tg.evaluate(run);
  const double expected = 0.2 * std::exp(-std::pow(std::log(10.0), 2) / 0.5);
  EXPECT_NEAR(v.value, expected, 1e-12);
  // The 10 % log-width move of the lower edge (0.1 decade, 2 rows) in and out changes the maximum by about
  // |d f/d log10 t| x 0.1 decade at t = 1e4: f ln(10) x 2 ln(10) / 0.5 x 0.1.
  EXPECT_NEAR(v.details.at("sys"), expected * 2.0 * std::log(10.0) * std::log(10.0) / 0.5 * 0.1,
              0.3 * v.details.at("sys"));
  EXPECT_GE(v.uncertainty, v.details.at("sys"));
}

TEST(EnergyMetricRotationalFraction, PivIsRefused) {
  Target tg("rotational_fraction", {}, core::TargetSource::piv);
  EXPECT_THAT([&] { check_target(tg.spec, "energy_test.toml"); },
              ThrowsMessage<InputError>(HasSubstr("this metric reads 'simulation'")));
}

// --- rms_log_energy ----------------------------------------------------------------------------------------

std::filesystem::path write_reference(const std::string& name, const LossCurve& c, double factor) {
  const auto path = std::filesystem::temp_directory_path() / name;
  std::ofstream out(path);
  out << "# E_T/E0 of a reference run\ntime,E_T\n";
  for (std::size_t i = 0; i < c.t.size(); ++i)
    out << fmt::format("{:.17g},{:.17g}\n", c.t[i], factor * c.e_t[i]);
  return path;
}

TEST(EnergyMetricRmsLogEnergy, FactorTwoGivesLnTwoAndIdenticalGivesZero) {
  const LossCurve c = loss_then_flat();
  const RunData run = make_run(c.t, c.e_t);
  const auto half = write_reference("gb_energy_half.csv", c, 0.5);
  Target tg("rms_log_energy", {{"against", text("reference")}, {"reference", text(half.string())}});
  const MetricValue v = tg.evaluate(run);
  EXPECT_NEAR(v.value, std::log(2.0), 1e-12);
  EXPECT_GT(v.uncertainty, 0.0);
  EXPECT_EQ(v.details.at("n_points"), 200.0);

  const auto same = write_reference("gb_energy_same.csv", c, 1.0);
  Target tg_same("rms_log_energy", {{"against", text("reference")}, {"reference", text(same.string())}});
  EXPECT_NEAR(tg_same.evaluate(run).value, 0.0, 1e-12);

  // A smooth reference (Sigma = K t^{3/2} to 0.46) sampled on every other row of the same log grid (rows a
  // factor h = 1.15 apart): linearly interpolated, its error at a midpoint is at most h_t^2 |E''| / 8 =
  // 0.0196 t^2 x 0.75 K t^{-1/2} / 8 = 0.0018 Sigma, so |ln| differences stay below 0.0018 x 0.46 / 0.54
  // = 1.6e-3, and the RMS (half the rows exact) below that.
  const LossCurve smooth = power_loss(0.0, 1);
  const RunData smooth_run = make_run(smooth.t, smooth.e_t);
  LossCurve coarse;
  for (std::size_t i = 0; i < smooth.t.size(); i += 2) {
    coarse.t.push_back(smooth.t[i]);
    coarse.e_t.push_back(smooth.e_t[i]);
  }
  coarse.t.push_back(smooth.t.back());
  coarse.e_t.push_back(smooth.e_t.back());
  const auto sparse = write_reference("gb_energy_sparse.csv", coarse, 1.0);
  Target tg_sparse("rms_log_energy", {{"against", text("reference")}, {"reference", text(sparse.string())}});
  const MetricValue s = tg_sparse.evaluate(smooth_run);
  std::printf("[ rms_log_energy ] interpolated reference: %.3g +- %.2g\n", s.value, s.uncertainty);
  EXPECT_GT(s.value, 0.0);
  EXPECT_LT(s.value, 1.6e-3);
  for (const auto& p : {half, same, sparse})
    std::filesystem::remove(p);
}

TEST(EnergyMetricRmsLogEnergy, SimulationAgainstItsOwnPivIsZeroAndAWindowHalvesIt) {
  // The PIV sees the simulation's energy (same clock, in s), in its own unit; half of it after t = 1e5 tau.
  const LossCurve c = loss_then_flat();
  RunData run = make_run(c.t, c.e_t);
  const double tau_s = run.resolved.units.tau_s();
  PivData piv;
  piv.frame_interval = 1.0 * tau_s;
  for (std::size_t i = 0; i < run.sim->obs.t.size(); ++i) {
    piv.t.push_back(run.sim->obs.t[i] * tau_s);
    piv.energy.push_back(7.0 * run.sim->obs.E_T[i]);
  }
  run.piv = piv;
  Target tg("rms_log_energy", {{"against", text("piv")}});
  EXPECT_NEAR(tg.evaluate(run).value, 0.0, 1e-9);
  Target tg_piv("rms_log_energy", {{"against", text("simulation")}}, core::TargetSource::piv,
                core::Units::System::physical);
  EXPECT_NEAR(tg_piv.evaluate(run).value, 0.0, 1e-9);
  for (std::size_t i = 0; i < piv.t.size(); ++i) {
    if (run.sim->obs.t[i] - sim_impact > 1.0e5) run.piv->energy[i] *= 0.5;
  }
  Target late("rms_log_energy", {{"against", text("piv")}, {"window", range(1.0e5 * 1.0001, 1.0e6)}});
  EXPECT_NEAR(late.evaluate(run).value, std::log(2.0), 1e-9);
  Target self("rms_log_energy", {{"against", text("simulation")}});
  EXPECT_THAT([&] { self.evaluate(run); },
              ThrowsMessage<InputError>(AllOf(HasSubstr("target 1 (rms_log_energy)"), HasSubstr("itself"))));
}

TEST(EnergyMetricRmsLogEnergy, BadReferenceIsAnError) {
  const auto path = std::filesystem::temp_directory_path() / "gb_energy_bad.csv";
  { std::ofstream(path) << "# wrong header\nt,y\n1,0.5\n"; }
  const LossCurve c = loss_then_flat();
  const RunData run = make_run(c.t, c.e_t);
  Target tg("rms_log_energy", {{"against", text("reference")}, {"reference", text(path.string())}});
  EXPECT_THAT([&] { tg.evaluate(run); }, ThrowsMessage<InputError>(AllOf(
                                             HasSubstr("target 1 (rms_log_energy)"), HasSubstr("time,E_T"))));
  Target missing("rms_log_energy", {{"against", text("reference")}});
  EXPECT_THAT(
      [&] { missing.evaluate(run); },
      ThrowsMessage<InputError>(AllOf(HasSubstr("target 1 (rms_log_energy)"), HasSubstr("reference ="))));
  std::filesystem::remove(path);
}

// --- units -------------------------------------------------------------------------------------------------

TEST(EnergyMetricUnits, PhysicalAndReducedAgreeOnDimensionlessValuesAndTimesDifferByTau) {
  const LossCurve c = loss_then_flat();
  const RunData run = make_run(c.t, c.e_t);
  const double tau_s = run.resolved.units.tau_s();
  const auto reduced = core::Units::System::reduced, physical = core::Units::System::physical;
  const auto sim = core::TargetSource::simulation;
  for (const char* metric : {"sigma_exponent", "sigma_prefactor_ratio", "energy_after_jam"}) {
    Target r(metric, {}, sim, reduced), p(metric, {}, sim, physical);
    const MetricValue vr = r.evaluate(run), vp = p.evaluate(run);
    EXPECT_NEAR(vp.value, vr.value, 1e-9 * std::abs(vr.value)) << metric;
    // The curve is exact, so an uncertainty may be round-off of a few 1e-13 that differs between the units;
    // above 1e-9 it is a real error and must agree.
    EXPECT_NEAR(vp.uncertainty, vr.uncertainty, 1e-6 * vr.uncertainty + 1e-9) << metric;
  }
  Target r("t_jam", {}, sim, reduced), p("t_jam", {}, sim, physical);
  const MetricValue tr = r.evaluate(run), tp = p.evaluate(run);
  EXPECT_NEAR(tp.value, tr.value * tau_s, 1e-9 * tp.value);
  EXPECT_NEAR(tp.uncertainty, tr.uncertainty * tau_s, 1e-9 * tp.uncertainty);
  // A window key is in the target's units: the same window in seconds gives the same exponent.
  Target wr("sigma_exponent", {{"window", range(1000.0, 5000.0)}}, sim, reduced);
  Target wp("sigma_exponent", {{"window", range(1000.0 * tau_s, 5000.0 * tau_s)}}, sim, physical);
  EXPECT_NEAR(wp.evaluate(run).value, wr.evaluate(run).value, 1e-9);
}

// --- bad data ----------------------------------------------------------------------------------------------

TEST(EnergyMetricBadData, PivTargetWithoutPivNamesTheTarget) {
  const LossCurve c = power_loss(0.0, 1);
  const RunData run = make_run(c.t, c.e_t);
  for (const char* metric :
       {"sigma_exponent", "sigma_prefactor_ratio", "t_jam", "energy_after_jam", "late_decay_gamma"}) {
    Target tg(metric, {}, core::TargetSource::piv);
    EXPECT_THAT([&] { tg.evaluate(run); },
                ThrowsMessage<InputError>(
                    AllOf(HasSubstr(fmt::format("target 1 ({})", metric)), HasSubstr("no PIV"))));
  }
}

TEST(EnergyMetricBadData, WindowWithFewerThanThreePointsNamesTheTarget) {
  const LossCurve c = power_loss(0.0, 1);
  std::vector<double> e_r(c.t.size(), 0.01);
  const RunData run = make_run(c.t, c.e_t, e_r);
  // [1000, 1100] holds 2 rows of the 100-row grid (33 per decade: ratio 1.072 between rows).
  for (const char* metric : {"sigma_exponent", "sigma_prefactor_ratio", "rotational_fraction"}) {
    Target tg(metric, {{"window", range(1000.0, 1100.0)}});
    EXPECT_THAT([&] { tg.evaluate(run); },
                ThrowsMessage<InputError>(
                    AllOf(HasSubstr(fmt::format("target 1 ({})", metric)), HasSubstr("point(s)"))));
  }
}

TEST(EnergyMetricBadData, RunWithoutContactHasNoImpact) {
  const LossCurve c = power_loss(0.0, 1);
  RunData run = make_run(c.t, c.e_t);
  std::fill(run.sim->obs.contacts.begin(), run.sim->obs.contacts.end(), 0.0);
  Target tg("sigma_exponent");
  EXPECT_THAT(
      [&] { tg.evaluate(run); },
      ThrowsMessage<InputError>(AllOf(HasSubstr("target 1 (sigma_exponent)"), HasSubstr("no impact"))));
}

TEST(EnergyMetricBadData, LossThatNeverEndsHasNoTJam) {
  const LossCurve c = power_loss(0.0, 1);  // Sigma ~ t^{3/2} to the end
  const RunData run = make_run(c.t, c.e_t);
  Target tg("t_jam");
  EXPECT_THAT([&] { tg.evaluate(run); },
              ThrowsMessage<InputError>(AllOf(HasSubstr("target 1 (t_jam)"), HasSubstr("does not end"))));
}

}  // namespace
}  // namespace gb::compare
