// SPDX-License-Identifier: MIT
// The conservation and collision metrics: momentum and angular momentum drift of a run (a scene's before the
// first wall contact, or each isolated collision of a [pairs] case), the PIV's energy against the
// simulation's of the same run, and the collisions of Burton, Lu & Nagel, PRE 88, 062204 (2013), Sec. IV A:
// E_final/E_initial = 0.1-0.6 over 15 collisions, eps_n <= 0.78 from the most elastic (head-on) ones,
// momentum and angular momentum conserved (Fig. 2). Definitions, keys and uncertainties: docs/compare.md,
// "Conservation and collision metrics".
#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <cstddef>
#include <limits>
#include <optional>
#include <string>
#include <vector>

#include "compare/inputs.hpp"
#include "compare/metric.hpp"
#include "core/error.hpp"

namespace gb::compare {

namespace {

using core::TargetSource;

constexpr double eps_machine = std::numeric_limits<double>::epsilon();  // 2.2e-16
// The paper's measured range of E_final/E_initial over its 15 collisions (Sec. IV A).
constexpr double paper_ratio_lo = 0.1, paper_ratio_hi = 0.6;
// eps_n's integration error at the default step t_c/200: 5e-4 to 1.1e-3 relative (docs/model.md,
// tests/sim/collision_test.cpp); taken as 1e-3 relative.
constexpr double eps_n_integration_error = 1e-3;
// The round-off floor of a ratio that nothing else bounds (an exact synthetic input): far below any
// tolerance, so that it never decides a score but is never a bare 0.
constexpr double ratio_floor = 1e-12;

// Seconds per target time unit: 1 for reduced targets (tau), tau_s for physical ones (s).
double target_time_per_tau(const RunData& run, const MetricArgs& args) {
  return args.units() == core::Units::System::physical ? run.resolved.units.tau_s() : 1.0;
}

const SimData& need_sim(const RunData& run, const MetricArgs& args) {
  if (!run.sim) {
    throw InputError(fmt::format("{}: the run has no simulation (no trajectory.h5 in {})",
                                 args.target().label(), run.dir.string()));
  }
  const SimData& s = *run.sim;
  if (s.obs.t.empty()) {
    throw InputError(fmt::format("{}: the simulation recorded no observables", args.target().label()));
  }
  return s;
}

const std::vector<PairRecord>& need_pairs(const RunData& run, const MetricArgs& args) {
  if (run.pairs.empty()) {
    throw InputError(fmt::format("{}: the run has no collisions (no pairs.csv in {}, or it is empty)",
                                 args.target().label(), run.dir.string()));
  }
  return run.pairs;
}

// Disk mass in units of m (a disk of radius sigma): m_i = r_i^2 (sim::State::from_initial).
double disk_mass(double r) {
  return r * r;
}

// The window of a drift metric, on the simulation's clock (tau): the `window` key (time since the start of
// the run, target units), or the time before the first wall contact.
struct DriftWindow {
  double lo = 0.0, hi = 0.0;          // tau
  int first_wall_frame = -1;          // the first frame at or before which a disk may touch a wall; -1: none
  bool wall_contact_unknown = false;  // walls but no frames: the whole run
};

DriftWindow drift_window(const SimData& s, const RunData& run, const MetricArgs& args) {
  DriftWindow w;
  const double per_tau = target_time_per_tau(run, args);
  if (const auto key = args.range("window")) {
    w.lo = key->lo / per_tau;
    w.hi = key->hi / per_tau;
    return w;
  }
  w.lo = s.obs.t.front();
  w.hi = s.obs.t.back();
  if (!s.walls) return w;
  if (s.frames.empty()) {
    w.wall_contact_unknown = true;
    return w;
  }
  // A disk may reach a wall between two frames unseen (at 100 frames/s a disk 2 mm from the wall touches it
  // and leaves within one interval at 40 cm/s). So the window ends at the last frame after which no disk can
  // have reached a wall before the next one: every disk farther from each wall than twice the frame's largest
  // speed times the interval (twice: a collision may speed a disk up, at most to about the fastest disk's
  // speed with these laws, and the factor 2 covers that).
  for (std::size_t k = 0; k < s.frames.size(); ++k) {
    const SimFrame& f = s.frames[k];
    const double t_next = k + 1 < s.frames.size() ? s.frames[k + 1].t : s.obs.t.back();
    double v_max = 0.0;
    for (std::size_t i = 0; i < f.vx.size(); ++i)
      v_max = std::max(v_max, std::hypot(f.vx[i], f.vy[i]));
    const double reach = 2.0 * v_max * std::max(0.0, t_next - f.t);
    bool touches = false, may_reach = false;
    for (std::size_t i = 0; i < f.x.size() && !touches; ++i) {
      const double r = s.radius.at(i);
      const double gap =
          std::min({f.x[i] - r, s.box_width - f.x[i] - r, f.y[i] - r, s.box_height - f.y[i] - r});
      touches = gap <= 0.0;
      may_reach = may_reach || gap <= reach;
    }
    if (k == 0 && touches) {
      throw InputError(
          fmt::format("{}: a disk touches a wall in the first frame (t = {} tau): no time before a "
                      "wall contact; give window = [lo, hi]",
                      args.target().label(), f.t));
    }
    if (touches) {  // seen touching without having been in reach at the frame before: the speed rose more
      w.first_wall_frame = static_cast<int>(k);
      w.hi = std::min(w.hi, s.frames[k - 1].t);
      return w;
    }
    if (!may_reach) continue;
    w.first_wall_frame = static_cast<int>(k + 1);  // the contact, if any, comes before frame k + 1
    w.hi = std::min(w.hi, f.t);
    if (!(w.hi > w.lo)) {
      throw InputError(
          fmt::format("{}: a disk may reach a wall before the second frame (t = {} tau): no time "
                      "before a wall contact; give window = [lo, hi]",
                      args.target().label(), t_next));
    }
    return w;
  }
  return w;
}

enum class Conserved { momentum, angular_momentum };

// Sum over the disks of |p_i| (momentum) or m_i |r_i - r_cm| |v_i| + I_i |omega_i| with I_i = m_i r_i^2 / 2
// (angular momentum) in frame 0; without frames, Cauchy-Schwarz bounds from the energies at t = 0:
// sum m|v| <= sqrt(2 M E_T) (M = sum m_i), sum I|omega| <= sqrt(2 (sum I_i) E_R), with the lever arm taken
// as half the box diagonal.
double drift_scale(const SimData& s, Conserved q, bool* from_frames) {
  double M = 0.0, I = 0.0;
  for (const double r : s.radius) {
    M += disk_mass(r);
    I += 0.5 * disk_mass(r) * r * r;
  }
  *from_frames = !s.frames.empty();
  if (s.frames.empty()) {
    const double p = std::sqrt(2.0 * M * s.obs.E_T.front());
    if (q == Conserved::momentum) return p;
    const double e_r = s.obs.E_R.empty() ? 0.0 : s.obs.E_R.front();
    return p * 0.5 * std::hypot(s.box_width, s.box_height) + std::sqrt(2.0 * I * e_r);
  }
  const SimFrame& f = s.frames.front();
  double cx = 0.0, cy = 0.0;
  for (std::size_t i = 0; i < f.x.size(); ++i) {
    cx += disk_mass(s.radius.at(i)) * f.x[i];
    cy += disk_mass(s.radius.at(i)) * f.y[i];
  }
  cx /= M;
  cy /= M;
  double sum = 0.0;
  for (std::size_t i = 0; i < f.x.size(); ++i) {
    const double r = s.radius.at(i), m = disk_mass(r), speed = std::hypot(f.vx[i], f.vy[i]);
    if (q == Conserved::momentum) {
      sum += m * speed;
    } else {
      sum += m * std::hypot(f.x[i] - cx, f.y[i] - cy) * speed + 0.5 * m * r * r * std::abs(f.omega[i]);
    }
  }
  return sum;
}

MetricValue scene_drift(const RunData& run, const MetricArgs& args, Conserved q) {
  const SimData& s = need_sim(run, args);
  const SimSeries& o = s.obs;
  const std::vector<double>& a = q == Conserved::momentum ? o.momentum_x : o.angular_momentum;
  if (a.size() != o.t.size() || (q == Conserved::momentum && o.momentum_y.size() != o.t.size())) {
    throw InputError(
        fmt::format("{}: the simulation has no {} observable for its {} times", args.target().label(),
                    q == Conserved::momentum ? "momentum_x/momentum_y" : "angular_momentum", o.t.size()));
  }
  const DriftWindow w = drift_window(s, run, args);
  bool from_frames = false;
  const double scale = drift_scale(s, q, &from_frames);
  if (!(scale > 0.0) || !std::isfinite(scale)) {
    throw InputError(fmt::format(
        "{}: the disks' {} scale at t = 0 is {}: every disk at rest, nothing to drift "
        "relative to",
        args.target().label(), q == Conserved::momentum ? "momentum" : "angular momentum", scale));
  }
  double worst = 0.0, t_worst = o.t.front();
  std::size_t rows = 0;
  for (std::size_t i = 0; i < o.t.size(); ++i) {
    if (o.t[i] < w.lo || o.t[i] > w.hi) continue;
    ++rows;
    const double d = q == Conserved::momentum
                         ? std::hypot(o.momentum_x[i] - o.momentum_x[0], o.momentum_y[i] - o.momentum_y[0])
                         : std::abs(a[i] - a[0]);
    if (d > worst) {
      worst = d;
      t_worst = o.t[i];
    }
  }
  const double per_tau = target_time_per_tau(run, args);
  if (rows == 0) {
    throw InputError(fmt::format(
        "{}: no observation in the window [{}, {}] (target units; the run's "
        "observations span [{}, {}])",
        args.target().label(), w.lo * per_tau, w.hi * per_tau, o.t.front() * per_tau, o.t.back() * per_tau));
  }
  const double n = static_cast<double>(s.radius.size());
  const double steps = s.dt > 0.0 ? std::max(1.0, (w.hi - w.lo) / s.dt) : static_cast<double>(rows);
  MetricValue v;
  v.value = worst / scale;
  v.uncertainty = eps_machine * std::sqrt(n * steps);
  v.uncertainty_method = fmt::format(
      "round-off floor eps_machine sqrt(N steps) = 2.2e-16 sqrt({:g} x {:.4g}) (N disks, steps = window / "
      "dt{})",
      n, steps, s.dt > 0.0 ? "" : "; dt unknown: the observations in the window");
  v.details = {{"window_lo", w.lo * per_tau},
               {"window_hi", w.hi * per_tau},
               {"rows", static_cast<double>(rows)},
               {"scale", scale},
               {"scale_from_frames", from_frames ? 1.0 : 0.0},
               {"time_of_max", t_worst * per_tau},
               {"first_wall_frame", static_cast<double>(w.first_wall_frame)},
               {"walls", s.walls ? 1.0 : 0.0},
               {"steps", steps}};
  if (w.wall_contact_unknown) v.details["wall_contact_unknown"] = 1.0;
  return v;
}

// Each collision of a [pairs] case starts with the disks at +-v/2 along x and 2 sigma + 3 v dt apart
// (sim/collide.hpp): sum |p_i| = m v and sum m |r_i - r_cm| |v_i| = m v sigma (to 3 v dt / 2 sigma < 1e-6
// relative); no spin.
MetricValue pairs_drift(const RunData& run, const MetricArgs& args, Conserved q) {
  if (args.range("window")) {
    throw InputError(
        fmt::format("{}: window: a [pairs] run has no time window (each collision is scored "
                    "before and after its contact); remove it",
                    args.target().label()));
  }
  const auto& pairs = need_pairs(run, args);
  double worst = 0.0;
  std::size_t which = 0;
  for (std::size_t k = 0; k < pairs.size(); ++k) {
    const auto& p = pairs[k];
    const double scale = p.speed;  // m v (momentum) or m v sigma (angular momentum), m = sigma = 1
    if (!(scale > 0.0)) {
      throw InputError(
          fmt::format("{}: collision {} has speed {}: expected > 0", args.target().label(), k + 1, p.speed));
    }
    const double d = q == Conserved::momentum ? std::hypot(p.px_after - p.px_before, p.py_after - p.py_before)
                                              : std::abs(p.L_after - p.L_before);
    if (d / scale >= worst) {
      worst = d / scale;
      which = k;
    }
  }
  const double steps = run.resolved.run.steps_per_contact;
  MetricValue v;
  v.value = worst;
  v.uncertainty = eps_machine * std::sqrt(2.0 * steps);
  v.uncertainty_method = fmt::format(
      "round-off floor eps_machine sqrt(N steps), N = 2 disks, steps = steps_per_contact = {:g} (a collision "
      "lasts about that many steps)",
      steps);
  v.details = {{"collisions", static_cast<double>(pairs.size())},
               {"worst_collision", static_cast<double>(which + 1)}};
  return v;
}

MetricValue drift(const RunData& run, const MetricArgs& args, Conserved q) {
  return run.resolved.is_pairs() ? pairs_drift(run, args, q) : scene_drift(run, args, q);
}

// Mean of the piecewise-linear interpolant of (t, y) over [a, b], with its smallest and largest value there.
// nullopt when [a, b] is not inside [t.front(), t.back()].
struct IntervalMean {
  double mean = 0.0, lo = 0.0, hi = 0.0;
};
std::optional<IntervalMean> interval_mean(const std::vector<double>& t, const std::vector<double>& y,
                                          double a, double b) {
  if (t.empty() || a < t.front() || b > t.back() || b < a) return std::nullopt;
  const auto at = [&](double x) {
    const auto it = std::upper_bound(t.begin(), t.end(), x);
    if (it == t.end()) return y.back();
    const auto j = static_cast<std::size_t>(it - t.begin());
    if (j == 0) return y.front();
    const double t0 = t[j - 1], t1 = t[j];
    return t1 > t0 ? y[j - 1] + (y[j] - y[j - 1]) * (x - t0) / (t1 - t0) : y[j];
  };
  IntervalMean m;
  const double ya = at(a), yb = at(b);
  m.lo = std::min(ya, yb);
  m.hi = std::max(ya, yb);
  if (b == a) {
    m.mean = ya;
    return m;
  }
  // Trapezoids between a, the samples inside (a, b), and b: exact for the linear interpolant.
  double integral = 0.0, x_prev = a, y_prev = ya;
  for (std::size_t j = 0; j < t.size(); ++j) {
    if (t[j] <= a || t[j] >= b) continue;
    integral += 0.5 * (y_prev + y[j]) * (t[j] - x_prev);
    m.lo = std::min(m.lo, y[j]);
    m.hi = std::max(m.hi, y[j]);
    x_prev = t[j];
    y_prev = y[j];
  }
  integral += 0.5 * (y_prev + yb) * (b - x_prev);
  m.mean = integral / (b - a);
  return m;
}

MetricValue piv_energy_ratio(const RunData& run, const MetricArgs& args) {
  const SimData& s = need_sim(run, args);
  if (!run.piv || run.piv->t.empty()) {
    throw InputError(fmt::format("{}: the run has no PIV (no piv.h5 in {}; a case films its run with [film])",
                                 args.target().label(), run.dir.string()));
  }
  const PivData& piv = *run.piv;
  if (piv.energy.size() != piv.t.size()) {
    throw InputError(fmt::format("{}: the PIV has {} pairs and {} energies", args.target().label(),
                                 piv.t.size(), piv.energy.size()));
  }
  if (!(piv.frame_interval > 0.0)) {
    throw InputError(fmt::format("{}: the PIV's frame interval is {} s: expected > 0", args.target().label(),
                                 piv.frame_interval));
  }
  // The simulation's impact (compare/inputs.hpp), in the target's units on the simulation's clock; the film
  // is on the same clock in seconds (t_s = t_tau tau_s).
  core::TargetSpec sim_target = args.target();
  sim_target.source = TargetSource::simulation;
  const double t_impact = energy_curve(run, sim_target).t_impact;
  const double tau_s = run.resolved.units.tau_s();
  const double per_tau = target_time_per_tau(run, args);
  // Simulated E_T in the PIV's unit: m sigma^2/tau^2 -> m cm^2/s^2, times (sigma_cm / tau_s)^2.
  const double to_cgs = std::pow(run.resolved.units.sigma_cm / tau_s, 2);
  const auto window = args.range("window");
  std::vector<double> ratios, since;  // each pair's ratio and its time since the impact (target units)
  double largest_variation = 0.0;
  std::size_t outside_sim = 0;
  for (std::size_t k = 0; k < piv.t.size(); ++k) {
    const double since_impact = piv.t[k] / tau_s * per_tau - t_impact;
    if (window && (since_impact < window->lo || since_impact > window->hi)) continue;
    double a = (piv.t[k] - 0.5 * piv.frame_interval) / tau_s;
    double b = (piv.t[k] + 0.5 * piv.frame_interval) / tau_s;
    // The film's first and last intervals end on the run's first and last observations, up to the round-off
    // of the frame times (midpoints and their median spacing).
    const double slack = 1e-9 * piv.frame_interval / tau_s;
    if (a < s.obs.t.front() && a >= s.obs.t.front() - slack) a = s.obs.t.front();
    if (b > s.obs.t.back() && b <= s.obs.t.back() + slack) b = s.obs.t.back();
    const auto m = interval_mean(s.obs.t, s.obs.E_T, a, b);
    if (!m) {
      ++outside_sim;
      continue;
    }
    if (!(m->mean > 0.0)) {
      throw InputError(fmt::format("{}: the simulated E_T over PIV pair {} (t = {} s) is {}: expected > 0",
                                   args.target().label(), k + 1, piv.t[k], m->mean));
    }
    ratios.push_back(piv.energy[k] / (m->mean * to_cgs));
    since.push_back(since_impact);
    largest_variation = std::max(largest_variation, (m->hi - m->lo) / m->mean);
  }
  if (ratios.empty()) {
    throw InputError(
        fmt::format("{}: no PIV pair {}inside the simulation's observations ({} pairs, {} outside)",
                    args.target().label(), window ? "in the window and " : "", piv.t.size(), outside_sim));
  }
  double value = ratios.front(), lo = ratios.front(), hi = ratios.front(), mean = 0.0,
         t_worst = since.front();
  for (std::size_t k = 0; k < ratios.size(); ++k) {
    const double r = ratios[k];
    if (std::abs(r - 1.0) > std::abs(value - 1.0)) {
      value = r;
      t_worst = since[k];
    }
    lo = std::min(lo, r);
    hi = std::max(hi, r);
    mean += r;
  }
  const double n = static_cast<double>(ratios.size());
  mean /= n;
  double ss = 0.0;
  for (const double r : ratios)
    ss += (r - mean) * (r - mean);
  const double sd = ratios.size() >= 2 ? std::sqrt(ss / (n - 1.0)) : 0.0;
  // The scatter of the ratios. With a single pair there is none: the relative change of the simulated E_T
  // within its frame interval stands in (PIV sees the mean displacement over the interval, |<v>|^2 <=
  // <|v|^2>, so the averaging inside a pair can move the ratio by about that much). Never below the round-off
  // floor.
  MetricValue v;
  v.value = value;
  if (ratios.size() >= 2) {
    v.uncertainty = std::max(sd, ratio_floor);
    v.uncertainty_method = sd >= ratio_floor
                               ? fmt::format("SD of the {} pairs' ratios (their scatter)", ratios.size())
                               : fmt::format("round-off floor {:g}: the SD of the {} pairs' ratios is {:.3g}",
                                             ratio_floor, ratios.size(), sd);
  } else {
    v.uncertainty = std::max(largest_variation * std::abs(value), ratio_floor);
    v.uncertainty_method = fmt::format(
        "one pair, no scatter: the relative change of the simulated E_T within its frame interval ({:.3g}) x "
        "the "
        "ratio",
        largest_variation);
  }
  v.details = {{"min", lo},
               {"max", hi},
               {"mean", mean},
               {"sd", sd},
               {"pairs", n},
               {"pairs_outside_simulation", static_cast<double>(outside_sim)},
               {"t_impact", t_impact},
               {"time_of_worst", t_worst}};
  if (window) {
    v.details["window_lo"] = window->lo;
    v.details["window_hi"] = window->hi;
  }
  return v;
}

double median(std::vector<double> x) {
  std::sort(x.begin(), x.end());
  const std::size_t n = x.size();
  return n % 2 == 1 ? x[n / 2] : 0.5 * (x[n / 2 - 1] + x[n / 2]);
}

MetricValue pair_energy_ratio(const RunData& run, const MetricArgs& args) {
  const auto& pairs = need_pairs(run, args);
  const fits::Window range = args.range("range").value_or(fits::Window{paper_ratio_lo, paper_ratio_hi});
  std::vector<double> ratios;
  for (const auto& p : pairs) {
    if (!p.head_on) ratios.push_back(p.energy_ratio);
  }
  if (ratios.empty()) {
    throw InputError(
        fmt::format("{}: pairs.csv has no random collisions (only head-on ones)", args.target().label()));
  }
  std::size_t inside = 0;
  for (const double r : ratios)
    inside += r >= range.lo && r <= range.hi ? 1 : 0;
  const double n = static_cast<double>(ratios.size());
  const double f = static_cast<double>(inside) / n;
  const double se = std::sqrt(f * (1.0 - f) / n), floor = 1.0 / (2.0 * n);
  MetricValue v;
  v.value = f;
  v.uncertainty = std::max(se, floor);
  v.uncertainty_method =
      se >= floor ? fmt::format("binomial standard error sqrt(f (1 - f) / n), n = {}", ratios.size())
                  : fmt::format(
                        "floor 1/(2n) = {:.3g} (the binomial standard error sqrt(f (1 - "
                        "f) / n) = {:.3g} vanishes at f = 0 or 1)",
                        floor, se);
  v.details = {{"min", *std::min_element(ratios.begin(), ratios.end())},
               {"max", *std::max_element(ratios.begin(), ratios.end())},
               {"median", median(ratios)},
               {"collisions", n},
               {"inside", static_cast<double>(inside)},
               {"range_lo", range.lo},
               {"range_hi", range.hi}};
  for (std::size_t k = 0; k < ratios.size(); ++k)
    v.details[fmt::format("ratio_{}", k + 1)] = ratios[k];
  return v;
}

MetricValue pair_head_on_eps_n(const RunData& run, const MetricArgs& args) {
  const auto& pairs = need_pairs(run, args);
  std::optional<std::size_t> best;
  std::size_t count = 0;
  for (std::size_t k = 0; k < pairs.size(); ++k) {
    if (!pairs[k].head_on) continue;
    ++count;
    if (!best || pairs[k].eps_n > pairs[*best].eps_n) best = k;
  }
  if (!best) {
    throw InputError(
        fmt::format("{}: pairs.csv has no head-on collisions (kind = head_on)", args.target().label()));
  }
  MetricValue v;
  v.value = pairs[*best].eps_n;
  v.uncertainty = eps_n_integration_error * std::abs(v.value);
  v.uncertainty_method =
      "integration error of eps_n at the default step t_c/200: 1e-3 x eps_n (docs/model.md: within 1.1e-3 "
      "relative)";
  v.details = {{"head_on", static_cast<double>(count)}, {"speed_of_max", pairs[*best].speed}};
  std::size_t j = 0;
  for (const auto& p : pairs) {
    if (p.head_on) v.details[fmt::format("eps_n_{}", ++j)] = p.eps_n;
  }
  return v;
}

// RMS over the collisions of ln(E_f/E_i) of another engine's run of the same [pairs] case minus this run's
// (RUN_DIR/engines/<against>/pairs.csv, matched row by row: the same speeds and impact parameters). Its
// uncertainty is the delta-method standard error of an RMS, sd(d_k^2) / (2 RMS sqrt(n)), floored at the
// integration error of a ratio at the default step (2 x 1e-3, eps_n_integration_error on eps_n^2).
MetricValue pair_rms_log_energy_ratio(const RunData& run, const MetricArgs& args) {
  const auto& mine = need_pairs(run, args);
  const std::string label = args.target().label();
  const std::string against = args.text("against");
  const auto dir = engine_result_dir(run.dir, against, label, "pairs.csv");
  const auto other = read_pairs(dir / "pairs.csv");
  if (other.size() != mine.size()) {
    throw InputError(fmt::format("{}: {} has {} collisions, this run {}: not the same case", label,
                                 (dir / "pairs.csv").string(), other.size(), mine.size()));
  }
  std::vector<double> d2;
  double worst = 0.0;
  for (std::size_t k = 0; k < mine.size(); ++k) {
    if (std::abs(other[k].speed - mine[k].speed) > 1e-9 * mine[k].speed ||
        std::abs(other[k].impact - mine[k].impact) > 1e-9) {
      throw InputError(fmt::format("{}: collision {} of {} has speed {} and impact {}, this run's {} and {}",
                                   label, k + 1, (dir / "pairs.csv").string(), other[k].speed,
                                   other[k].impact, mine[k].speed, mine[k].impact));
    }
    const double d = std::log(other[k].energy_ratio / mine[k].energy_ratio);
    d2.push_back(d * d);
    worst = std::max(worst, std::abs(d));
  }
  const double n = static_cast<double>(d2.size());
  double mean = 0.0;
  for (const double x : d2)
    mean += x / n;
  double var = 0.0;
  for (const double x : d2)
    var += (x - mean) * (x - mean) / std::max(1.0, n - 1.0);
  const double rms = std::sqrt(mean);
  const double se = rms > 0.0 ? std::sqrt(var) / (2.0 * rms * std::sqrt(n)) : 0.0;
  const double floor = 2.0 * eps_n_integration_error;
  MetricValue v;
  v.value = rms;
  v.uncertainty = std::max(se, floor);
  v.uncertainty_method =
      se >= floor ? fmt::format("delta-method standard error of an RMS over n = {} collisions", d2.size())
                  : "floor: the integration error of E_f/E_i at the default step, 2e-3 (docs/model.md)";
  v.details = {{"collisions", n}, {"max_abs_log_ratio", worst}};
  return v;
}

}  // namespace

std::vector<MetricInfo> conservation_metrics() {
  const KeySpec drift_window_key{
      "window",
      KeyKind::range,
      "[lo, hi], time since the start of the run (s or tau, as the target's units); "
      "default: before the first wall contact",
      {},
      false,
      std::nullopt};
  std::vector<MetricInfo> m;
  m.push_back(
      {"momentum_drift",
       "largest |P(t) - P(0)| over the disks' summed |p_i| at t = 0 (scene: before the first wall contact; "
       "pairs: over the collisions)",
       {TargetSource::simulation},
       true,
       true,
       false,
       {drift_window_key},
       [](const RunData& run, const MetricArgs& args) { return drift(run, args, Conserved::momentum); }});
  m.push_back(
      {"angular_momentum_drift",
       "largest |L(t) - L(0)| about the centre of mass (spin included) over sum m |r - r_cm| |v| + I |omega| "
       "at t = 0",
       {TargetSource::simulation},
       true,
       true,
       false,
       {drift_window_key},
       [](const RunData& run, const MetricArgs& args) {
         return drift(run, args, Conserved::angular_momentum);
       }});
  m.push_back({"piv_energy_ratio",
               "PIV E_T over the simulation's E_T averaged over each frame pair: the ratio farthest from 1",
               {TargetSource::piv},
               true,
               false,
               false,
               {{"window",
                 KeyKind::range,
                 "[lo, hi], time since the impact (s or tau, as the target's units); "
                 "default: the whole film",
                 {},
                 false,
                 std::nullopt}},
               piv_energy_ratio});
  m.push_back({"pair_energy_ratio",
               "fraction of the random collisions whose E_final/E_initial lies in `range` (paper: 0.1-0.6)",
               {TargetSource::simulation},
               false,
               true,
               false,
               {{"range",
                 KeyKind::range,
                 "[lo, hi] of E_final/E_initial counted as inside; default [0.1, 0.6]",
                 {},
                 false,
                 std::nullopt}},
               pair_energy_ratio});
  m.push_back({"pair_head_on_eps_n",
               "largest eps_n of the head-on calibration collisions (paper: eps_n <= 0.78)",
               {TargetSource::simulation},
               false,
               true,
               false,
               {},
               pair_head_on_eps_n});
  m.push_back({"pair_rms_log_energy_ratio",
               "RMS over the collisions of ln(E_f/E_i) of the same [pairs] case run by another engine minus "
               "this run's",
               {TargetSource::simulation},
               false,
               true,
               false,
               {{"against",
                 KeyKind::text,
                 "the engine of the other run; lammps: the same case run by LAMMPS (RUN_DIR/engines/lammps)",
                 {"lammps"},
                 true,
                 std::nullopt}},
               pair_rms_log_energy_ratio});
  return m;
}

}  // namespace gb::compare
