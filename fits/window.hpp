// SPDX-License-Identifier: MIT
// Where a curve is a power law: the local log-log slope, the automatic fit window (the widest plateau of that
// slope), and the shifted windows used for the window systematics.
#pragma once

#include <cstddef>
#include <optional>
#include <span>
#include <string>
#include <vector>

#include "core/error.hpp"
#include "fits/series.hpp"

namespace gb::fits {

// The local slope d ln y / d ln x at a node X is the slope of the unweighted least-squares line
// (gsl_fit_linear) through the points with |ln x - X| <= span/2. Nodes are the points themselves, or, when
// there are more than max_nodes points, max_nodes positions evenly spaced in ln x. A node whose stencil holds
// fewer than 3 points, or points of a single x, has slope NaN.
struct LocalSlopes {
  std::vector<double> ln_x;   // node positions
  std::vector<double> slope;  // local slope at each node
};
LocalSlopes local_slopes(std::span<const double> x, std::span<const double> y, double span_decades,
                         std::size_t max_nodes);

// Plateau rule: the automatic window is the widest range of consecutive nodes (width measured in ln x) in
// which every local slope lies within `tolerance` of the median of the local slopes in that range, and which
// holds at least min_points points; ties go to more points, then to the earlier range. The window's edges
// are data points. A curve is a power law over the window only if the window is also at least min_decades
// wide, log10(x_hi / x_lo): a slope that falls steadily (ln y concave in ln x, no power law anywhere) still
// has a widest range within +-tolerance, of width ~ 2 tolerance / |d slope / d log10 x| decades, and
// min_decades is what tells that range from a plateau. 0 (the default) accepts any width.
struct PlateauOptions {
  double span_decades = 0.25;  // stencil width, decades of x (t - t0)
  double tolerance = 0.1;      // allowed |slope - median|, in units of the exponent
  std::size_t max_nodes = 400;
  std::size_t min_points = 5;
  double min_decades = 0.0;  // smallest plateau width, decades of x; 0: any width
};

// Why the plateau rule found no power-law window.
enum class NoPlateauReason {
  too_few_points,  // fewer than min_points (at least 3) points with t > t0
  no_range,        // no range of min_points points keeps its slopes within the tolerance of their median
  too_narrow,      // the widest such range spans fewer than min_decades decades
};
const char* to_string(NoPlateauReason r) noexcept;  // "too_few_points", "no_range", "too_narrow"

// The curve has no power-law plateau under the rule. An InputError (a metric that meets it scores `error`,
// the command exits 2), with what the search found: the widest range that held its slopes (too_narrow; empty
// otherwise), its width in decades and points, and the points considered.
class NoPlateau : public InputError {
 public:
  NoPlateau(const std::string& message, NoPlateauReason reason, std::optional<Window> widest, double decades,
            std::size_t points, std::size_t points_considered)
      : InputError(message),
        reason_(reason),
        widest_(widest),
        decades_(decades),
        points_(points),
        considered_(points_considered) {}
  NoPlateauReason reason() const noexcept { return reason_; }
  const std::optional<Window>& widest() const noexcept { return widest_; }  // in t
  double decades() const noexcept { return decades_; }                      // NaN without a range
  std::size_t points() const noexcept { return points_; }                   // in the widest range
  std::size_t points_considered() const noexcept { return considered_; }    // with t > t0

 private:
  NoPlateauReason reason_;
  std::optional<Window> widest_;
  double decades_;
  std::size_t points_, considered_;
};

// The plateau window of y(t) in log-log coordinates of x = t - t0 (points with t <= t0 are not considered).
// Throws gb::InputError when y <= 0 at a considered point or an option is out of range, and NoPlateau when
// the curve has too few points, no range qualifies, or the widest is narrower than min_decades.
Window find_power_law_window(const Series& s, const PlateauOptions& opts = {}, double t0 = 0.0);

// Window systematics: the four windows obtained by moving one edge of `w` in or out by `fraction` of the
// window's width in ln(t - t0), clipped to [data_lo, data_hi]. Variants equal to `w` after clipping are
// dropped.
std::vector<Window> shifted_windows(Window w, double fraction, double t0, double data_lo, double data_hi);

}  // namespace gb::fits
