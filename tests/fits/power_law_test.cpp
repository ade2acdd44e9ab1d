// SPDX-License-Identifier: MIT
// Tests of fits/power_law.hpp. Expected values are closed forms written here (least-squares normal
// equations, exact synthetic curves) or Monte Carlo over seeded replicates; the targets are from
// issue 4 (calibration of the bootstrap interval: Davison & Hinkley 1997, ch. 5).
#include "fits/power_law.hpp"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <iostream>
#include <numeric>

#include "core/error.hpp"
#include "synthetic.hpp"

namespace gb::fits {
namespace {

using test::close;
using test::logspace;
using ::testing::HasSubstr;
using ::testing::ThrowsMessage;

PowerLawOptions explicit_window(const Series& s) {
  PowerLawOptions o;
  o.window = Window{s.t.front(), s.t.back()};
  return o;
}

TEST(PowerLaw, ExactLogLogRecoversExponentAndPrefactor) {
  const Series s =
      test::series_of(logspace(0.1, 1000.0, 50), [](double t) { return 3.5 * std::pow(t, -1.7); });
  const PowerLawFit f = fit_power_law(s, explicit_window(s));
  EXPECT_TRUE(close(f.exponent.value, -1.7, 0.0, 1e-10)) << f.exponent.value;
  EXPECT_TRUE(close(f.prefactor.value, 3.5, 0.0, 1e-10)) << f.prefactor.value;
  EXPECT_EQ(f.method, "loglog_wls");
  EXPECT_EQ(f.n_points, 50u);
  EXPECT_EQ(f.dof, 48u);
  EXPECT_LT(f.chi2, 1e-20);
  EXPECT_LT(f.exponent.total, 1e-10);  // no scatter, no curvature: every error vanishes
}

TEST(PowerLaw, ExactLinearSpaceFromAPerturbedStart) {
  const Series s = test::series_of(logspace(1.0, 100.0, 40), [](double t) { return 0.8 * std::pow(t, 1.5); });
  PowerLawOptions o = explicit_window(s);
  o.space = Space::linear;
  o.start_exponent = 1.0;
  o.start_prefactor = 3.0;
  const PowerLawFit f = fit_power_law(s, o);
  EXPECT_EQ(f.method, "nls_linear");
  EXPECT_TRUE(close(f.exponent.value, 1.5, 0.0, 1e-10)) << f.exponent.value;
  EXPECT_TRUE(close(f.prefactor.value, 0.8, 0.0, 1e-10)) << f.prefactor.value;
}

TEST(PowerLaw, LogLogMatchesTheWeightedNormalEquations) {
  auto rng = test::make_rng(11);
  Series s = test::lognormal_power_law(logspace(1.0, 100.0, 60), 2.0, -5.0 / 3.0, 0.05, rng.get());
  for (std::size_t i = 0; i < s.t.size(); ++i)
    s.w.push_back(1.0 + gsl_rng_uniform(rng.get()));
  // Log-space weights u = w y^2; slope b = S_xy / S_xx about the weighted means; var(b) = 1 / S_xx, scaled
  // by chi2 / (n - 2) unless the weights are absolute.
  double su = 0, sx = 0, sy = 0;
  std::vector<double> x, Y, u;
  for (std::size_t i = 0; i < s.t.size(); ++i) {
    x.push_back(std::log(s.t[i]));
    Y.push_back(std::log(s.y[i]));
    u.push_back(s.w[i] * s.y[i] * s.y[i]);
    su += u.back();
    sx += u.back() * x.back();
    sy += u.back() * Y.back();
  }
  const double xm = sx / su, ym = sy / su;
  double sxx = 0, sxy = 0;
  for (std::size_t i = 0; i < x.size(); ++i) {
    sxx += u[i] * (x[i] - xm) * (x[i] - xm);
    sxy += u[i] * (x[i] - xm) * (Y[i] - ym);
  }
  const double b = sxy / sxx, a = ym - b * xm;
  double chi2 = 0;
  for (std::size_t i = 0; i < x.size(); ++i)
    chi2 += u[i] * (Y[i] - a - b * x[i]) * (Y[i] - a - b * x[i]);

  PowerLawOptions o = explicit_window(s);
  o.window_shift = 0.0;
  const PowerLawFit scaled = fit_power_law(s, o);
  EXPECT_TRUE(close(scaled.exponent.value, b, 0.0, 1e-12));
  EXPECT_TRUE(close(scaled.prefactor.value, std::exp(a), 0.0, 1e-12));
  EXPECT_TRUE(close(scaled.chi2, chi2, 0.0, 1e-10));
  EXPECT_TRUE(close(scaled.exponent.stat, std::sqrt(chi2 / 58.0 / sxx), 0.0, 1e-10));
  ASSERT_EQ(scaled.residuals.size(), 60u);
  EXPECT_TRUE(close(scaled.residuals[7], Y[7] - a - b * x[7], 1e-14, 1e-10));
  o.absolute_weights = true;
  const PowerLawFit absolute = fit_power_law(s, o);
  EXPECT_TRUE(close(absolute.exponent.stat, std::sqrt(1.0 / sxx), 0.0, 1e-10));
  EXPECT_EQ(absolute.exponent.sys, 0.0);
  EXPECT_EQ(absolute.exponent.total, absolute.exponent.stat);
}

TEST(PowerLaw, LinearSpaceSolutionSatisfiesTheNormalEquations) {
  // At the least-squares minimum the residuals are orthogonal to the model's derivatives:
  // sum r_i f_i = 0 (d/d ln K) and sum r_i f_i ln t_i = 0 (d/d alpha).
  auto rng = test::make_rng(5);
  Series s = test::series_of(logspace(1.0, 50.0, 80), [](double t) { return 10.0 * std::pow(t, -0.7); });
  for (double& y : s.y)
    y += 0.05 * gsl_ran_gaussian(rng.get(), 1.0);
  PowerLawOptions o = explicit_window(s);
  o.space = Space::linear;
  const PowerLawFit f = fit_power_law(s, o);
  double g0 = 0, g1 = 0, scale = 0;
  for (std::size_t i = 0; i < s.t.size(); ++i) {
    const double m = f.prefactor.value * std::pow(s.t[i], f.exponent.value);
    const double r = s.y[i] - m;
    EXPECT_NEAR(f.residuals[i], r, 1e-12);
    g0 += r * m;
    g1 += r * m * std::log(s.t[i]);
    scale += std::abs(r * m * std::log(s.t[i]));
  }
  EXPECT_LT(std::abs(g0), 1e-9 * scale);
  EXPECT_LT(std::abs(g1), 1e-9 * scale);
  EXPECT_NEAR(f.exponent.value, -0.7, 0.02);
}

TEST(PowerLaw, FiveThirdsWithFivePercentNoiseOverTwoDecades) {
  auto rng = test::make_rng(2013);
  const Series s = test::lognormal_power_law(logspace(1.0, 100.0, 100), 2.0, -5.0 / 3.0, 0.05, rng.get());
  PowerLawOptions o = explicit_window(s);
  o.bootstrap.resamples = 1000;
  const PowerLawFit f = fit_power_law(s, o);
  EXPECT_NEAR(f.exponent.value, -5.0 / 3.0, 0.03);
  // 1-sigma statistical error of the slope: 0.05 / sqrt(S_xx) = 0.0038 for these abscissae.
  EXPECT_NEAR(f.exponent_fit_err, 0.0038, 0.001);
  EXPECT_NEAR(f.exponent.stat, f.exponent_fit_err, 0.25 * f.exponent_fit_err);
  EXPECT_EQ(f.bootstrap.resamples, 1000u);
  EXPECT_EQ(f.bootstrap.block_length, 5u);  // round(100^(1/3))
  EXPECT_LT(f.bootstrap.lo, f.exponent.value);
  EXPECT_GT(f.bootstrap.hi, f.exponent.value);
}

TEST(PowerLaw, BootstrapIntervalCoversTheTruthInAtLeast90PercentOf200Replicates) {
  const std::vector<double> t = logspace(1.0, 100.0, 100);
  constexpr int replicates = 200;
  int covered = 0;
  for (int r = 0; r < replicates; ++r) {
    auto rng = test::make_rng(1000 + static_cast<std::uint64_t>(r));
    const Series s = test::lognormal_power_law(t, 2.0, -5.0 / 3.0, 0.05, rng.get());
    PowerLawOptions o = explicit_window(s);
    o.window_shift = 0.0;
    o.bootstrap.resamples = 1000;
    o.bootstrap.seed = static_cast<std::uint64_t>(r) + 1;
    const PowerLawFit f = fit_power_law(s, o);
    covered += (f.bootstrap.lo <= -5.0 / 3.0 && -5.0 / 3.0 <= f.bootstrap.hi) ? 1 : 0;
  }
  const double coverage = static_cast<double>(covered) / replicates;
  std::cout << "[ coverage ] 95% block-bootstrap interval covers alpha = -5/3 in " << covered << "/"
            << replicates << " = " << coverage << "\n";
  RecordProperty("coverage", std::to_string(coverage));
  EXPECT_GE(coverage, 0.90);
  EXPECT_LE(coverage, 0.99);  // and the interval is not uselessly wide
}

TEST(PowerLaw, BlockBootstrapFollowsCorrelatedNoise) {
  // AR(1) noise in ln y (phi = 0.6): the covariance error assumes independent points and is too small by
  // about sqrt((1 + phi) / (1 - phi)) = 2; the moving-block bootstrap should match the Monte Carlo spread of
  // the estimate itself.
  const std::vector<double> t = logspace(1.0, 1000.0, 1000);
  constexpr int replicates = 100;
  const double phi = 0.6, sigma = 0.05;
  std::vector<double> est;
  double mean_boot_se = 0, mean_cov_se = 0;
  for (int r = 0; r < replicates; ++r) {
    auto rng = test::make_rng(500 + static_cast<std::uint64_t>(r));
    Series s;
    s.t = t;
    double e = sigma * gsl_ran_gaussian(rng.get(), 1.0);
    for (double x : t) {
      e = phi * e + sigma * std::sqrt(1 - phi * phi) * gsl_ran_gaussian(rng.get(), 1.0);
      s.y.push_back(std::pow(x, -1.8) * std::exp(e));
    }
    PowerLawOptions o = explicit_window(s);
    o.window_shift = 0.0;
    o.bootstrap.resamples = 200;
    o.bootstrap.seed = static_cast<std::uint64_t>(r) + 1;
    const PowerLawFit f = fit_power_law(s, o);
    est.push_back(f.exponent.value);
    mean_boot_se += f.bootstrap.se / replicates;
    mean_cov_se += f.exponent_fit_err / replicates;
  }
  const double m = std::accumulate(est.begin(), est.end(), 0.0) / replicates;
  double var = 0;
  for (double v : est)
    var += (v - m) * (v - m) / (replicates - 1);
  const double mc_sd = std::sqrt(var);
  EXPECT_NEAR(mean_boot_se / mc_sd, 1.0, 0.25) << "bootstrap " << mean_boot_se << " vs Monte Carlo " << mc_sd;
  EXPECT_LT(mean_cov_se / mc_sd, 0.7) << "covariance " << mean_cov_se << " vs Monte Carlo " << mc_sd;
}

TEST(PowerLaw, WindowSystematicsOfACurvedLine) {
  // ln y = -5/3 X + c X^2 (X = ln t): a line fitted to points evenly spaced in X has slope -5/3 + 2 c
  // mean(X), so moving an edge changes the exponent by 2 c times the shift of mean(X) over the included
  // points.
  const double c = 0.02;
  const std::vector<double> t = logspace(0.1, 1000.0, 401);
  const Series s = test::series_of(
      t, [&](double x) { return std::exp(-5.0 / 3.0 * std::log(x) + c * std::log(x) * std::log(x)); });
  const Window w{t[100], t[303]};
  auto mean_X = [&](double lo, double hi) {
    double sum = 0;
    int n = 0;
    for (double x : t) {
      if (x >= lo && x <= hi) {
        sum += std::log(x);
        ++n;
      }
    }
    return sum / n;
  };
  const double L = std::log(w.hi / w.lo), d = 0.1 * L;
  const double base = mean_X(w.lo, w.hi);
  double expected = 0;
  for (const auto& [lo, hi] : {std::pair{w.lo * std::exp(-d), w.hi}, std::pair{w.lo * std::exp(d), w.hi},
                               std::pair{w.lo, w.hi * std::exp(-d)}, std::pair{w.lo, w.hi * std::exp(d)}}) {
    expected = std::max(expected, 2 * c * std::abs(mean_X(lo, hi) - base));
  }
  PowerLawOptions o;
  o.window = w;
  const PowerLawFit f = fit_power_law(s, o);
  EXPECT_TRUE(close(f.exponent.value, -5.0 / 3.0 + 2 * c * base, 0.0, 1e-10));
  EXPECT_TRUE(close(f.exponent.sys, expected, 0.0, 1e-8)) << f.exponent.sys << " vs " << expected;
  EXPECT_NEAR(expected, 2 * c * 0.1 * L / 2, 0.001);  // about half the edge shift, times 2c
  EXPECT_DOUBLE_EQ(f.exponent.total, std::hypot(f.exponent.stat, f.exponent.sys));
  EXPECT_THAT(f.errors.sentence(), HasSubstr("4 window(s)"));
}

TEST(PowerLaw, AutomaticWindowIsUsedWhenNoneIsGiven) {
  // y = t^-5/3 on [1, 100] only; curved outside (see window_test.cpp).
  const Series s = test::series_of(logspace(0.01, 1e4, 400), [](double t) {
    const double l = std::log(t), X = std::log(t / 100);
    if (t < 1) return std::exp(-l * l);
    if (t <= 100) return std::pow(t, -5.0 / 3.0);
    return std::pow(100.0, -5.0 / 3.0) * std::exp(-4 * X - X * X);
  });
  const PowerLawFit f = fit_power_law(s);
  const Window w = find_power_law_window(s);
  EXPECT_EQ(f.window.lo, w.lo);
  EXPECT_EQ(f.window.hi, w.hi);
  EXPECT_TRUE(close(f.exponent.value, -5.0 / 3.0, 0.0, 1e-10));
}

TEST(OffsetPowerLaw, ExactWithT0Given) {
  const double t0 = 2.5;
  const Series s =
      test::series_of(logspace(3.0, 300.0, 60), [&](double t) { return 4.0 * std::pow(t - t0, -1.8); });
  PowerLawOptions o = explicit_window(s);
  const PowerLawFit f = fit_offset_power_law(s, t0, o);
  EXPECT_TRUE(close(f.exponent.value, 1.8, 0.0, 1e-10)) << f.exponent.value;  // gamma: positive for a decay
  EXPECT_TRUE(close(f.prefactor.value, 4.0, 0.0, 1e-10));
  EXPECT_FALSE(f.t0_fitted);
  EXPECT_EQ(f.t0.value, t0);
  EXPECT_EQ(f.parameters, (std::vector<std::string>{"ln_K", "gamma"}));
}

TEST(OffsetPowerLaw, ExactRecoversGammaAndT0WhenFitted) {
  const double t0 = 2.5;
  const Series s =
      test::series_of(logspace(3.0, 300.0, 60), [&](double t) { return 4.0 * std::pow(t - t0, -1.8); });
  for (Space space : {Space::log, Space::linear}) {
    PowerLawOptions o = explicit_window(s);
    o.space = space;
    const PowerLawFit f = fit_offset_power_law(s, std::nullopt, o);
    EXPECT_TRUE(f.t0_fitted);
    EXPECT_EQ(f.method, space == Space::log ? "nls_log" : "nls_linear");
    EXPECT_TRUE(close(f.exponent.value, 1.8, 0.0, 1e-8)) << f.exponent.value;
    EXPECT_TRUE(close(f.t0.value, t0, 0.0, 1e-8)) << f.t0.value;
    EXPECT_TRUE(close(f.prefactor.value, 4.0, 0.0, 1e-8)) << f.prefactor.value;
    EXPECT_EQ(f.parameters.size(), 3u);
    EXPECT_EQ(f.covariance.size(), 9u);
  }
}

TEST(OffsetPowerLaw, NoisyRecoversGammaAndT0WithinTheirErrors) {
  auto rng = test::make_rng(77);
  const double t0 = 0.4;
  Series s;
  s.t = logspace(0.5, 50.0, 200);
  for (double t : s.t)
    s.y.push_back(0.1 * std::pow(t - t0, -1.8) * std::exp(0.02 * gsl_ran_gaussian(rng.get(), 1.0)));
  PowerLawOptions o = explicit_window(s);
  o.bootstrap.resamples = 200;
  const PowerLawFit f = fit_offset_power_law(s, std::nullopt, o);
  std::printf("gamma %.4f +- %.4f, t0 %.4f +- %.4f\n", f.exponent.value, f.exponent.total, f.t0.value,
              f.t0.total);
  EXPECT_NEAR(f.exponent.value, 1.8, 4 * f.exponent.total);
  EXPECT_NEAR(f.t0.value, t0, 4 * f.t0.total);
  // and absolute bounds, so that an inflated error bar cannot pass the two above: about four times the honest
  // errors (measured 0.0014 and 0.0009; deviations 0.0006 and 0.0002)
  EXPECT_NEAR(f.exponent.value, 1.8, 0.006);
  EXPECT_NEAR(f.t0.value, t0, 0.004);
  EXPECT_LT(f.exponent.total, 0.05);
  EXPECT_LT(f.t0.total, 0.05);
  EXPECT_GT(f.t0.stat, 0.0);
  // The bootstrap error agrees with the covariance error for independent noise.
  EXPECT_NEAR(f.exponent.stat / f.exponent_fit_err, 1.0, 0.3);
}

TEST(PowerLaw, EnsembleBootstrapStandardErrorIsThatOfTheMemberMean) {
  // Members on one grid, unweighted: the pooled log-log slope is the mean of the members' slopes, whose
  // bootstrap standard error is sd_pop(alpha_k) / sqrt(M).
  auto rng = test::make_rng(8);
  const std::vector<double> t = logspace(1.0, 100.0, 50);
  std::vector<Series> members;
  std::vector<double> alphas;
  for (int k = 0; k < 8; ++k) {
    alphas.push_back(-5.0 / 3.0 + 0.1 * gsl_ran_gaussian(rng.get(), 1.0));
    members.push_back(test::series_of(t, [&](double x) { return std::pow(x, alphas.back()); }));
  }
  const double m = std::accumulate(alphas.begin(), alphas.end(), 0.0) / 8;
  double var = 0;
  for (double a : alphas)
    var += (a - m) * (a - m) / 8;
  PowerLawOptions o;
  o.window = Window{1.0, 100.0};
  BootstrapOptions b;
  b.resamples = 4000;
  b.seed = 3;
  const PowerLawFit f = fit_ensemble(
      members, [&](const Series& s) { return fit_power_law(s, o); }, b);
  EXPECT_TRUE(close(f.exponent.value, m, 0.0, 1e-10));
  EXPECT_NEAR(f.exponent.stat / std::sqrt(var / 8), 1.0, 0.05);
  EXPECT_EQ(f.bootstrap.resamples, 4000u);
  EXPECT_THAT(f.errors.sentence(), HasSubstr("ensemble bootstrap over 8 members"));
}

// --- bad input -------------------------------------------------------------------------------------------

Series from_file(std::vector<double> t, std::vector<double> y) {
  Series s;
  s.t = std::move(t);
  s.y = std::move(y);
  s.source = "DATA.csv";
  for (std::size_t i = 0; i < s.t.size(); ++i)
    s.lines.push_back(i + 2);
  return s;
}

TEST(PowerLawInput, TooFewPoints) {
  const Series s = from_file({1, 2, 3, 4}, {1, 0.5, 0.3, 0.25});
  PowerLawOptions o;
  o.window = Window{1, 2};
  EXPECT_THAT([&] { fit_power_law(s, o); },
              ThrowsMessage<InputError>(
                  HasSubstr("DATA.csv: window [1, 2] holds 2 point(s): a 2-parameter fit needs at least 3")));
  EXPECT_THAT([&] { fit_offset_power_law(s, std::nullopt, o); },
              ThrowsMessage<InputError>(HasSubstr("a 3-parameter fit needs at least 4")));
}

TEST(PowerLawInput, NonPositiveValueOnALogAxis) {
  const Series s = from_file({1, 2, 3, 4}, {1, 0.5, -0.3, 0.25});
  EXPECT_THAT([&] { fit_power_law(s, explicit_window(s)); },
              ThrowsMessage<InputError>(HasSubstr("DATA.csv line 4: y = -0.3: a log-log fit needs y > 0")));
  EXPECT_THAT([&] { fit_power_law(s); },
              ThrowsMessage<InputError>(HasSubstr("DATA.csv line 4: y = -0.3: the automatic window")));
}

TEST(PowerLawInput, TimesNotAfterT0) {
  const Series s = from_file({1, 2, 3, 4}, {1, 0.5, 0.3, 0.25});
  EXPECT_THAT([&] { fit_offset_power_law(s, 1.5, explicit_window(s)); },
              ThrowsMessage<InputError>(HasSubstr("DATA.csv line 2: t = 1 is not after t0 = 1.5")));
  PowerLawOptions o = explicit_window(s);
  o.start_t0 = 1.0;
  EXPECT_THAT([&] { fit_offset_power_law(s, std::nullopt, o); },
              ThrowsMessage<InputError>(HasSubstr("start t0 = 1: expected a value below the first t")));
}

TEST(PowerLawInput, NotANumber) {
  const Series s = from_file({1, 2, 3, 4}, {1, std::nan(""), 0.3, 0.25});
  EXPECT_THAT([&] { fit_power_law(s); },
              ThrowsMessage<InputError>(HasSubstr("DATA.csv line 3: y = nan: expected a finite number")));
}

TEST(PowerLawInput, WindowOutsideTheData) {
  const Series s = from_file({1, 2, 3, 4}, {1, 0.5, 0.3, 0.25});
  PowerLawOptions o;
  o.window = Window{2, 10};
  EXPECT_THAT([&] { fit_power_law(s, o); },
              ThrowsMessage<InputError>(HasSubstr(
                  "window [2, 10] extends outside the data (t from 1 to 4): expected 1 <= T1 < T2 <= 4")));
  o.window = Window{3, 2};
  EXPECT_THAT([&] { fit_power_law(s, o); },
              ThrowsMessage<InputError>(HasSubstr("window [3, 2]: expected finite T1 < T2")));
}

TEST(PowerLawInput, RowsAndWeights) {
  EXPECT_THAT(
      [&] {
        fit_power_law(from_file({1, 3, 2, 4}, {1, 0.5, 0.3, 0.25}));
      },
      ThrowsMessage<InputError>(
          HasSubstr("DATA.csv line 4: t = 2 is smaller than the previous t = 3: expected rows sorted by t")));
  Series s = from_file({1, 2, 3, 4}, {1, 0.5, 0.3, 0.25});
  s.w = {1, 1, 0, 1};
  EXPECT_THAT([&] { fit_power_law(s); },
              ThrowsMessage<InputError>(HasSubstr("DATA.csv line 4: w = 0: expected a finite weight > 0")));
  s.w = {1, 1};
  EXPECT_THAT([&] { fit_power_law(s); },
              ThrowsMessage<InputError>(HasSubstr("DATA.csv: 2 weights for 4 values")));
  Series u;
  u.t = {1, 2, 3};
  u.y = {1, 2};
  EXPECT_THAT(
      [&] { fit_power_law(u); },
      ThrowsMessage<InputError>(HasSubstr("series: 3 values of t but 2 of y: expected equal lengths")));
  EXPECT_THAT([&] { fit_power_law(Series{}); },
              ThrowsMessage<InputError>(HasSubstr("series: no data points")));
}

TEST(PowerLawInput, SingleTimeValue) {
  const Series s = from_file({2, 2, 2, 2}, {1, 0.5, 0.3, 0.25});
  PowerLawOptions o;
  o.window = Window{1, 3};
  EXPECT_THAT([&] { fit_power_law(s, o); }, ThrowsMessage<InputError>(HasSubstr("extends outside the data")));
  o.window = Window{2, 2};
  EXPECT_THAT([&] { fit_power_law(s, o); }, ThrowsMessage<InputError>(HasSubstr("expected finite T1 < T2")));
  const Series d = from_file({1, 1, 1, 2, 2}, {1, 0.9, 1.1, 0.3, 0.25});
  o.window = Window{1, 2};
  EXPECT_THAT([&] { fit_offset_power_law(d, std::nullopt, o); },
              ThrowsMessage<InputError>(
                  HasSubstr("holds 2 distinct value(s) of t: a 3-parameter fit needs at least 3")));
}

TEST(PowerLawInput, Options) {
  const Series s = from_file({1, 2, 3, 4, 5}, {1, 0.5, 0.3, 0.25, 0.2});
  PowerLawOptions o = explicit_window(s);
  o.window_shift = 0.7;
  EXPECT_THAT([&] { fit_power_law(s, o); },
              ThrowsMessage<InputError>(HasSubstr("window shift = 0.7: expected a fraction in [0, 0.5)")));
  o = explicit_window(s);
  o.bootstrap.resamples = 10;
  o.bootstrap.level = 1.5;
  EXPECT_THAT(
      [&] { fit_power_law(s, o); },
      ThrowsMessage<InputError>(HasSubstr("bootstrap level = 1.5: expected a confidence level in (0, 1)")));
  o.bootstrap.level = 0.95;
  o.bootstrap.resamples = 1;
  EXPECT_THAT([&] { fit_power_law(s, o); },
              ThrowsMessage<InputError>(
                  HasSubstr("bootstrap resamples = 1: expected 0 (no bootstrap) or at least 2")));
  o.bootstrap.resamples = 0;
  o.space = Space::linear;
  o.start_prefactor = -1.0;
  EXPECT_THAT([&] { fit_power_law(s, o); },
              ThrowsMessage<InputError>(HasSubstr("start prefactor = -1: expected K > 0")));
  EXPECT_THAT([&] { fit_offset_power_law(s, std::nan(""), explicit_window(s)); },
              ThrowsMessage<InputError>(HasSubstr("t0 = nan: expected a finite number")));
  BootstrapOptions b;
  b.resamples = 10;
  const auto fit = [](const Series& m) { return fit_power_law(m); };
  EXPECT_THAT([&] { fit_ensemble(std::span<const Series>(&s, 1), fit, b); },
              ThrowsMessage<InputError>(HasSubstr("ensemble of 1 series: expected at least 2")));
  const std::vector<Series> two{s, s};
  b.resamples = 0;
  EXPECT_THAT([&] { fit_ensemble(two, fit, b); },
              ThrowsMessage<InputError>(HasSubstr("ensemble bootstrap with 0 resamples")));
}

}  // namespace
}  // namespace gb::fits
