// SPDX-License-Identifier: MIT
#include "fits/window.hpp"

#include <algorithm>
#include <cmath>
#include <numbers>
#include <span>
#include <vector>

#include "core/error.hpp"
#include "fits/detail/gsl.hpp"

namespace gb::fits {

namespace {

// Slopes of unweighted lines through windows [a, b) of (lx, ly), each of many points in O(1) from prefix sums
// of the values shifted by their means (the shift keeps the sums' cancellation at ~1e-12 of a 0.1-decade
// stencil's spread): slope = (S_xy - S_x S_y / m) / (S_xx - S_x^2 / m) over the m points. A stencil over 0.2
// decades of a simulation observed 50,000 times holds thousands of points, which a fit per node made
// quadratic.
class LineSlopes {
 public:
  LineSlopes(std::span<const double> lx, std::span<const double> ly)
      : lx_(lx), ly_(ly), sx_(lx.size() + 1), sy_(lx.size() + 1), sxx_(lx.size() + 1), sxy_(lx.size() + 1) {
    double mx = 0.0, my = 0.0;
    for (std::size_t i = 0; i < lx.size(); ++i) {
      mx += lx[i];
      my += ly[i];
    }
    if (!lx.empty()) {
      mx /= static_cast<double>(lx.size());
      my /= static_cast<double>(lx.size());
    }
    for (std::size_t i = 0; i < lx.size(); ++i) {
      const double x = lx[i] - mx, y = ly[i] - my;
      sx_[i + 1] = sx_[i] + x;
      sy_[i + 1] = sy_[i] + y;
      sxx_[i + 1] = sxx_[i] + x * x;
      sxy_[i + 1] = sxy_[i] + x * y;
    }
  }

  // NaN if fewer than 3 points or a single x.
  double operator()(std::size_t a, std::size_t b) const {
    if (b - a < 3 || lx_[b - 1] == lx_[a]) return nan;
    if (b - a <= direct_points) return direct(a, b);
    const double m = static_cast<double>(b - a);
    const double sx = sx_[b] - sx_[a], sy = sy_[b] - sy_[a];
    const double vxx = (sxx_[b] - sxx_[a]) - sx * sx / m;
    const double vxy = (sxy_[b] - sxy_[a]) - sx * sy / m;
    return vxx > 0.0 ? vxy / vxx : nan;
  }

 private:
  // Up to this many points a stencil is fitted directly (two passes about its own means: exact to round-off,
  // as a least-squares routine does it), beyond it from the prefix sums.
  static constexpr std::size_t direct_points = 256;

  double direct(std::size_t a, std::size_t b) const {
    const double m = static_cast<double>(b - a);
    double mx = 0.0, my = 0.0;
    for (std::size_t i = a; i < b; ++i) {
      mx += lx_[i];
      my += ly_[i];
    }
    mx /= m;
    my /= m;
    double vxx = 0.0, vxy = 0.0;
    for (std::size_t i = a; i < b; ++i) {
      vxx += (lx_[i] - mx) * (lx_[i] - mx);
      vxy += (lx_[i] - mx) * (ly_[i] - my);
    }
    return vxx > 0.0 ? vxy / vxx : nan;
  }

  std::span<const double> lx_, ly_;
  std::vector<double> sx_, sy_, sxx_, sxy_;
};

}  // namespace

LocalSlopes local_slopes(std::span<const double> x, std::span<const double> y, double span_decades,
                         std::size_t max_nodes) {
  detail::gsl_errors_as_status();
  GB_ASSERT(x.size() == y.size(), "{} x for {} y", x.size(), y.size());
  if (!(span_decades > 0.0) || !std::isfinite(span_decades)) {
    throw InputError(fmt::format("local-slope span = {} decades: expected a number > 0", span_decades));
  }
  if (max_nodes < 2) throw InputError(fmt::format("max_nodes = {}: expected at least 2", max_nodes));
  const std::size_t n = x.size();
  std::vector<double> lx(n), ly(n);
  for (std::size_t i = 0; i < n; ++i) {
    GB_ASSERT(x[i] > 0.0 && y[i] > 0.0, "log of x = {}, y = {}", x[i], y[i]);
    lx[i] = std::log(x[i]);
    ly[i] = std::log(y[i]);
    GB_ASSERT(i == 0 || lx[i] >= lx[i - 1], "x not sorted at {}", i);
  }
  LocalSlopes out;
  if (n == 0) return out;
  if (n <= max_nodes) {
    out.ln_x = lx;
  } else {
    out.ln_x.resize(max_nodes);
    for (std::size_t k = 0; k < max_nodes; ++k) {
      out.ln_x[k] =
          lx.front() + (lx.back() - lx.front()) * static_cast<double>(k) / static_cast<double>(max_nodes - 1);
    }
  }
  const double half = 0.5 * span_decades * std::numbers::ln10;
  const LineSlopes line_slope(lx, ly);
  out.slope.resize(out.ln_x.size());
  std::size_t a = 0, b = 0;  // stencil [a, b) moves monotonically with the node
  for (std::size_t k = 0; k < out.ln_x.size(); ++k) {
    const double X = out.ln_x[k];
    while (a < n && lx[a] < X - half)
      ++a;
    b = std::max(a, b);
    while (b < n && lx[b] <= X + half)
      ++b;
    out.slope[k] = line_slope(a, b);
  }
  return out;
}

const char* to_string(NoPlateauReason r) noexcept {
  switch (r) {
    case NoPlateauReason::too_few_points:
      return "too_few_points";
    case NoPlateauReason::no_range:
      return "no_range";
    case NoPlateauReason::too_narrow:
      return "too_narrow";
  }
  return "?";
}

Window find_power_law_window(const Series& s, const PlateauOptions& opts, double t0) {
  validate(s);
  if (!(opts.tolerance > 0.0) || !std::isfinite(opts.tolerance)) {
    throw InputError(fmt::format("plateau tolerance = {}: expected a number > 0", opts.tolerance));
  }
  if (!(opts.min_decades >= 0.0) || !std::isfinite(opts.min_decades)) {
    throw InputError(fmt::format("plateau min_decades = {}: expected a number >= 0", opts.min_decades));
  }
  std::vector<double> x, y, t;
  for (std::size_t i = 0; i < s.t.size(); ++i) {
    if (!(s.t[i] > t0)) continue;
    if (!(s.y[i] > 0.0)) {
      throw InputError(fmt::format("{}: y = {}: the automatic window works on log y and needs y > 0",
                                   where(s.source, s.lines, i), s.y[i]));
    }
    x.push_back(s.t[i] - t0);
    y.push_back(s.y[i]);
    t.push_back(s.t[i]);
  }
  const std::size_t min_points = std::max<std::size_t>(opts.min_points, 3);
  const std::string name = s.source.empty() ? std::string("series") : s.source;
  if (x.size() < min_points) {
    throw NoPlateau(
        fmt::format("{}: no power-law plateau (too few points): {} point(s) with t > t0 = {}: the "
                    "automatic window needs at least {}",
                    name, x.size(), t0, min_points),
        NoPlateauReason::too_few_points, std::nullopt, nan, 0, x.size());
  }
  const LocalSlopes ls = local_slopes(x, y, opts.span_decades, opts.max_nodes);
  std::vector<double> lx(x.size());
  for (std::size_t i = 0; i < x.size(); ++i)
    lx[i] = std::log(x[i]);
  // Points within [X_a, X_b]: the first with ln x >= X_a up to the last with ln x <= X_b.
  auto first_at_or_after = [&](double X) {
    return static_cast<std::size_t>(std::lower_bound(lx.begin(), lx.end(), X) - lx.begin());
  };
  auto end_at_or_before = [&](double X) {
    return static_cast<std::size_t>(std::upper_bound(lx.begin(), lx.end(), X) - lx.begin());
  };

  const std::size_t m = ls.ln_x.size();
  double best_width = -1.0;
  std::size_t best_points = 0, best_lo = 0, best_hi = 0;
  std::vector<double> sorted;
  sorted.reserve(m);
  for (std::size_t a = 0; a < m; ++a) {
    if (!std::isfinite(ls.slope[a])) continue;
    sorted.clear();
    for (std::size_t b = a; b < m && std::isfinite(ls.slope[b]); ++b) {
      sorted.insert(std::upper_bound(sorted.begin(), sorted.end(), ls.slope[b]), ls.slope[b]);
      // Once the spread exceeds 2 tol no median can hold all slopes, and extending b only widens it.
      if (sorted.back() - sorted.front() > 2.0 * opts.tolerance) break;
      const std::size_t c = sorted.size();
      const double median = c % 2 == 1 ? sorted[c / 2] : 0.5 * (sorted[c / 2 - 1] + sorted[c / 2]);
      if (sorted.back() - median > opts.tolerance || median - sorted.front() > opts.tolerance) continue;
      const std::size_t lo = first_at_or_after(ls.ln_x[a]);
      const std::size_t hi = end_at_or_before(ls.ln_x[b]);
      if (hi <= lo || hi - lo < min_points) continue;
      const double width = lx[hi - 1] - lx[lo];
      const std::size_t points = hi - lo;
      if (width > best_width || (width == best_width && points > best_points)) {
        best_width = width;
        best_points = points;
        best_lo = lo;
        best_hi = hi - 1;
      }
    }
  }
  if (best_width < 0.0) {
    throw NoPlateau(
        fmt::format("{}: no power-law plateau (no range): the local log-log slope (stencil {} decades) never "
                    "stays within {} of its median over {} or more points; give the window explicitly",
                    name, opts.span_decades, opts.tolerance, min_points),
        NoPlateauReason::no_range, std::nullopt, nan, 0, x.size());
  }
  const double decades = best_width / std::numbers::ln10;
  if (decades < opts.min_decades) {
    throw NoPlateau(
        fmt::format("{}: no power-law plateau (too narrow): the widest range whose local log-log slope "
                    "(stencil {} decades) stays within {} of its median, [{:.6g}, {:.6g}] ({} points), spans "
                    "{:.3g} decade(s) of t - t0, fewer than min_decades = {:g}",
                    name, opts.span_decades, opts.tolerance, t[best_lo], t[best_hi], best_points, decades,
                    opts.min_decades),
        NoPlateauReason::too_narrow, Window{t[best_lo], t[best_hi]}, decades, best_points, x.size());
  }
  return {t[best_lo], t[best_hi]};
}

std::vector<Window> shifted_windows(Window w, double fraction, double t0, double data_lo, double data_hi) {
  std::vector<Window> out;
  if (!(fraction > 0.0)) return out;
  GB_ASSERT(w.lo > t0 && w.hi > w.lo, "window [{}, {}] with t0 = {}", w.lo, w.hi, t0);
  const double l_lo = std::log(w.lo - t0);
  const double l_hi = std::log(w.hi - t0);
  const double d = fraction * (l_hi - l_lo);
  auto at = [&](double l) { return t0 + std::exp(l); };
  const Window candidates[] = {{std::max(at(l_lo - d), data_lo), w.hi},
                               {at(l_lo + d), w.hi},
                               {w.lo, at(l_hi - d)},
                               {w.lo, std::min(at(l_hi + d), data_hi)}};
  for (const Window& c : candidates) {
    if (c.lo < c.hi && (c.lo != w.lo || c.hi != w.hi)) out.push_back(c);
  }
  return out;
}

}  // namespace gb::fits
