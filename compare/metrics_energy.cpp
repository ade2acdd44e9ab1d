// SPDX-License-Identifier: MIT
// The energy metrics: the loss Sigma(t) = 1 - E_T/E0 of the jamming front (regime I) and its prefactor, the
// end of that regime (t_jam) and the energy left then, the slow decay after it (regime II), the rotational
// share of the energy, and the distance between two energy curves. Burton, Lu & Nagel, PRE 88, 062204 (2013),
// Sec. IV D-E: Sigma ~ t^{3/2} (Eq. 4), E_T ~ (t - t_jam)^{-gamma} with gamma = 1.8 +- 0.2 (Fig. 7).
// The curves come from compare/inputs.hpp (time since the impact, target units; energies over E0).
// Definitions, keys and uncertainties: docs/compare.md, "Energy metrics".
#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <cstddef>
#include <cstdint>
#include <filesystem>
#include <fstream>
#include <functional>
#include <limits>
#include <optional>
#include <sstream>
#include <string>
#include <string_view>
#include <utility>
#include <vector>

#include "compare/inputs.hpp"
#include "compare/metric.hpp"
#include "core/error.hpp"
#include "core/strings.hpp"
#include "fits/bootstrap.hpp"
#include "fits/power_law.hpp"
#include "fits/regime.hpp"
#include "fits/series_csv.hpp"
#include "fits/window.hpp"

namespace gb::compare {

namespace {

using core::TargetSource;

constexpr double pi = 3.14159265358979323846;
constexpr double regime_one_exponent = 1.5;  // Eq. (4): Sigma ~ t^{3/2}
constexpr double default_phi_j = 0.907;      // pi / sqrt(12), the paper's phi_J (Sec. IV D)
constexpr std::size_t default_resamples = 200;
constexpr std::uint64_t bootstrap_seed = 1;
constexpr double window_shift = 0.1;     // window systematics: edges moved by 10 % of the width
constexpr double phi0_core_scale = 0.8;  // the measured phi0 counts disks inside the cluster's shape x 0.8
// The floor of an uncertainty that nothing else bounds (an exact synthetic curve): 1e-12, far below any
// tolerance a target states, so that it never decides a score but is never a bare 0.
constexpr double uncertainty_floor = 1e-12;

// t_jam is where the local slope d ln Sigma / d ln t, past its peak, has fallen to `drop` of it (key, default
// 0.2): "when the jamming front has encompassed all of the particles" (paper Sec. IV D), the end of the fast
// loss. (fits' own default, 0.5, marks the middle of the roll-over: for the gradual roll-over of a real
// cluster, e.g. cases/default, it falls where a third of the energy is still moving.) The stencil (key
// `span`, default 0.2 decade) times {0.75, 1, 1.25} and the drop times {0.5, 1, 1.5} give t_jam's systematic
// spread.
constexpr double default_tjam_span = 0.2;
constexpr double default_tjam_drop = 0.2;
constexpr double tjam_span_factors[] = {0.75, 1.0, 1.25};
constexpr double tjam_drop_factors[] = {0.5, 1.0, 1.5};

std::string_view source_word(const MetricArgs& args) {
  return core::to_string(args.source());
}

std::size_t resamples(const MetricArgs& args) {
  const double b = args.number("bootstrap").value_or(static_cast<double>(default_resamples));
  if (!(b >= 0.0 && b <= 1e6 && b == std::floor(b))) {
    throw InputError(fmt::format("{}: bootstrap = {}: expected a whole number of resamples in [0, 1e6]",
                                 args.target().label(), b));
  }
  return static_cast<std::size_t>(b);
}

fits::BootstrapOptions bootstrap_options(const MetricArgs& args) {
  fits::BootstrapOptions b;
  b.resamples = resamples(args);
  b.seed = bootstrap_seed;
  return b;
}

// The plateau rule of a metric's default window: fits' defaults, with the target's min_plateau_decades (0,
// the default: any width is a plateau, as before the key existed).
fits::PlateauOptions plateau_options(const MetricArgs& args) {
  fits::PlateauOptions o;
  o.min_decades = args.number("min_plateau_decades").value_or(0.0);
  if (!(o.min_decades >= 0.0 && o.min_decades <= 10.0)) {
    throw InputError(fmt::format("{}: min_plateau_decades = {}: expected decades of time in [0, 10]",
                                 args.target().label(), o.min_decades));
  }
  return o;
}

// f() with a curve that has no plateau reported under the target's key: the score is `error`, with the
// window the rule found and why it is not a power law.
template <class F>
auto naming_plateau_key(const MetricArgs& args, F&& f) {
  try {
    return f();
  } catch (const fits::NoPlateau& e) {
    if (e.reason() != fits::NoPlateauReason::too_narrow) throw;
    throw fits::NoPlateau(fmt::format("{} (the target's min_plateau_decades = {:g}): no exponent is reported",
                                      e.what(), args.number("min_plateau_decades").value_or(0.0)),
                          e.reason(), e.widest(), e.decades(), e.points(), e.points_considered());
  }
}

// A window written in the target's keys, clipped to the data [t_lo, t_hi]; InputError when nothing is left.
fits::Window clipped(const MetricArgs& args, fits::Window w, double t_lo, double t_hi,
                     std::string_view what) {
  const fits::Window c{std::max(w.lo, t_lo), std::min(w.hi, t_hi)};
  if (!(c.lo < c.hi)) {
    throw InputError(fmt::format("{}: window [{}, {}] lies outside {} (t from {} to {})",
                                 args.target().label(), w.lo, w.hi, what, t_lo, t_hi));
  }
  return c;
}

std::size_t rows_in(const std::vector<double>& t, fits::Window w) {
  return static_cast<std::size_t>(
      std::count_if(t.begin(), t.end(), [&](double x) { return x >= w.lo && x <= w.hi; }));
}

void need_points(const MetricArgs& args, std::size_t n, fits::Window w, std::string_view what) {
  if (n < 3) {
    throw InputError(fmt::format("{}: window [{}, {}] holds {} point(s) of {}: expected at least 3",
                                 args.target().label(), w.lo, w.hi, n, what));
  }
}

// y(x) by linear interpolation in t (t sorted); x must lie in [t.front(), t.back()].
double interpolate(const std::vector<double>& t, const std::vector<double>& y, double x) {
  const auto hi = std::lower_bound(t.begin(), t.end(), x);
  if (hi == t.begin()) return y.front();
  if (hi == t.end()) return y.back();
  const auto j = static_cast<std::size_t>(hi - t.begin());
  if (t[j] == x) return y[j];
  const double f = (x - t[j - 1]) / (t[j] - t[j - 1]);
  return y[j - 1] + f * (y[j] - y[j - 1]);
}

fits::Series energy_series(const EnergyCurve& c, const MetricArgs& args) {
  fits::Series s;
  s.t = c.t;
  s.y = c.E_T;
  s.source = fmt::format("{}: E_T/E0 of the {}", args.target().label(), source_word(args));
  return s;
}

fits::Series loss_series(const EnergyCurve& c, const MetricArgs& args) {
  fits::Series s = sigma_series(c);
  s.source = fmt::format("{}: Sigma(t) of the {}", args.target().label(), source_word(args));
  if (s.t.size() < 3) {
    throw InputError(
        fmt::format("{}: Sigma = 1 - E_T/E0 is > 0 at {} time(s) after the impact: expected at "
                    "least 3 (does the {} lose energy?)",
                    args.target().label(), s.t.size(), source_word(args)));
  }
  return s;
}

// --- sigma_exponent ----------------------------------------------------------------------------------------

// --- t_jam -------------------------------------------------------------------------------------------------

struct TJamFound {
  double t_jam = nan;
  double uncertainty = nan;
  double spread = nan;    // half the max - min over the stencil x drop choices
  double sampling = nan;  // the interval between the rows around t_jam / sqrt(12)
  double peak_slope = nan, t_peak = nan;
  std::size_t variants = 0;
};

TJamFound locate_t_jam(const EnergyCurve& c, const MetricArgs& args) {
  const fits::Series s = energy_series(c, args);
  fits::TJamOptions o;
  o.e0 = 1.0;  // E_T is already over the curve's E0
  o.span_decades = args.number("span").value_or(default_tjam_span);
  o.drop = args.number("drop").value_or(default_tjam_drop);
  if (!(o.drop > 0.0 && o.drop < 1.0 / 1.5)) {
    throw InputError(fmt::format("{}: drop = {}: expected a fraction of the peak slope in (0, 0.667)",
                                 args.target().label(), o.drop));
  }
  const fits::TJam found = fits::find_t_jam(s, o);
  TJamFound r;
  r.t_jam = found.t_jam;
  r.peak_slope = found.peak_slope;
  r.t_peak = found.t_peak;
  double lo = r.t_jam, hi = r.t_jam;
  for (const double factor : tjam_span_factors) {
    for (const double drop_factor : tjam_drop_factors) {
      fits::TJamOptions ov = o;
      ov.span_decades = o.span_decades * factor;
      ov.drop = o.drop * drop_factor;
      try {
        const double t = fits::find_t_jam(s, ov).t_jam;
        lo = std::min(lo, t);
        hi = std::max(hi, t);
        ++r.variants;
      } catch (const InputError&) {
        continue;  // that stencil sees no end of the fast regime: it says nothing about the spread
      }
    }
  }
  r.spread = 0.5 * (hi - lo);
  const auto after = std::upper_bound(c.t.begin(), c.t.end(), r.t_jam);
  const auto j = static_cast<std::size_t>(after - c.t.begin());
  const double dt = (j == 0 || j == c.t.size()) ? 0.0 : c.t[j] - c.t[j - 1];
  r.sampling = dt / std::sqrt(12.0);
  r.uncertainty = std::hypot(r.spread, r.sampling);
  return r;
}

// t_jam from the key `t_jam`, or found (with its uncertainty).
TJamFound t_jam_of(const EnergyCurve& c, const MetricArgs& args) {
  if (const auto given = args.number("t_jam")) {
    if (!(*given > c.t.front() && *given < c.t.back())) {
      throw InputError(fmt::format("{}: t_jam = {}: expected a time inside the data (t from {} to {})",
                                   args.target().label(), *given, c.t.front(), c.t.back()));
    }
    TJamFound r;
    r.t_jam = *given;
    r.uncertainty = r.spread = r.sampling = 0.0;
    return r;
  }
  return locate_t_jam(c, args);
}

// The rows of Sigma(t) from Sigma >= `sigma_min` (key, default 0: every row) on: before a front has formed
// the first pairs of disks collide one by one, Sigma stays flat for rows at a time and its local slope has
// plateaus of 0 that say nothing of the front (the jamming cases set 0.05, the share of a circle's disks behind
// a straight front that has crossed a tenth of its length, where the front metrics' window starts).
fits::Series formed_front(const fits::Series& s, const MetricArgs& args) {
  const double sigma_min = args.number("sigma_min").value_or(0.0);
  if (!(sigma_min >= 0.0 && sigma_min < 1.0)) {
    throw InputError(
        fmt::format("{}: sigma_min = {}: expected a loss in [0, 1)", args.target().label(), sigma_min));
  }
  if (sigma_min == 0.0) return s;
  fits::Series out;
  out.source = s.source;
  for (std::size_t i = 0; i < s.t.size(); ++i) {
    if (s.y[i] < sigma_min && out.t.empty()) continue;
    out.t.push_back(s.t[i]);
    out.y.push_back(s.y[i]);
  }
  if (out.t.size() < 3) {
    throw InputError(fmt::format("{}: Sigma(t) reaches sigma_min = {} at {} row(s): expected at least 3",
                                 args.target().label(), sigma_min, out.t.size()));
  }
  return out;
}

// The rows of Sigma(t) while the front is well inside the clusters, up to t_jam / 2, where the default
// windows of the Sigma metrics are looked for: after t_jam Sigma saturates (a plateau of slope 0), and in the
// roll-over before it the front reaches the clusters' rims, where Eq. (4)'s growth no longer holds. All rows
// when the data show no end of the fast loss (t_jam is then NaN), or when fewer than 10 rows would be left.
// Rows before Sigma first reaches `sigma_min` are left out (formed_front).
fits::Series fast_regime(const EnergyCurve& curve, const fits::Series& all, const MetricArgs& args,
                         double& t_jam) {
  const fits::Series s = formed_front(all, args);
  try {
    t_jam = locate_t_jam(curve, args).t_jam;
  } catch (const InputError&) {
    t_jam = nan;
    return s;
  }
  // Before t_jam / 2 (the front well inside the clusters) when that holds 10 rows; else up to t_jam, where a
  // coarse clock (a film's frame rate: "limited by the time resolution of the video", Sec. IV E) still has a
  // few; never after t_jam, where Sigma is flat and its slope says nothing of the front.
  const auto before = [&s](double t_end) {
    fits::Series fast;
    fast.source = s.source;
    for (std::size_t i = 0; i < s.t.size() && s.t[i] <= t_end; ++i) {
      fast.t.push_back(s.t[i]);
      fast.y.push_back(s.y[i]);
    }
    return fast;
  };
  fits::Series fast = before(0.5 * t_jam);
  if (fast.t.size() >= 10) return fast;
  fast = before(t_jam);
  if (fast.t.size() < 3) {
    throw InputError(fmt::format(
        "{}: Sigma(t) has {} row(s) between the impact and t_jam = {:.4g}: the clock does not resolve the "
        "jamming front (give a window, or observe more often)",
        args.target().label(), fast.t.size(), t_jam));
  }
  return fast;
}

MetricValue sigma_exponent(const RunData& run, const MetricArgs& args) {
  const EnergyCurve curve = energy_curve(run, args.target());
  fits::Series s = loss_series(curve, args);
  fits::PowerLawOptions o;
  double fast_end = nan;
  if (const auto w = args.range("window")) {
    o.window = clipped(args, *w, s.t.front(), s.t.back(), "Sigma(t) > 0");
  } else {
    s = fast_regime(curve, s, args, fast_end);  // the plateau window is then found in it
  }
  o.bootstrap = bootstrap_options(args);
  o.window_shift = window_shift;
  o.plateau = plateau_options(args);
  const fits::PowerLawFit fit = naming_plateau_key(args, [&] { return fits::fit_power_law(s, o); });
  MetricValue v;
  v.value = fit.exponent.value;
  v.uncertainty = fit.exponent.total;
  v.uncertainty_method = "log-log fit of Sigma(t) = K t^alpha; " + fit.errors.sentence();
  v.details = {{"window_lo", fit.window.lo},
               {"window_hi", fit.window.hi},
               {"n_points", static_cast<double>(fit.n_points)},
               {"stat", fit.exponent.stat},
               {"sys", fit.exponent.sys},
               {"prefactor", fit.prefactor.value},
               {"chi2_dof", fit.chi2_dof},
               {"t_jam", fast_end}};
  if (v.uncertainty == 0.0) {
    v.uncertainty = uncertainty_floor;
    v.uncertainty_method +=
        fmt::format("; floor {:g}: the fit is exact (no scatter, no window dependence)", uncertainty_floor);
  }
  return v;
}

// --- sigma_prefactor_ratio ---------------------------------------------------------------------------------

// ln K of Sigma = K t^{3/2} at the fixed exponent: the mean of r_i = ln Sigma_i - 1.5 ln t_i over the window.
std::vector<double> fixed_exponent_residuals(const fits::Series& s, fits::Window w) {
  std::vector<double> r;
  for (std::size_t i = 0; i < s.t.size(); ++i) {
    if (s.t[i] >= w.lo && s.t[i] <= w.hi)
      r.push_back(std::log(s.y[i]) - regime_one_exponent * std::log(s.t[i]));
  }
  return r;
}

double mean(const std::vector<double>& v) {
  double sum = 0.0;
  for (const double x : v)
    sum += x;
  return sum / static_cast<double>(v.size());
}

// Moving-block bootstrap replicates of the mean of a series (Kuensch, Ann. Stat. 17, 1217 (1989)): 200
// resamples, seed 1, blocks of round(n^(1/3)) rows.
std::vector<double> block_bootstrap_means(const std::vector<double>& x) {
  fits::Resampler rs(bootstrap_seed);
  const std::size_t block = fits::automatic_block_length(x.size());
  std::vector<std::size_t> idx;
  std::vector<double> reps(default_resamples);
  for (auto& rep : reps) {
    rs.blocks(x.size(), block, idx);
    double sum = 0.0;
    for (const auto i : idx)
      sum += x[i];
    rep = sum / static_cast<double>(idx.size());
  }
  return reps;
}

// The left cluster's disks in the first frame: those moving right (+v0), or left of the box centre when no
// disk moves.
std::vector<std::size_t> left_cluster(const SimData& sim, const SimFrame& f) {
  std::vector<std::size_t> left;
  for (std::size_t i = 0; i < f.vx.size(); ++i) {
    if (f.vx[i] > 0.0) left.push_back(i);
  }
  if (left.empty()) {
    const double centre =
        sim.box_width > 0.0
            ? 0.5 * sim.box_width
            : 0.5 * (*std::min_element(f.x.begin(), f.x.end()) + *std::max_element(f.x.begin(), f.x.end()));
    for (std::size_t i = 0; i < f.x.size(); ++i) {
      if (f.x[i] < centre) left.push_back(i);
    }
  }
  return left;
}

struct MeasuredPhi0 {
  double phi0 = nan;
  double b = nan;  // the semi-axis across the motion used (measured from the disks for a CSV case)
  std::size_t inside = 0;
};

// The realised area fraction of the left cluster away from its rim: the disks whose centres lie inside the
// cluster's shape scaled by 0.8 about its centroid, phi = sum(pi r_i^2) / (area of that region). For an
// ellipse (a along x, b along y) the region is the ellipse of semi-axes 0.8 a, 0.8 b; a half ellipse's
// centroid lies 4a/(3 pi) from its flat side, and its region is the ellipse about the centroid of semi-axes
// 0.8 x 4a/(3 pi) (towards the flat side) and 0.8 b sqrt(1 - (4/(3 pi))^2) (the half-width there), which
// stays inside the shape. b <= 0 (a case without clusters): b = a sqrt(var y / var x) of the disks, the
// ratio of a uniformly filled ellipse's semi-axes.
MeasuredPhi0 measure_phi0(const MetricArgs& args, const SimData& sim, double a, double b, bool half) {
  const SimFrame& f = sim.frames.front();
  if (f.x.size() != f.y.size() || f.x.empty()) {
    throw InputError(fmt::format("{}: the first frame has {} x and {} y positions: cannot measure phi0",
                                 args.target().label(), f.x.size(), f.y.size()));
  }
  const std::vector<std::size_t> left = left_cluster(sim, f);
  if (left.size() < 3) {
    throw InputError(fmt::format("{}: the first frame's left cluster has {} disk(s): cannot measure phi0",
                                 args.target().label(), left.size()));
  }
  double cx = 0.0, cy = 0.0;
  for (const auto i : left) {
    cx += f.x[i];
    cy += f.y[i];
  }
  cx /= static_cast<double>(left.size());
  cy /= static_cast<double>(left.size());
  MeasuredPhi0 m;
  m.b = b;
  if (!(b > 0.0)) {
    double vx = 0.0, vy = 0.0;
    for (const auto i : left) {
      vx += (f.x[i] - cx) * (f.x[i] - cx);
      vy += (f.y[i] - cy) * (f.y[i] - cy);
    }
    m.b = a * std::sqrt(vy / vx);
  }
  const double centroid_offset = 4.0 / (3.0 * pi);
  const double ra = phi0_core_scale * a * (half ? centroid_offset : 1.0);
  const double rb = phi0_core_scale * m.b * (half ? std::sqrt(1.0 - centroid_offset * centroid_offset) : 1.0);
  double disk_area = 0.0;
  for (const auto i : left) {
    const double dx = (f.x[i] - cx) / ra, dy = (f.y[i] - cy) / rb;
    if (dx * dx + dy * dy <= 1.0) {
      const double r = sim.radius.size() == f.x.size() ? sim.radius[i] : 1.0;
      disk_area += pi * r * r;
      ++m.inside;
    }
  }
  if (m.inside == 0) {
    throw InputError(
        fmt::format("{}: no disk of the first frame's left cluster lies within 0.8 of its semi-axes (a = {}, "
                    "b = {} sigma) "
                    "of its centroid: cannot measure phi0 (give phi0)",
                    args.target().label(), a, m.b));
  }
  m.phi0 = disk_area / (pi * ra * rb);
  return m;
}

MetricValue sigma_prefactor_ratio(const RunData& run, const MetricArgs& args) {
  const std::string label = args.target().label();
  const auto& init = run.resolved.initial;
  const bool has_clusters = init.source == core::InitialSource::clusters;
  const auto a_key = args.number("a"), v0_key = args.number("v0"), phi0_key = args.number("phi0");
  if (!has_clusters && !(a_key && v0_key)) {
    throw InputError(fmt::format(
        "{}: the case has no clusters (initial.source = \"csv\"): give both a (the clusters' semi-axis along "
        "the motion, sigma) and v0 (their speed, sigma/tau)",
        label));
  }
  // The case's semi-axes (sigma): the shape's area is n pi / phi0 (a half ellipse's is half pi a b).
  double a_case = 0.0, b_case = 0.0;
  bool half = false;
  if (has_clusters) {
    const core::ClusterSpec& c = init.clusters;
    half = c.shape == core::ClusterShape::half_disk;
    if (c.n > 0) {
      const double ab = c.n / c.phi0 * (half ? 2.0 : 1.0);
      a_case = std::sqrt(ab * c.aspect);
      b_case = a_case / c.aspect;
    } else {
      a_case = c.semi_axis_x;
      b_case = c.semi_axis_y;
    }
  }
  const double a = a_key.value_or(a_case);
  const double b = has_clusters ? b_case * a / a_case : 0.0;
  const double v0 = v0_key.value_or(has_clusters ? init.clusters.v0 : 0.0);
  const double phi_j = args.number("phi_j").value_or(default_phi_j);
  if (!(a > 0.0) || !(v0 > 0.0)) {
    throw InputError(
        fmt::format("{}: a = {} sigma, v0 = {} sigma/tau: Eq. (4) needs both > 0", label, a, v0));
  }
  double phi0 = nan;
  bool measured = false;
  std::size_t inside = 0;
  if (phi0_key) {
    phi0 = *phi0_key;
  } else if (run.sim && !run.sim->frames.empty()) {
    const MeasuredPhi0 m = measure_phi0(args, *run.sim, a, b, half);
    phi0 = m.phi0;
    inside = m.inside;
    measured = true;
  } else if (has_clusters) {
    phi0 = init.clusters.phi0;
  } else {
    throw InputError(fmt::format(
        "{}: the run has no frames to measure phi0 from and the case no clusters to take it from: give phi0",
        label));
  }
  if (!(phi0 > 0.0 && phi0 < phi_j)) {
    throw InputError(fmt::format("{}: phi0 = {:.4f}{}: Eq. (4) needs 0 < phi0 < phi_J = {}", label, phi0,
                                 measured ? " (measured in the first frame)" : "", phi_j));
  }

  const EnergyCurve curve = energy_curve(run, args.target());
  const fits::Series s = loss_series(curve, args);
  double fast_end = nan;
  const fits::Window w = args.range("window")
                             ? clipped(args, *args.range("window"), s.t.front(), s.t.back(), "Sigma(t) > 0")
                             : naming_plateau_key(args, [&] {
                                 return fits::find_power_law_window(fast_regime(curve, s, args, fast_end),
                                                                    plateau_options(args));
                               });
  const std::vector<double> r = fixed_exponent_residuals(s, w);
  need_points(args, r.size(), w, "Sigma(t)");
  const double ln_k = mean(r);

  // stat: moving-block bootstrap of the residuals' mean (Kuensch 1989).
  const std::vector<double> reps = block_bootstrap_means(r);
  const double stat = fits::summarize(std::move(reps), 0.95).se;
  // sys: the largest change of ln K with one window edge moved by 10 % of the log-width.
  double sys = 0.0;
  std::size_t variants = 0;
  for (const auto& vw : fits::shifted_windows(w, window_shift, 0.0, s.t.front(), s.t.back())) {
    const std::vector<double> rv = fixed_exponent_residuals(s, vw);
    if (rv.size() < 3) continue;
    sys = std::max(sys, std::abs(mean(rv) - ln_k));
    ++variants;
  }
  const double sigma_ln_k = std::hypot(stat, sys);

  // Eq. (4): Sigma = (4 sqrt 2 / (3 pi)) (phi_J / (phi_J - phi0)) (v0 t / a)^{3/2}; v0 / a in 1/(target
  // time).
  const double rate = to_target_time(run, args.target(), 1.0);  // tau in the target's time unit
  const double v0_over_a = v0 / a / rate;
  const double k_eq4 =
      4.0 * std::sqrt(2.0) / (3.0 * pi) * (phi_j / (phi_j - phi0)) * std::pow(v0_over_a, regime_one_exponent);
  const double k_measured = std::exp(ln_k);
  MetricValue v;
  v.value = k_measured / k_eq4;
  v.uncertainty = v.value * sigma_ln_k;
  v.uncertainty_method = fmt::format(
      "ln K = mean of ln Sigma - 1.5 ln t over the window; stat: moving-block bootstrap of those residuals "
      "({} "
      "resamples, block {} rows, seed {}); sys: largest change over {} window(s) with one edge moved by "
      "{:g}% "
      "of the log-width; quadrature sum, times the ratio (K_eq4 taken as exact; phi0 {})",
      default_resamples, fits::automatic_block_length(r.size()), bootstrap_seed, variants,
      100.0 * window_shift, measured ? "measured in the first frame" : (phi0_key ? "given" : "the case's"));
  if (v.uncertainty == 0.0) {
    v.uncertainty = uncertainty_floor;
    v.uncertainty_method +=
        fmt::format("; floor {:g}: Sigma is exactly K t^1.5 (no scatter)", uncertainty_floor);
  }
  v.details = {{"K_measured", k_measured},
               {"K_eq4", k_eq4},
               {"phi0", phi0},
               {"phi0_measured", measured ? 1.0 : 0.0},
               {"phi_j", phi_j},
               {"a", a},
               {"v0", v0},
               {"window_lo", w.lo},
               {"window_hi", w.hi},
               {"n_points", static_cast<double>(r.size())},
               {"ln_K_stat", stat},
               {"ln_K_sys", sys}};
  if (measured) v.details["phi0_disks_counted"] = static_cast<double>(inside);
  return v;
}

MetricValue t_jam(const RunData& run, const MetricArgs& args) {
  const EnergyCurve curve = energy_curve(run, args.target());
  const TJamFound f = locate_t_jam(curve, args);
  MetricValue v;
  v.value = f.t_jam;
  v.uncertainty = f.uncertainty;
  v.uncertainty_method = fmt::format(
      "half the range of t_jam over stencils {{0.75, 1, 1.25}} x {:g} decade x drops {{0.5, 1, 1.5}} x {:g} "
      "({} "
      "of 9 found), in quadrature with the sampling interval / sqrt(12)",
      args.number("span").value_or(default_tjam_span), args.number("drop").value_or(default_tjam_drop),
      f.variants);
  v.details = {{"spread", f.spread},
               {"sampling", f.sampling},
               {"peak_slope", f.peak_slope},
               {"t_peak", f.t_peak},
               {"variants", static_cast<double>(f.variants)}};
  if (!(v.uncertainty > 0.0)) {
    v.uncertainty = uncertainty_floor;
    v.uncertainty_method += fmt::format("; floor {:g}: every choice gives the same t_jam", uncertainty_floor);
  }
  return v;
}

// --- energy_after_jam --------------------------------------------------------------------------------------

// The point-to-point scatter of y around row j: RMS second difference / sqrt(6) over the 5 rows either side
// (for white noise of standard deviation s, y_{k-1} - 2 y_k + y_{k+1} has standard deviation sqrt(6) s; a
// smooth trend cancels to second order).
double scatter_near(const std::vector<double>& y, std::size_t j) {
  const std::size_t lo = j >= 5 ? j - 5 : 0, hi = std::min(y.size() - 1, j + 5);
  double sum = 0.0;
  std::size_t n = 0;
  for (std::size_t k = std::max<std::size_t>(lo, 1); k + 1 <= hi; ++k) {
    const double d = y[k - 1] - 2.0 * y[k] + y[k + 1];
    sum += d * d;
    ++n;
  }
  return n == 0 ? 0.0 : std::sqrt(sum / static_cast<double>(n) / 6.0);
}

MetricValue energy_after_jam(const RunData& run, const MetricArgs& args) {
  const EnergyCurve curve = energy_curve(run, args.target());
  const TJamFound f = t_jam_of(curve, args);
  MetricValue v;
  v.value = interpolate(curve.t, curve.E_T, f.t_jam);
  // Half the range of E_T/E0 over t_jam +- its uncertainty (the curve between, rows included).
  const double t1 = std::max(curve.t.front(), f.t_jam - f.uncertainty);
  const double t2 = std::min(curve.t.back(), f.t_jam + f.uncertainty);
  double lo = std::min(interpolate(curve.t, curve.E_T, t1), interpolate(curve.t, curve.E_T, t2));
  double hi = std::max(interpolate(curve.t, curve.E_T, t1), interpolate(curve.t, curve.E_T, t2));
  for (std::size_t i = 0; i < curve.t.size(); ++i) {
    if (curve.t[i] > t1 && curve.t[i] < t2) {
      lo = std::min(lo, curve.E_T[i]);
      hi = std::max(hi, curve.E_T[i]);
    }
  }
  const double from_t_jam = 0.5 * (hi - lo);
  const auto j =
      static_cast<std::size_t>(std::lower_bound(curve.t.begin(), curve.t.end(), f.t_jam) - curve.t.begin());
  const double scatter = scatter_near(curve.E_T, std::min(j, curve.t.size() - 1));
  v.uncertainty = std::max(from_t_jam, scatter);
  v.uncertainty_method = fmt::format(
      "half the range of E_T/E0 over t_jam +- {:.4g} ({}), floored by the curve's point-to-point scatter "
      "there "
      "(RMS second difference / sqrt 6 over 11 rows)",
      f.uncertainty, args.number("t_jam") ? "t_jam given: no range" : "t_jam's uncertainty");
  if (!(v.uncertainty > 0.0)) {
    v.uncertainty = uncertainty_floor;
    v.uncertainty_method +=
        fmt::format("; floor {:g}: the curve is smooth and t_jam exact (given)", uncertainty_floor);
  }
  v.details = {{"t_jam", f.t_jam},
               {"t_jam_uncertainty", f.uncertainty},
               {"from_t_jam", from_t_jam},
               {"scatter", scatter},
               {"t_jam_given", args.number("t_jam") ? 1.0 : 0.0}};
  return v;
}

// --- sigma_at ----------------------------------------------------------------------------------------------

// Sigma(time) = 1 - E_T(time)/E0, linear between the two observations around `time` (time since the impact,
// target units): the paper's restitution test (Sec. IV D, "virtually independent of the particles' normal and
// tangential restitution") reads Sigma of a rerun at the time its reference reached a given Sigma.
// Uncertainty: the curve's point-to-point scatter there (scatter_near, E_T/E0 and Sigma share it).
MetricValue sigma_at(const RunData& run, const MetricArgs& args) {
  const EnergyCurve curve = energy_curve(run, args.target());
  const double time = *args.number("time");
  if (!(time > 0.0) || curve.t.empty() || time > curve.t.back()) {
    throw InputError(
        fmt::format("{}: time = {}: expected a time after the impact inside the data (t up to {})",
                    args.target().label(), time, curve.t.empty() ? 0.0 : curve.t.back()));
  }
  MetricValue v;
  v.value = 1.0 - interpolate(curve.t, curve.E_T, time);
  const auto j =
      static_cast<std::size_t>(std::lower_bound(curve.t.begin(), curve.t.end(), time) - curve.t.begin());
  const double scatter = scatter_near(curve.E_T, std::min(j, curve.t.size() - 1));
  v.uncertainty = scatter;
  v.uncertainty_method =
      "the curve's point-to-point scatter at `time` (RMS second difference / sqrt 6 over 11 rows); one run: "
      "no "
      "realization spread";
  if (!(v.uncertainty > 0.0)) {
    v.uncertainty = uncertainty_floor;
    v.uncertainty_method += fmt::format("; floor {:g}: the curve is smooth there", uncertainty_floor);
  }
  v.details = {{"time", time}, {"scatter", scatter}, {"E_T", 1.0 - v.value}};
  return v;
}

// --- late_decay_gamma --------------------------------------------------------------------------------------

// Regime II of one run: E_T/E0 after t_jam, and the fit window (time since the impact; nullopt: found by the
// fit). With start = "edges" the window runs from the disks' first arrival at the plate's edges to the end of
// the data (paper Fig. 7: "just before t ~ 1.0 s, the particles hit the boundaries of the plate and begin a
// slow decay"); between t_jam and that time E_T is nearly flat and not the decay.
struct RegimeTwo {
  fits::Series s;
  TJamFound f;
  std::optional<fits::Window> window;
  double t_edge = nan;
  std::size_t dropped = 0;  // rows with E_T = 0 (no log)
};

RegimeTwo regime_two(const RunData& run, const MetricArgs& args) {
  const EnergyCurve curve = energy_curve(run, args.target());
  RegimeTwo r;
  r.f = t_jam_of(curve, args);
  r.s.source = fmt::format("{}: E_T/E0 of the {} after t_jam", args.target().label(), source_word(args));
  for (std::size_t i = 0; i < curve.t.size(); ++i) {
    if (!(curve.t[i] > r.f.t_jam)) continue;
    if (!(curve.E_T[i] > 0.0)) {
      ++r.dropped;  // no energy left to take the log of
      continue;
    }
    r.s.t.push_back(curve.t[i]);
    r.s.y.push_back(curve.E_T[i]);
  }
  if (r.s.t.size() < 3) {
    throw InputError(fmt::format("{}: {} row(s) with E_T > 0 after t_jam = {:.4g}: expected at least 3",
                                 args.target().label(), r.s.t.size(), r.f.t_jam));
  }
  const auto w = args.range("window");
  if (args.text("start") == "edges") {
    if (w) {
      throw InputError(fmt::format(
          "{}: start = \"edges\" sets the window (from the edges to the end of the data): drop `window`",
          args.target().label()));
    }
    const auto t_edge = edge_time(run, args.target(), curve);
    if (!t_edge) {
      throw InputError(fmt::format(
          "{}: the disks never reach the plate's edges in this run (data to t = {:.4g} since the impact): no "
          "regime II to fit",
          args.target().label(), curve.t.back()));
    }
    r.t_edge = *t_edge;
    const double lo = std::max(*t_edge, r.f.t_jam);
    r.window = clipped(args, {lo, r.s.t.back()}, r.s.t.front(), r.s.t.back(), "the data after t_jam");
  } else if (w) {
    r.window = clipped(args, {w->lo + r.f.t_jam, w->hi + r.f.t_jam}, r.s.t.front(), r.s.t.back(),
                       "the data after t_jam");
  }
  return r;
}

MetricValue late_decay_gamma(const RunData& run, const MetricArgs& args) {
  const RegimeTwo r = regime_two(run, args);
  const auto& s = r.s;
  const TJamFound& f = r.f;
  fits::PowerLawOptions o;
  if (r.window) o.window = *r.window;
  o.bootstrap = bootstrap_options(args);
  o.window_shift = window_shift;
  o.plateau = plateau_options(args);
  const fits::PowerLawFit fit =
      naming_plateau_key(args, [&] { return fits::fit_offset_power_law(s, f.t_jam, o); });
  // t_jam's own uncertainty: the largest change of gamma with t0 = t_jam +- it, same window, no bootstrap.
  double from_t_jam = 0.0;
  if (f.uncertainty > 0.0) {
    fits::PowerLawOptions ov;
    ov.window = fit.window;
    ov.window_shift = 0.0;
    for (const double t0 : {f.t_jam - f.uncertainty, f.t_jam + f.uncertainty}) {
      if (!(t0 < fit.window.lo)) continue;  // the window would start before t0
      try {
        from_t_jam = std::max(
            from_t_jam, std::abs(fits::fit_offset_power_law(s, t0, ov).exponent.value - fit.exponent.value));
      } catch (const InputError&) {
        continue;
      }
    }
  }
  MetricValue v;
  v.value = fit.exponent.value;
  v.uncertainty = std::hypot(fit.exponent.total, from_t_jam);
  v.uncertainty_method = "log-log fit of E_T/E0 = K (t - t_jam)^-gamma; " + fit.errors.sentence() +
                         "; with t_jam's uncertainty (largest change of gamma at t_jam +- it) in quadrature";
  if (!(v.uncertainty > 0.0)) {
    v.uncertainty = uncertainty_floor;
    v.uncertainty_method += fmt::format("; floor {:g}: the fit is exact", uncertainty_floor);
  }
  v.details = {{"t_jam", f.t_jam},
               {"t_jam_uncertainty", f.uncertainty},
               {"window_lo", fit.window.lo - f.t_jam},
               {"window_hi", fit.window.hi - f.t_jam},
               {"n_points", static_cast<double>(fit.n_points)},
               {"stat", fit.exponent.stat},
               {"sys", fit.exponent.sys},
               {"from_t_jam", from_t_jam},
               {"prefactor", fit.prefactor.value},  // K of E_T/E0 = K (t - t_jam)^-gamma, for drawing the fit
               {"dropped_zero_energy", static_cast<double>(r.dropped)}};
  if (std::isfinite(r.t_edge)) v.details["t_edge"] = r.t_edge;
  return v;
}

// --- late_decay_gamma_joint
// ---------------------------------------------------------------------------------

// Bins per unit of ln(t - t_jam) in the joint fit: 20 per decade, so that every run weighs by the decades it
// covers and not by how often it was observed (a simulation observed every 0.2 ms has 50 x the rows of a
// 100 frames/s film).
constexpr double joint_bins_per_ln = 20.0 / 2.302585092994046;

// One run's regime II as log-binned points (x = ln(t - t_jam), y = ln E_T/E0), window from regime_two (the
// fit's own window search when it gives none).
struct LogPoints {
  std::vector<double> x, y;
  double t_jam = nan, t_edge = nan, window_lo = nan, window_hi = nan;
};

LogPoints regime_two_points(const RunData& run, const MetricArgs& args) {
  const RegimeTwo r = regime_two(run, args);
  fits::Window w;
  if (r.window) {
    w = *r.window;
  } else {
    fits::PowerLawOptions o;
    o.window_shift = 0.0;
    w = fits::fit_offset_power_law(r.s, r.f.t_jam, o).window;
  }
  LogPoints p;
  p.t_jam = r.f.t_jam;
  p.t_edge = r.t_edge;
  p.window_lo = w.lo;
  p.window_hi = w.hi;
  const double x0 = std::log(w.lo - r.f.t_jam);
  std::vector<double> sx, sy;
  std::vector<int> count;
  for (std::size_t i = 0; i < r.s.t.size(); ++i) {
    if (r.s.t[i] < w.lo || r.s.t[i] > w.hi) continue;
    const double x = std::log(r.s.t[i] - r.f.t_jam);
    const auto bin = static_cast<std::size_t>(std::max(0.0, std::floor((x - x0) * joint_bins_per_ln)));
    if (bin >= count.size()) {
      sx.resize(bin + 1, 0.0);
      sy.resize(bin + 1, 0.0);
      count.resize(bin + 1, 0);
    }
    sx[bin] += x;
    sy[bin] += std::log(r.s.y[i]);
    ++count[bin];
  }
  for (std::size_t b = 0; b < count.size(); ++b) {
    if (count[b] == 0) continue;
    p.x.push_back(sx[b] / count[b]);
    p.y.push_back(sy[b] / count[b]);
  }
  if (p.x.size() < 3) {
    throw InputError(
        fmt::format("{}: regime II of {} spans {} log bin(s) ({} to {} after the impact): "
                    "expected at least 3",
                    args.target().label(), run.dir.string(), p.x.size(), w.lo, w.hi));
  }
  return p;
}

// The common slope of ln E = a_k - gamma x over runs k, each with its own prefactor a_k (least squares with
// one intercept per run): gamma = -sum_k sum_i (x - xbar_k)(y - ybar_k) / sum_k sum_i (x - xbar_k)^2.
double joint_gamma(const std::vector<const LogPoints*>& runs) {
  double sxy = 0.0, sxx = 0.0;
  for (const LogPoints* p : runs) {
    double mx = 0.0, my = 0.0;
    for (std::size_t i = 0; i < p->x.size(); ++i) {
      mx += p->x[i];
      my += p->y[i];
    }
    mx /= static_cast<double>(p->x.size());
    my /= static_cast<double>(p->x.size());
    for (std::size_t i = 0; i < p->x.size(); ++i) {
      sxy += (p->x[i] - mx) * (p->y[i] - my);
      sxx += (p->x[i] - mx) * (p->x[i] - mx);
    }
  }
  return -sxy / sxx;
}

// The run a group's target reads in one member: the member's side (experiment cases; "model" when the target
// names none), or the member itself.
const RunData& member_side(const RunData& member, const MetricArgs& args) {
  if (!member.resolved.is_experiment()) return member;
  const std::string side = args.target().side.empty() ? "model" : args.target().side;
  const RunData* r = member.find_side(side);
  if (r == nullptr) {
    throw InputError(fmt::format("{}: member {} has no side \"{}\" ({})", args.target().label(),
                                 member.resolved.name, side, (member.dir / side).string()));
  }
  return *r;
}

MetricValue late_decay_gamma_joint(const RunData& group, const MetricArgs& args) {
  const std::size_t n = group.members.size();
  if (n < 2) {
    throw InputError(fmt::format("{}: a joint fit needs at least two members' runs, the group has {}",
                                 args.target().label(), n));
  }
  std::vector<LogPoints> nominal;
  std::vector<const RunData*> sides;
  for (const RunData& m : group.members) {
    sides.push_back(&member_side(m, args));
    nominal.push_back(regime_two_points(*sides.back(), args));
  }
  std::vector<const LogPoints*> all;
  for (const auto& p : nominal)
    all.push_back(&p);
  MetricValue v;
  v.value = joint_gamma(all);
  // Across the members: the jackknife (each member left out in turn), the spread that four experiments
  // give.
  std::vector<double> loo;
  for (std::size_t k = 0; k < n; ++k) {
    std::vector<const LogPoints*> rest;
    for (std::size_t j = 0; j < n; ++j)
      if (j != k) rest.push_back(&nominal[j]);
    loo.push_back(joint_gamma(rest));
  }
  double loo_mean = 0.0;
  for (double g : loo)
    loo_mean += g;
  loo_mean /= static_cast<double>(n);
  double jack = 0.0;
  for (double g : loo)
    jack += (g - loo_mean) * (g - loo_mean);
  jack = std::sqrt(jack * static_cast<double>(n - 1) / static_cast<double>(n));
  // The ensemble (simulation sides run from perturbed measured states): the joint fit over the k-th member of
  // every experiment's ensemble, for every k all of them have; its standard deviation with the nominal fit.
  std::vector<double> ensemble{v.value};
  if (args.source() == TargetSource::simulation) {
    std::size_t k_max = std::numeric_limits<std::size_t>::max();
    for (const RunData* s : sides)
      k_max = std::min(k_max, s->ensemble.size());
    for (std::size_t k = 0; k < k_max; ++k) {
      std::vector<LogPoints> draw;
      try {
        for (const RunData* s : sides)
          draw.push_back(regime_two_points(s->ensemble[k], args));
      } catch (const InputError&) {
        continue;  // this member's run has no regime II to fit: the draw is left out
      }
      std::vector<const LogPoints*> ptrs;
      for (const auto& p : draw)
        ptrs.push_back(&p);
      ensemble.push_back(joint_gamma(ptrs));
    }
  }
  const double ens_sd = ensemble.size() > 1 ? sample_sd(ensemble) : 0.0;
  v.uncertainty = std::hypot(jack, ens_sd);
  v.uncertainty_method = fmt::format(
      "one log-log least-squares slope over the {} members' regime II (a prefactor each, 20 log bins per "
      "decade); jackknife over the members ({:.3g})",
      n, jack);
  if (ensemble.size() > 1) {
    v.uncertainty_method += fmt::format(
        " in quadrature with the standard deviation ({:.3g}) of {} joint fits over the members' ensembles "
        "(runs from measured states perturbed within the measurement's errors)",
        ens_sd, ensemble.size());
  }
  if (!(v.uncertainty > 0.0)) {
    v.uncertainty = uncertainty_floor;
    v.uncertainty_method += fmt::format("; floor {:g}: the members agree exactly", uncertainty_floor);
  }
  v.details["members"] = static_cast<double>(n);
  v.details["jackknife"] = jack;
  v.details["ensemble_n"] = static_cast<double>(ensemble.size());
  v.details["ensemble_sd"] = ens_sd;
  if (ensemble.size() > 1) {
    v.details["ensemble_min"] = *std::min_element(ensemble.begin(), ensemble.end());
    v.details["ensemble_max"] = *std::max_element(ensemble.begin(), ensemble.end());
  }
  for (std::size_t k = 0; k < n; ++k) {
    const std::string name = group.members[k].resolved.name;
    v.details["gamma_" + name] = joint_gamma({&nominal[k]});
    v.details["t_jam_" + name] = nominal[k].t_jam;
    if (std::isfinite(nominal[k].t_edge)) v.details["t_edge_" + name] = nominal[k].t_edge;
    v.details["window_lo_" + name] = nominal[k].window_lo;
    v.details["window_hi_" + name] = nominal[k].window_hi;
  }
  return v;
}

// --- rotational_fraction -----------------------------------------------------------------------------------

struct Peak {
  double value = nan;
  std::size_t row = 0;
};

// The largest f over the rows in w; row = f.size() when none.
Peak largest_in(const std::vector<double>& t, const std::vector<double>& f, fits::Window w) {
  Peak p;
  p.row = f.size();
  for (std::size_t i = 0; i < t.size(); ++i) {
    if (t[i] < w.lo || t[i] > w.hi) continue;
    if (p.row == f.size() || f[i] > p.value) p = {f[i], i};
  }
  return p;
}

// How far the vertex of the parabola through (x0, y0), (x1, y1), (x2, y2) (x0 < x1 < x2) lies above y1, when
// the parabola opens downwards and its vertex lies between x0 and x2; else 0.
double parabola_excess(double x0, double y0, double x1, double y1, double x2, double y2) {
  const double d01 = (y1 - y0) / (x1 - x0), d12 = (y2 - y1) / (x2 - x1);
  const double c2 = (d12 - d01) / (x2 - x0);  // y = y1 + c1 (x - x1) + c2 (x - x1)^2
  if (!(c2 < 0.0)) return 0.0;
  const double c1 = d01 + c2 * (x1 - x0);
  const double xv = x1 - c1 / (2.0 * c2);
  if (xv < x0 || xv > x2) return 0.0;
  return -c1 * c1 / (4.0 * c2);
}

MetricValue rotational_fraction(const RunData& run, const MetricArgs& args) {
  const EnergyCurve curve = energy_curve(run, args.target());
  // After the impact (t > 0): f = E_R / (E_T + E_R), or E_R / E0 (relative_to = "initial", Fig. 4(b)'s axes).
  const bool initial = args.text("relative_to") == "initial";
  std::vector<double> t, f;
  for (std::size_t i = 0; i < curve.t.size(); ++i) {
    const double e = initial ? 1.0 : curve.E_T[i] + curve.E_R[i];
    if (curve.t[i] > 0.0 && e > 0.0) {
      t.push_back(curve.t[i]);
      f.push_back(curve.E_R[i] / e);
    }
  }
  if (t.empty()) {
    throw InputError(fmt::format("{}: the simulation has no energy after the impact", args.target().label()));
  }
  const fits::Window w = args.range("window") ? clipped(args, *args.range("window"), t.front(), t.back(),
                                                        "the run after the impact")
                                              : fits::Window{t.front(), t.back()};
  need_points(args, rows_in(t, w), w, "E_R/(E_T + E_R)");
  const Peak p = largest_in(t, f, w);
  // Window systematics: each edge moved in and out by 10 % of the window's width in ln t, clipped to the
  // data. (The rows start after the impact, so ln t is defined; 10 % of the linear width of a window that
  // starts at the impact would move its lower edge past an early peak and measure the window, not the peak.)
  const std::vector<fits::Window> variants =
      w.lo < w.hi ? fits::shifted_windows(w, window_shift, 0.0, t.front(), t.back())
                  : std::vector<fits::Window>{};
  double sys = 0.0;
  for (const auto& vw : variants) {
    const Peak q = largest_in(t, f, vw);
    if (q.row < f.size()) sys = std::max(sys, std::abs(q.value - p.value));
  }
  // Sampling: the true peak may fall between rows. Half the height of the largest row above its larger
  // neighbour; or, when larger, how far the parabola through the row and its two neighbours rises above the
  // row (a peak midway between two equal rows leaves the first term 0).
  double neighbour = -std::numeric_limits<double>::infinity();
  if (p.row > 0) neighbour = std::max(neighbour, f[p.row - 1]);
  if (p.row + 1 < f.size()) neighbour = std::max(neighbour, f[p.row + 1]);
  double sampling = std::isfinite(neighbour) ? 0.5 * (p.value - neighbour) : 0.0;
  if (p.row > 0 && p.row + 1 < f.size()) {
    sampling = std::max(sampling, parabola_excess(t[p.row - 1], f[p.row - 1], t[p.row], f[p.row],
                                                  t[p.row + 1], f[p.row + 1]));
  }
  MetricValue v;
  v.value = p.value;
  v.uncertainty = std::hypot(sys, sampling);
  v.uncertainty_method = fmt::format(
      "window systematics (largest change over {} window(s) with one edge moved by {:g}% of the log-width) "
      "in "
      "quadrature with the sampling (half the peak's height above its larger neighbour, or the rise of the "
      "parabola through the three rows when larger)",
      variants.size(), 100.0 * window_shift);
  if (!(v.uncertainty > 0.0)) {
    v.uncertainty = uncertainty_floor;
    v.uncertainty_method +=
        fmt::format("; floor {:g}: the peak is flat across its neighbours and inside every moved window",
                    uncertainty_floor);
  }
  v.details = {{"t_peak", t[p.row]}, {"window_lo", w.lo},
               {"window_hi", w.hi},  {"n_points", static_cast<double>(rows_in(t, w))},
               {"sys", sys},         {"sampling", sampling}};
  return v;
}

// --- rms_log_energy ----------------------------------------------------------------------------------------

// The reference CSV: '#' comments, header `time,E_T` (time since the impact in the target's units, E_T/E0).
fits::Series read_reference(const MetricArgs& args, const std::string& path) {
  std::ifstream in(path);
  if (!in)
    throw IoError(fmt::format("{}: reference = \"{}\": cannot read the file", args.target().label(), path));
  std::stringstream buffer;
  buffer << in.rdbuf();
  std::string text = buffer.str();
  // Find the header, check it, and hand fits the same text with fits' own header (t,y), so that its row
  // errors keep the file's line numbers.
  std::size_t pos = 0;
  while (pos < text.size()) {
    const std::size_t end = std::min(text.find('\n', pos), text.size());
    const std::string_view line = core::trim(std::string_view(text).substr(pos, end - pos));
    if (!line.empty() && line.front() != '#') {
      const auto fields = core::split_fields(line, ',');
      if (fields.size() != 2 || fields[0] != "time" || fields[1] != "E_T") {
        throw InputError(
            fmt::format("{}: {}: header '{}': expected 'time,E_T'", args.target().label(), path, line));
      }
      text.replace(pos, end - pos, "t,y");
      break;
    }
    pos = end + 1;
  }
  return fits::parse_series_csv(text, fmt::format("{}: {}", args.target().label(), path));
}

MetricValue rms_log_energy(const RunData& run, const MetricArgs& args) {
  const std::string label = args.target().label();
  const std::string against = args.text("against");
  const EnergyCurve curve = energy_curve(run, args.target());
  std::vector<double> ct, cy;  // the comparison curve: time since the impact (target units), E_T/E0
  if (against == "lammps") {
    // The same case run by LAMMPS, which the pipeline put into RUN_DIR/engines/lammps (or the reason why not).
    const RunData other_run = load_run(engine_result_dir(run.dir, against, label, "trajectory.h5"));
    const EnergyCurve other = energy_curve(other_run, args.target());
    ct = other.t;
    cy = other.E_T;
  } else if (against == "reference") {
    const std::string path = args.text("reference");
    if (path.empty()) {
      throw InputError(
          fmt::format("{}: against = \"reference\" needs reference = \"FILE.csv\" (time,E_T)", label));
    }
    if (std::filesystem::is_directory(path)) {
      // Another run folder (e.g. the same case run by another engine or model, or another side of an
      // experiment): its E_T/E0 from the same source (or reference_source), since its own impact.
      const RunData other_run = load_run(path);
      const EnergyCurve other = energy_curve(other_run, reference_target(args));
      ct = other.t;
      cy = other.E_T;
    } else {
      fits::Series ref = read_reference(args, path);
      ct = std::move(ref.t);
      cy = std::move(ref.y);
    }
  } else {
    core::TargetSpec other = args.target();
    other.source = against == "piv" ? TargetSource::piv : TargetSource::simulation;
    if (other.source == args.source()) {
      throw InputError(
          fmt::format("{}: against = \"{}\" compares the {} with itself: expected the other source "
                      "or \"reference\"",
                      label, against, source_word(args)));
    }
    const EnergyCurve c = energy_curve(run, other);
    ct = c.t;
    cy = c.E_T;
  }
  if (ct.size() < 2) {
    throw InputError(
        fmt::format("{}: the {} curve has {} row(s): expected at least 2", label, against, ct.size()));
  }
  // Default window: after the impact, where both curves are defined.
  const fits::Window w =
      args.range("window") ? *args.range("window") : fits::Window{std::max(0.0, ct.front()), ct.back()};
  std::vector<double> d2;
  std::size_t dropped = 0;
  for (std::size_t i = 0; i < curve.t.size(); ++i) {
    const double t = curve.t[i];
    if (t < w.lo || t > w.hi || (!args.range("window") && !(t > 0.0)) || t < ct.front() || t > ct.back())
      continue;
    const double e_cmp = interpolate(ct, cy, t);
    if (!(curve.E_T[i] > 0.0) || !(e_cmp > 0.0)) {
      ++dropped;  // no energy: ln undefined
      continue;
    }
    const double d = std::log(curve.E_T[i]) - std::log(e_cmp);
    d2.push_back(d * d);
  }
  need_points(args, d2.size(), w,
              fmt::format("the {} inside the {} curve's times", source_word(args), against));
  const double value = std::sqrt(mean(d2));
  std::vector<double> reps = block_bootstrap_means(d2);
  for (auto& rep : reps)
    rep = std::sqrt(rep);
  MetricValue v;
  v.value = value;
  v.uncertainty = fits::summarize(std::move(reps), 0.95).se;
  v.uncertainty_method = fmt::format(
      "moving-block bootstrap of the squared log differences ({} resamples, block {} rows, seed {})",
      default_resamples, fits::automatic_block_length(d2.size()), bootstrap_seed);
  if (!(v.uncertainty > 0.0)) {
    v.uncertainty = uncertainty_floor;
    v.uncertainty_method +=
        fmt::format("; floor {:g}: the differences are the same at every time", uncertainty_floor);
  }
  v.details = {{"window_lo", w.lo},
               {"window_hi", w.hi},
               {"n_points", static_cast<double>(d2.size())},
               {"dropped_zero_energy", static_cast<double>(dropped)}};
  return v;
}

// --- the family --------------------------------------------------------------------------------------------

KeySpec window_key(std::string doc) {
  return {"window", KeyKind::range, std::move(doc), {}, false, std::nullopt};
}

KeySpec bootstrap_key() {
  return {
      "bootstrap", KeyKind::number, "moving-block bootstrap resamples of the fit's residuals (0: covariance)",
      {},          false,           static_cast<double>(default_resamples)};
}

KeySpec span_key() {
  return {"span", KeyKind::number, "stencil of the local slope that finds t_jam, decades of t",
          {},     false,           default_tjam_span};
}

KeySpec drop_key() {
  return {"drop", KeyKind::number, "t_jam: where the local slope has fallen to this fraction of its peak",
          {},     false,           default_tjam_drop};
}

KeySpec start_key() {
  return {
      "start",
      KeyKind::text,
      "where regime II's fit starts: plateau (the local log-log slope's plateau after t_jam, or `window`) or "
      "edges (the disks' first arrival at the plate's edges, to the end of the data)",
      {"plateau", "edges"},
      false,
      std::nullopt};
}

KeySpec sigma_min_key() {
  return {"sigma_min",
          KeyKind::number,
          "default window: only from the first row with Sigma >= this on (the front formed; 0: every row)",
          {},
          false,
          0.0};
}

KeySpec min_plateau_decades_key() {
  return {"min_plateau_decades",
          KeyKind::number,
          "default window: the plateau must span at least this many decades of time, else the target scores "
          "error (no plateau) instead of reporting an exponent (0: any width)",
          {},
          false,
          0.0};
}

KeySpec t_jam_key() {
  return {"t_jam", KeyKind::number, "fixes t_jam (time since impact) instead of finding it",
          {},      false,           std::nullopt};
}

}  // namespace

std::vector<MetricInfo> energy_metrics() {
  const std::vector<TargetSource> both = {TargetSource::simulation, TargetSource::piv};
  std::vector<MetricInfo> m;
  m.push_back({"sigma_exponent",
               "alpha of the loss Sigma = 1 - E_T/E0 ~ t^alpha after the impact (Eq. 4: 3/2)",
               both,
               true,
               false,
               false,
               {window_key("fit window, time since impact (default: the plateau of the local log-log slope "
                           "before t_jam)"),
                bootstrap_key(), span_key(), drop_key(), sigma_min_key(), min_plateau_decades_key()},
               naming_target(&sigma_exponent)});
  m.push_back(
      {"sigma_prefactor_ratio",
       "prefactor of Sigma = K t^{3/2} over Eq. (4)'s (4 sqrt2/(3 pi)) (phi_J/(phi_J - phi0)) (v0/a)^{3/2}",
       both,
       true,
       false,
       false,
       {window_key("fit window, time since impact (default: the plateau of the local log-log slope before "
                   "t_jam / 2)"),
        span_key(),
        drop_key(),
        sigma_min_key(),
        min_plateau_decades_key(),
        {"phi_j", KeyKind::number, "the jamming area fraction phi_J of Eq. (4)", {}, false, default_phi_j},
        {"phi0",
         KeyKind::number,
         "the clusters' area fraction (default: measured in the first frame)",
         {},
         false,
         std::nullopt},
        {"a",
         KeyKind::number,
         "the clusters' semi-axis along the motion, sigma (default: the case's)",
         {},
         false,
         std::nullopt},
        {"v0",
         KeyKind::number,
         "the clusters' speed, sigma/tau (default: the case's)",
         {},
         false,
         std::nullopt}},
       naming_target(&sigma_prefactor_ratio)});
  m.push_back({"t_jam",
               "end of the fast loss: where d ln Sigma / d ln t falls to 0.2 of its peak (time since impact)",
               both,
               true,
               false,
               true,
               {span_key(), drop_key()},
               naming_target(&t_jam)});
  m.push_back({"energy_after_jam",
               "E_T/E0 at t_jam",
               both,
               true,
               false,
               false,
               {t_jam_key(), span_key(), drop_key()},
               naming_target(&energy_after_jam)});
  m.push_back({"sigma_at",
               "the loss Sigma = 1 - E_T/E0 at a time since the impact",
               both,
               true,
               false,
               false,
               {{"time", KeyKind::number, "time since the impact (target units)", {}, true, std::nullopt}},
               naming_target(&sigma_at)});
  m.push_back({"late_decay_gamma",
               "gamma of the slow decay E_T/E0 ~ (t - t_jam)^-gamma (Fig. 7: 1.8 +- 0.2)",
               both,
               true,
               false,
               false,
               {window_key("fit window, time since t_jam (default: the plateau of the local log-log slope)"),
                start_key(), bootstrap_key(), t_jam_key(), span_key(), drop_key(), min_plateau_decades_key()},
               naming_target(&late_decay_gamma)});
  {
    MetricInfo joint{
        "late_decay_gamma_joint",
        "gamma of E_T/E0 ~ (t - t_jam)^-gamma fitted over a group's members at once (Fig. 7: 1.8 "
        "+- 0.2, \"taking the experiment and simulation data as a whole\")",
        both,
        false,
        false,
        false,
        {start_key(), t_jam_key(), span_key(), drop_key()},
        naming_target(&late_decay_gamma_joint)};
    joint.reads_group = true;
    m.push_back(std::move(joint));
  }
  m.push_back({"rotational_fraction",
               "the largest share of the energy in rotation, E_R / (E_T + E_R) or E_R / E0",
               {TargetSource::simulation},
               true,
               false,
               false,
               {window_key("time since impact (default: the whole run after the impact)"),
                {"relative_to",
                 KeyKind::text,
                 "current: E_R / (E_T + E_R) at the same time; initial: E_R / E0 (Fig. 4(b))",
                 {"current", "initial"},
                 false,
                 std::nullopt}},
               naming_target(&rotational_fraction)});
  m.push_back(
      {"rms_log_energy",
       "RMS of ln(E_T/E0) of this source minus that of another source or a reference curve",
       both,
       true,
       false,
       false,
       {window_key("time since impact (default: after the impact, where both curves have data)"),
        {"against",
         KeyKind::text,
         "the curve to compare with; lammps: the same case run by LAMMPS (RUN_DIR/engines/lammps)",
         {"piv", "simulation", "reference", "lammps"},
         true,
         std::nullopt},
        {"reference",
         KeyKind::text,
         "with against = \"reference\": a CSV time,E_T (target units, E_T/E0), or another run's folder",
         {},
         false,
         std::nullopt},
        reference_side_key(),
        reference_source_key()},
       naming_target(&rms_log_energy)});
  return m;
}

}  // namespace gb::compare
