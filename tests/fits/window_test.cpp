// SPDX-License-Identifier: MIT
// Tests of fits/window.hpp: the local slope of exact power laws, the plateau rule on curves that are power
// laws only over known ranges, and the shifted windows of the window systematics (closed forms).
#include "fits/window.hpp"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <cmath>
#include <iostream>
#include <numbers>

#include "core/error.hpp"
#include "fits/power_law.hpp"
#include "synthetic.hpp"

namespace gb::fits {
namespace {

using test::logspace;
using ::testing::HasSubstr;
using ::testing::ThrowsMessage;

TEST(LocalSlopes, OfAnExactPowerLawEqualTheExponent) {
  const std::vector<double> x = logspace(1.0, 1e3, 200);
  std::vector<double> y;
  for (double v : x)
    y.push_back(7.0 * std::pow(v, -2.3));
  const LocalSlopes at_points = local_slopes(x, y, 0.25, 400);
  ASSERT_EQ(at_points.ln_x.size(), 200u);
  for (double s : at_points.slope)
    EXPECT_NEAR(s, -2.3, 1e-12);
  const LocalSlopes on_grid = local_slopes(x, y, 0.25, 50);
  ASSERT_EQ(on_grid.ln_x.size(), 50u);
  EXPECT_DOUBLE_EQ(on_grid.ln_x.front(), 0.0);
  EXPECT_NEAR(on_grid.ln_x.back(), std::log(1e3), 1e-12);
  EXPECT_NEAR(on_grid.ln_x[1] - on_grid.ln_x[0], std::log(1e3) / 49, 1e-12);
  for (double s : on_grid.slope)
    EXPECT_NEAR(s, -2.3, 1e-12);
}

TEST(LocalSlopes, OfADenselySampledLawFromTheirPrefixSums) {
  // A simulation observed uniformly in t: 50,000 points over [1e-3, 10], so a 0.2-decade stencil holds up to
  // ~17,000 of them (the prefix-sum path, past 256 points): every slope of t^-1.7 is -1.7.
  std::vector<double> x, y;
  for (int i = 1; i <= 50000; ++i) {
    const double t = 10.0 * i / 50000.0;
    if (t < 1e-3) continue;
    x.push_back(t);
    y.push_back(std::pow(t, -1.7));
  }
  const LocalSlopes s = local_slopes(x, y, 0.2, 300);
  std::size_t checked = 0;
  for (std::size_t k = 0; k < s.slope.size(); ++k) {
    if (!std::isfinite(s.slope[k])) continue;
    EXPECT_NEAR(s.slope[k], -1.7, 1e-9) << "node " << k;
    ++checked;
  }
  EXPECT_GT(checked, 250u);
}

TEST(LocalSlopes, ANodeWithFewerThanThreePointsHasNoSlope) {
  const std::vector<double> x = {1, 1.1, 1.2, 100, 1000};
  const std::vector<double> y = {1, 1, 1, 1, 1};
  const LocalSlopes s = local_slopes(x, y, 0.25, 10);
  EXPECT_NEAR(s.slope[0], 0.0, 1e-14);
  EXPECT_TRUE(std::isnan(s.slope[3]));
  EXPECT_TRUE(std::isnan(s.slope[4]));
}

// A power law t^-5/3 only on [1, 100]: continuous, with kinks at both ends and curved (no constant slope)
// outside: ln y = -(ln t)^2 before, ln y(100) - 4 X - X^2 with X = ln(t / 100) after.
double three_regimes(double t) {
  const double l = std::log(t), X = std::log(t / 100);
  if (t < 1) return std::exp(-l * l);
  if (t <= 100) return std::pow(t, -5.0 / 3.0);
  return std::pow(100.0, -5.0 / 3.0) * std::exp(-4 * X - X * X);
}

TEST(PlateauWindow, FindsTheKnownPowerLawRange) {
  const Series s = test::series_of(logspace(0.01, 1e4, 400), three_regimes);
  const Window w = find_power_law_window(s);
  std::cout << "[ window ] found [" << w.lo << ", " << w.hi << "] for the power-law range [1, 100]\n";
  // Inside the true range, and within 0.15 decade (less than the 0.25-decade stencil) of each edge.
  EXPECT_GE(w.lo, 1.0);
  EXPECT_LE(w.hi, 100.0);
  EXPECT_LT(std::log10(w.lo), 0.15);
  EXPECT_GT(std::log10(w.hi), 2.0 - 0.15);
}

TEST(PlateauWindow, FindsTheRangeThroughOnePercentNoise) {
  auto rng = test::make_rng(4);
  Series s = test::series_of(logspace(0.01, 1e4, 400), three_regimes);
  for (double& y : s.y)
    y *= std::exp(0.01 * gsl_ran_gaussian(rng.get(), 1.0));
  const Window w = find_power_law_window(s);
  EXPECT_NEAR(std::log10(w.lo), 0.0, 0.2);
  EXPECT_NEAR(std::log10(w.hi), 2.0, 0.2);
}

TEST(PlateauWindow, PrefersTheWiderOfTwoPlateausAndHonoursT0) {
  // Slope -1 over one decade [1, 10], -2 over [10, 100], -3 over two decades [100, 1e4].
  auto f = [](double x) {
    if (x <= 10) return std::pow(x, -1.0);
    if (x <= 100) return 0.1 * std::pow(x / 10, -2.0);
    return 1e-3 * std::pow(x / 100, -3.0);
  };
  const Series s = test::series_of(logspace(1.0, 1e4, 400), f);
  const Window w = find_power_law_window(s);
  EXPECT_NEAR(std::log10(w.lo), 2.0, 0.15);
  EXPECT_NEAR(std::log10(w.hi), 4.0, 1e-12);
  // The same curve in x = t - t0.
  const double t0 = 3.0;
  Series shifted;
  for (double x : logspace(1.0, 1e4, 400)) {
    shifted.t.push_back(x + t0);
    shifted.y.push_back(f(x));
  }
  const Window ws = find_power_law_window(shifted, {}, t0);
  EXPECT_NEAR(std::log10(ws.lo - t0), 2.0, 0.15);
  EXPECT_NEAR(std::log10(ws.hi - t0), 4.0, 1e-12);
}

TEST(PlateauWindow, NoPlateau) {
  Series s = test::series_of(logspace(0.1, 10.0, 100), [](double t) { return std::exp(-10 * t); });
  s.source = "DATA.csv";
  PlateauOptions o;
  o.tolerance = 0.01;
  EXPECT_THAT(
      [&] { find_power_law_window(s, o); },
      ThrowsMessage<NoPlateau>(HasSubstr(
          "DATA.csv: no power-law plateau (no range): the local log-log slope (stencil 0.25 decades) "
          "never stays within 0.01 of its median over 5 or more points; give the window explicitly")));
  try {
    find_power_law_window(s, o);
  } catch (const NoPlateau& e) {
    EXPECT_EQ(e.reason(), NoPlateauReason::no_range);
    EXPECT_FALSE(e.widest().has_value());
    EXPECT_EQ(e.points_considered(), 100u);
  }
  Series few = test::series_of({1, 2, 3, 4}, [](double t) { return 1 / t; });
  EXPECT_THAT([&] { find_power_law_window(few); },
              ThrowsMessage<NoPlateau>(HasSubstr("series: no power-law plateau (too few points): 4 point(s) "
                                                 "with t > t0 = 0: the automatic window needs at least 5")));
  // too few points after t0, whatever the criterion: 5 points, 2 of them after t0 = 3
  try {
    find_power_law_window(test::series_of({1, 2, 3, 4, 5}, [](double t) { return 1 / t; }), {}, 3.0);
    ADD_FAILURE() << "2 points after t0 gave a window";
  } catch (const NoPlateau& e) {
    EXPECT_EQ(e.reason(), NoPlateauReason::too_few_points);
    EXPECT_EQ(e.points_considered(), 2u);
    EXPECT_STREQ(to_string(e.reason()), "too_few_points");
  }
  o.tolerance = -1;
  EXPECT_THAT([&] { find_power_law_window(s, o); },
              ThrowsMessage<InputError>(HasSubstr("plateau tolerance = -1: expected a number > 0")));
  o = {};
  o.span_decades = 0;
  EXPECT_THAT([&] { find_power_law_window(s, o); },
              ThrowsMessage<InputError>(HasSubstr("local-slope span = 0 decades: expected a number > 0")));
  o = {};
  o.min_decades = -0.5;
  EXPECT_THAT([&] { find_power_law_window(s, o); },
              ThrowsMessage<InputError>(HasSubstr("plateau min_decades = -0.5: expected a number >= 0")));
}

// ln y = a X + b X^2, X = ln t: the local slope a + 2 b X falls steadily (b < 0), by 2 |b| ln 10 per decade,
// so no range is a power law; the widest range within +-tol of its median spans ~ 2 tol / (2 |b| ln 10)
// decades (0.434 decades for b = -0.1, tol = 0.1), plus up to a stencil of smoothing at its ends.
double falling_slope(double t) {
  const double X = std::log(t);
  return std::exp(1.5 * X - 0.1 * X * X);
}

TEST(PlateauWindow, ASteadilyFallingSlopeHasNoPlateauAtTheMinimumWidth) {
  const Series s = test::series_of(logspace(1.0, 1e4, 400), falling_slope);
  // Without the criterion the rule returns the widest range anyway: about 0.43 decades.
  const Window w = find_power_law_window(s);
  const double found = std::log10(w.hi / w.lo);
  std::cout << "[ window ] falling slope: widest range [" << w.lo << ", " << w.hi << "], " << found
            << " decades\n";
  EXPECT_NEAR(found, 0.2 / (0.2 * std::numbers::ln10), 0.1);
  PlateauOptions o;
  o.min_decades = 1.0;
  try {
    find_power_law_window(s, o);
    ADD_FAILURE() << "a steadily falling slope gave a plateau at min_decades = 1";
  } catch (const NoPlateau& e) {
    EXPECT_EQ(e.reason(), NoPlateauReason::too_narrow);
    ASSERT_TRUE(e.widest().has_value());
    EXPECT_EQ(e.widest()->lo, w.lo);  // the window it found, reported
    EXPECT_EQ(e.widest()->hi, w.hi);
    EXPECT_NEAR(e.decades(), found, 1e-12);
    EXPECT_THAT(e.what(), HasSubstr("no power-law plateau (too narrow)"));
    EXPECT_THAT(e.what(), HasSubstr("fewer than min_decades = 1"));
  }
}

TEST(PlateauWindow, AnExactPowerLawPassesTheMinimumWidth) {
  // y = 2 t^1.5 over four decades: the plateau is the whole range, and the fit over it is exact.
  const Series s = test::series_of(logspace(1.0, 1e4, 200), [](double t) { return 2.0 * std::pow(t, 1.5); });
  PlateauOptions o;
  o.min_decades = 3.0;
  const Window w = find_power_law_window(s, o);
  EXPECT_DOUBLE_EQ(w.lo, 1.0);
  EXPECT_DOUBLE_EQ(w.hi, 1e4);
  PowerLawOptions po;
  po.plateau = o;
  const PowerLawFit f = fit_power_law(s, po);
  EXPECT_NEAR(f.exponent.value, 1.5, 1e-12);
  EXPECT_NEAR(f.prefactor.value, 2.0, 1e-10);
  // the same rule on four points of it: too few, said so by the fit as well
  const Series few = test::series_of({1, 10, 100, 1000}, [](double t) { return 2.0 * std::pow(t, 1.5); });
  EXPECT_THROW(fit_power_law(few, po), NoPlateau);
}

TEST(ShiftedWindows, MoveEachEdgeByAFractionOfTheLogWidth) {
  const auto v = shifted_windows({1.0, 100.0}, 0.1, 0.0, 0.1, 1000.0);
  ASSERT_EQ(v.size(), 4u);
  EXPECT_NEAR(v[0].lo, std::pow(10.0, -0.2), 1e-12);
  EXPECT_NEAR(v[1].lo, std::pow(10.0, 0.2), 1e-12);
  EXPECT_NEAR(v[2].hi, std::pow(10.0, 1.8), 1e-12);
  EXPECT_NEAR(v[3].hi, std::pow(10.0, 2.2), 1e-12);
  EXPECT_EQ(v[0].hi, 100.0);
  EXPECT_EQ(v[2].lo, 1.0);
  // Clipped to the data: moving the lower edge out of data that start at 1 changes nothing, so it is dropped.
  const auto c = shifted_windows({1.0, 100.0}, 0.1, 0.0, 1.0, 120.0);
  ASSERT_EQ(c.size(), 3u);
  EXPECT_NEAR(c[0].lo, std::pow(10.0, 0.2), 1e-12);
  EXPECT_EQ(c[2].hi, 120.0);
  // In t - t0.
  const auto o = shifted_windows({3.0, 102.0}, 0.1, 2.0, 0.0, 1e3);
  EXPECT_NEAR(o[0].lo, 2.0 + std::pow(10.0, -0.2), 1e-12);
  EXPECT_TRUE(shifted_windows({1.0, 100.0}, 0.0, 0.0, 0.1, 1000.0).empty());
}

}  // namespace
}  // namespace gb::fits
