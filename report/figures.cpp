// SPDX-License-Identifier: MIT
#include "report/figures.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <array>
#include <atomic>
#include <cmath>
#include <cstdlib>
#include <fstream>
#include <limits>
#include <map>
#include <mutex>
#include <numbers>
#include <set>
#include <thread>

#include "compare/inputs.hpp"
#include "core/error.hpp"
#include "fits/tail.hpp"
#include "report/figure_files.hpp"

namespace gb::report {

namespace fs = std::filesystem;

namespace detail {

void write_csv(const fs::path& file, const std::vector<Column>& cols,
               const std::vector<std::size_t>& blocks) {
  std::ofstream out(file);
  if (!out) throw IoError(fmt::format("{}: cannot write", file.string()));
  for (std::size_t c = 0; c < cols.size(); ++c)
    out << (c ? "," : "") << cols[c].name;
  out << '\n';
  const std::size_t rows = cols.empty() ? 0 : cols.front().values.size();
  std::size_t block = 0, left = blocks.empty() ? rows : blocks.front();
  for (std::size_t r = 0; r < rows; ++r) {
    while (left == 0 && block + 1 < blocks.size()) {
      out << "\n\n";  // gnuplot: the next data block (index)
      left = blocks[++block];
    }
    for (std::size_t c = 0; c < cols.size(); ++c)
      out << (c ? "," : "") << fmt::format("{:.10g}", cols[c].values[r]);
    out << '\n';
    if (left > 0) --left;
  }
  if (!out) throw IoError(fmt::format("{}: write failed", file.string()));
}

void write_text(const fs::path& file, const std::string& text) {
  std::ofstream out(file);
  out << text;
  if (!out) throw IoError(fmt::format("{}: cannot write", file.string()));
}

FigureFiles::FigureFiles(const fs::path& report_dir, const std::string& sub, std::string name,
                         std::string_view extension)
    : dir(report_dir / sub), subdir(sub), stem(std::move(name)) {
  fs::create_directories(dir);
  figure.png = subdir + "/" + stem + "." + std::string(extension);
  figure.script = subdir + "/" + stem + ".gp";
}

std::string FigureFiles::csv(const std::string& suffix, const std::vector<Column>& cols,
                             const std::vector<std::size_t>& blocks) {
  const std::string name = stem + "_" + suffix + ".csv";
  write_csv(dir / name, cols, blocks);
  figure.data.push_back(subdir + "/" + name);
  return name;
}

Figure FigureFiles::finish(const std::string& body, int gif_delay) {
  const bool gif = figure.png.ends_with(".gif");
  const std::string image = fs::path(figure.png).filename().string();
  const std::string terminal =
      gif ? fmt::format("set terminal gif animate delay {} loop 0 optimize size {} font 'sans,9'\n",
                        gif_delay, size)
          : fmt::format("set terminal pngcairo size {} enhanced font 'sans,11'\n", size);
  std::string s = fmt::format(
      "# granbench report: {}\n# Redraw in this folder: gnuplot {}.gp  (the data: the CSV files beside "
      "it)\n"
      "{}set output '{}'\nset datafile separator ','\nset grid\n",
      figure.title, stem, terminal, image);
  write_text(dir / (stem + ".gp"), s + body);
  return figure;
}

core::Units::System plot_units(const compare::RunData& run, const compare::CaseScore& score) {
  if (!score.targets.empty()) return score.targets.front().target.units;
  return run.resolved.units.system;
}

core::TargetSpec plot_spec(core::Units::System units, core::TargetSource source) {
  core::TargetSpec t;
  t.metric = "report";
  t.index = -1;
  t.units = units;
  t.source = source;
  return t;
}

std::string time_unit(core::Units::System u) {
  return u == core::Units::System::physical ? "s" : "τ";
}

const compare::TargetScore* find_target(const compare::CaseScore& score, std::string_view metric,
                                        core::TargetSource source, core::Units::System units) {
  for (const auto& ts : score.targets) {
    if (ts.target.metric == metric && ts.target.source == source && ts.target.units == units &&
        std::isfinite(ts.score.measured.value))
      return &ts;
  }
  return nullptr;
}

double detail_of(const compare::TargetScore& ts, const std::string& name, double fallback) {
  const auto it = ts.score.measured.details.find(name);
  return it == ts.score.measured.details.end() ? fallback : it->second;
}

std::string g(double x) {
  return fmt::format("{:.10g}", x);
}

double interpolate(const std::vector<double>& t, const std::vector<double>& y, double x) {
  if (t.empty() || x < t.front() || x > t.back()) return std::numeric_limits<double>::quiet_NaN();
  const auto j = static_cast<std::size_t>(std::lower_bound(t.begin(), t.end(), x) - t.begin());
  if (j == 0) return y.front();
  const double w = (x - t[j - 1]) / (t[j] - t[j - 1]);
  return y[j - 1] + w * (y[j] - y[j - 1]);
}

FilmsAndModels films_and_models(const std::vector<Curve>& films, const std::vector<Curve>& models,
                                double t0) {
  double t_end = std::numeric_limits<double>::infinity();
  for (const auto* set : {&films, &models})
    for (const auto& c : *set)
      t_end = std::min(t_end, c.t.empty() ? -std::numeric_limits<double>::infinity() : c.t.back());
  FilmsAndModels out;
  for (int k = 0;; ++k) {
    const double t = t0 * std::pow(10.0, 0.05 * k);
    if (!(t <= t_end)) break;
    double sum = 0.0, sum2 = 0.0, mn = std::numeric_limits<double>::infinity(), mx = -mn;
    std::size_t n = 0;
    for (const auto& c : films) {
      const double a = interpolate(c.t, c.y, t);
      if (!std::isfinite(a)) continue;
      sum += a;
      sum2 += a * a;
      ++n;
    }
    for (const auto& c : models) {
      const double b = interpolate(c.t, c.y, t);
      if (!std::isfinite(b)) continue;
      mn = std::min(mn, b);
      mx = std::max(mx, b);
    }
    if (n == 0 || !std::isfinite(mn)) continue;
    const double m = sum / static_cast<double>(n);
    out.t.push_back(t);
    out.film_mean.push_back(m);
    out.film_sd.push_back(
        n > 1 ? std::sqrt(std::max(0.0, (sum2 - static_cast<double>(n) * m * m) / static_cast<double>(n - 1)))
              : 0.0);
    out.model_min.push_back(mn);
    out.model_max.push_back(mx);
  }
  return out;
}

std::string_view source_name(core::TargetSource s) {
  return s == core::TargetSource::piv ? "PIV" : "simulation";
}

std::vector<core::TargetSource> sources_of(const compare::RunData& run) {
  std::vector<core::TargetSource> s;
  if (run.sim) s.push_back(core::TargetSource::simulation);
  if (run.piv) s.push_back(core::TargetSource::piv);
  return s;
}

}  // namespace detail

using namespace detail;

namespace {

// --- Fig. 4: E_T/E0 and E_R/E0 since the impact
// ---------------------------------------------------------------

void energy_figure(const compare::RunData& run, core::Units::System units, const fs::path& report_dir,
                   const std::string& subdir, CaseFigures& out) {
  FigureFiles f(report_dir, subdir, "energy");
  f.figure.title = "Energy since the impact (paper Fig. 4)";
  std::string plots;
  std::string caption;
  for (const auto src : sources_of(run)) {
    const compare::EnergyCurve c = compare::energy_curve(run, plot_spec(units, src));
    const std::string tcol =
        "t_since_impact_" + std::string(units == core::Units::System::physical ? "s" : "tau");
    if (src == core::TargetSource::simulation) {
      const auto file = f.csv("simulation", {{tcol, c.t}, {"E_T_over_E0", c.E_T}, {"E_R_over_E0", c.E_R}});
      plots += fmt::format(
          "'{}' skip 1 using 1:2 with lines lw 2 lc rgb '#1f77b4' title 'E_T/E_0 simulation', "
          "'{}' skip 1 using 1:3 with lines lw 2 lc rgb '#2ca02c' title 'E_R/E_0 simulation', ",
          file, file);
      caption += fmt::format("Simulation: E0 = E_T + E_R at the impact = {} (reduced units). ", g(c.E0));
    } else {
      const auto file = f.csv("piv", {{tcol, c.t}, {"E_T_over_E0", c.E_T}});
      plots += fmt::format(
          "'{}' skip 1 using 1:2 with linespoints pt 7 ps 0.6 lc rgb '#d62728' "
          "title 'E_T/E_0 PIV', ",
          file);
      caption += fmt::format(
          "PIV: E0 = the mean energy of the frame pairs before the impact = {} m_disk cm²/s². ", g(c.E0));
    }
  }
  f.figure.caption = caption + "Time since the impact (compare/inputs.hpp).";
  plots.resize(plots.size() - 2);
  out.figures.push_back(
      f.finish(fmt::format("set xlabel 't since the impact ({})'\nset ylabel 'E / E_0'\n"
                           "set key top right\nplot {}\n",
                           time_unit(units), plots)));
}

// --- Fig. 6: Sigma(t), log-log, the fit and Eq. (4)
// --------------------------------------------------------------

// Eq. (4)'s prefactor K of Sigma = K t^{3/2} in the given units, from the case's clusters:
// K = (4 sqrt2 / (3 pi)) (phi_J / (phi_J - phi0)) (v0 / a)^{3/2}, a the semi-axis along the motion of a
// cluster of n disks at phi0 (area n pi / phi0 = pi a b, a = b aspect; a half disk has half the area), v0 in
// sigma/tau. NaN for a case without clusters.
double eq4_from_case(const compare::RunData& run, core::Units::System units) {
  const auto& init = run.resolved.initial;
  if (init.source != core::InitialSource::clusters) return std::nan("");
  const auto& c = init.clusters;
  const bool half = c.shape == core::ClusterShape::half_disk;
  double a = c.semi_axis_x;
  if (c.n > 0) a = std::sqrt(c.n / c.phi0 * (half ? 2.0 : 1.0) * c.aspect);
  if (!(a > 0.0) || !(c.v0 > 0.0) || !(c.phi0 > 0.0 && c.phi0 < default_phi_j)) return std::nan("");
  const double tau = units == core::Units::System::physical ? run.resolved.units.tau_s() : 1.0;
  const double rate = c.v0 / a / tau;
  return 4.0 * std::numbers::sqrt2 / (3.0 * std::numbers::pi) * (default_phi_j / (default_phi_j - c.phi0)) *
         std::pow(rate, 1.5);
}

void sigma_figure(const compare::RunData& run, const compare::CaseScore& score, core::Units::System units,
                  const fs::path& report_dir, const std::string& subdir, CaseFigures& out) {
  FigureFiles f(report_dir, subdir, "sigma");
  f.figure.title = "Σ(t) = 1 − E_T/E0, log-log (paper Fig. 6)";
  std::string defs, plots, caption;
  const std::array<std::string_view, 2> colours = {"#1f77b4", "#d62728"};
  for (const auto src : sources_of(run)) {
    const std::string tag = src == core::TargetSource::piv ? "piv" : "simulation";
    const std::string_view colour = colours[src == core::TargetSource::piv ? 1 : 0];
    const fits::Series s = compare::sigma_series(compare::energy_curve(run, plot_spec(units, src)));
    if (s.t.empty()) continue;
    const auto file = f.csv(tag, {{"t", s.t}, {"Sigma", s.y}});
    plots += fmt::format("'{}' skip 1 using 1:2 with {} lc rgb '{}' title 'Σ {}', ", file,
                         src == core::TargetSource::piv ? "points pt 7 ps 0.6" : "lines lw 2", colour,
                         source_name(src));
    if (const auto* fit = find_target(score, "sigma_exponent", src, units)) {
      const double k = detail_of(*fit, "prefactor"), lo = detail_of(*fit, "window_lo"),
                   hi = detail_of(*fit, "window_hi");
      const double alpha = fit->score.measured.value;
      if (std::isfinite(k) && std::isfinite(lo) && std::isfinite(hi)) {
        defs += fmt::format("fit_{}(x) = (x >= {} && x <= {}) ? {} * x**{} : 1/0\n", tag, g(lo), g(hi), g(k),
                            g(alpha));
        defs += fmt::format("set arrow from {}, graph 0 to {}, graph 1 nohead dt 3 lc rgb '{}'\n", g(lo),
                            g(lo), colour);
        defs += fmt::format("set arrow from {}, graph 0 to {}, graph 1 nohead dt 3 lc rgb '{}'\n", g(hi),
                            g(hi), colour);
        plots += fmt::format(
            "fit_{}(x) with lines lw 3 dt 2 lc rgb 'black' title 'fit {}: t^{{{:.3g} ± {:.2g}}}', ", tag,
            source_name(src), alpha, fit->score.measured.uncertainty);
        caption += fmt::format("Fit ({}, target {}): Σ = {} t^{:.4g} over [{}, {}] {} (dotted lines). ",
                               source_name(src), fit->target.index + 1, g(k), alpha, format_number(lo),
                               format_number(hi), time_unit(units));
      }
    }
  }
  if (plots.empty()) {
    out.notes.push_back("Σ(t): no row with Σ > 0 after the impact");
    return;
  }
  double k_eq4 = std::nan("");
  std::string eq4_from = "the case's clusters (n, aspect, phi0, v0; phi_J = 0.907)";
  if (const auto* pre = find_target(score, "sigma_prefactor_ratio", core::TargetSource::simulation, units)) {
    k_eq4 = detail_of(*pre, "K_eq4");
    eq4_from = fmt::format("target {} (a = {} σ, v0 = {} σ/τ, phi0 = {}, phi_J = {})", pre->target.index + 1,
                           format_number(detail_of(*pre, "a")), format_number(detail_of(*pre, "v0")),
                           format_number(detail_of(*pre, "phi0")), format_number(detail_of(*pre, "phi_j")));
  }
  if (!std::isfinite(k_eq4)) k_eq4 = eq4_from_case(run, units);
  if (std::isfinite(k_eq4)) {
    defs += fmt::format("eq4(x) = {} * x**1.5\n", g(k_eq4));
    plots += "eq4(x) with lines lw 2 lc rgb '#ff7f0e' title 'Eq. (4)', ";
    caption += fmt::format("Eq. (4): Σ = {} t^{{3/2}}, from {}. ", g(k_eq4), eq4_from);
  }
  plots.resize(plots.size() - 2);
  f.figure.caption = caption;
  out.figures.push_back(f.finish(
      fmt::format("set logscale xy\nset format y '10^{{%L}}'\nset format x '10^{{%L}}'\nset samples 400\n"
                  "set xlabel 't since the impact ({})'\nset ylabel 'Σ = 1 - E_T/E_0'\nset key top left\n"
                  "{}plot {}\n",
                  time_unit(units), defs, plots)));
}

// --- Fig. 8: velocity distributions
// ------------------------------------------------------------------------------

// Density of a tail model on u = |v - centre| > v_min, scaled to the fraction f of the samples in the tail
// (fits/tail.hpp with alpha = 1, 2 and v_max = inf): exponential Z = v_c exp(-v_min/v_c), Gaussian
// Z = v_c (sqrt(pi)/2) erfc(v_min/v_c); P = f exp(-(u/v_c)^alpha) / (2 Z).
std::string tail_function(const std::string& name, double alpha, double v_c, double v_min, double centre,
                          double f) {
  const double z = alpha == 1.0 ? v_c * std::exp(-v_min / v_c)
                                : v_c * 0.5 * std::sqrt(std::numbers::pi) * std::erfc(v_min / v_c);
  return fmt::format("{}(x) = abs(x - {}) > {} ? {} * exp(-(abs(x - {}) / {})**{}) : 1/0\n", name, g(centre),
                     g(v_min), g(f / (2.0 * z)), g(centre), g(v_c), g(alpha));
}

void velocity_figure(const compare::RunData& run, const compare::CaseScore& score, core::Units::System units,
                     double time, const fs::path& report_dir, const std::string& subdir, CaseFigures& out) {
  FigureFiles f(report_dir, subdir, fmt::format("velocity_t{}", g(time)));
  f.size = "1000,800";
  f.figure.title =
      fmt::format("P(v_x), P(v_y) at t = {} {} since the impact (paper Fig. 8)", g(time), time_unit(units));
  std::string defs, caption;
  std::map<char, std::string> plots;
  const std::array<std::string_view, 2> colours = {"#1f77b4", "#d62728"};
  for (const auto src : sources_of(run)) {
    const std::string tag = src == core::TargetSource::piv ? "piv" : "simulation";
    const std::string_view colour = colours[src == core::TargetSource::piv ? 1 : 0];
    for (const char comp : {'x', 'y'}) {
      core::TargetSpec spec = plot_spec(units, src);
      // the tail's v_min and centre of a target at this time and component, when there is one
      double v_min = 0.0, centre = 0.0;
      for (const auto& ts : score.targets) {
        const auto tk = ts.target.keys.find("time");
        const auto ck = ts.target.keys.find("component");
        if (ts.target.source != src || tk == ts.target.keys.end() || ck == ts.target.keys.end()) continue;
        const auto* tv = std::get_if<double>(&tk->second.value);
        const auto* cv = std::get_if<std::string>(&ck->second.value);
        if (!tv || *tv != time || !cv || cv->empty() || cv->front() != comp) continue;
        v_min = std::max(0.0, detail_of(ts, "v_min", 0.0));
        centre = detail_of(ts, "center", 0.0);
      }
      double actual = 0.0;
      fits::Samples s;
      try {
        s = compare::velocity_samples(run, spec, time, comp, &actual);
      } catch (const Error& e) {
        out.notes.push_back(
            fmt::format("P(v_{}) {} at t = {}: {}", comp, source_name(src), g(time), e.what()));
        continue;
      }
      if (s.v.size() < 2) continue;
      double vmax = 0.0;
      for (const double v : s.v)
        vmax = std::max(vmax, std::abs(v));
      if (!(vmax > 0.0)) continue;
      // Rice's rule, 2 n^(1/3) bins, 8 to 40, symmetric about 0
      const auto bins = static_cast<std::size_t>(
          std::clamp(std::round(2.0 * std::cbrt(static_cast<double>(s.v.size()))), 8.0, 40.0));
      const fits::Histogram h = fits::histogram(s, bins, fits::Window{-vmax, vmax * (1.0 + 1e-12)});
      std::vector<double> centres(bins);
      for (std::size_t b = 0; b < bins; ++b)
        centres[b] = 0.5 * (h.edges[b] + h.edges[b + 1]);
      const std::string suffix = fmt::format("{}_v{}", tag, comp);
      const auto file = f.csv(
          suffix, {{fmt::format("v{}_over_v0", comp), centres}, {"density", h.density}, {"count", h.counts}});
      auto& p = plots[comp];
      p += fmt::format("'{}' skip 1 using 1:($2 > 0 ? $2 : 1/0) with {} lc rgb '{}' title '{}', ", file,
                       src == core::TargetSource::piv ? "linespoints pt 7 ps 0.6" : "histeps lw 2", colour,
                       source_name(src));
      // the one-parameter exponential and Gaussian tails, maximum likelihood (fits::fit_tail)
      fits::TailOptions o;
      o.v_min = v_min;
      o.center = centre;
      o.window_shift = 0.0;
      try {
        const fits::TailFit fit = fits::fit_tail(s, o);
        double in_tail = 0.0, total = 0.0;
        for (std::size_t i = 0; i < s.v.size(); ++i) {
          const double w = s.w.empty() ? 1.0 : s.w[i];
          total += w;
          if (std::abs(s.v[i] - centre) > v_min) in_tail += w;
        }
        const double frac = in_tail / total;
        const std::string fe = fmt::format("exp_{}", suffix), fg = fmt::format("gauss_{}", suffix);
        defs += tail_function(fe, 1.0, fit.v_c_exponential, v_min, centre, frac);
        defs += tail_function(fg, 2.0, fit.v_c_gaussian, v_min, centre, frac);
        p += fmt::format("{}(x) with lines dt 2 lw 2 lc rgb '{}' title 'exponential, v_c = {:.3g}', ", fe,
                         colour, fit.v_c_exponential);
        p += fmt::format("{}(x) with lines dt 3 lw 2 lc rgb '{}' title 'Gaussian, v_c = {:.3g}', ", fg,
                         colour, fit.v_c_gaussian);
        caption += fmt::format(
            "{} v_{}: {} samples at t = {} {}, kurtosis {:.3g}, tails fitted over |v - {}| > {}; ",
            source_name(src), comp, s.v.size(), g(actual), time_unit(units), fit.kurtosis, g(centre),
            g(v_min));
      } catch (const Error& e) {
        out.notes.push_back(
            fmt::format("P(v_{}) {} at t = {}: no tail fit: {}", comp, source_name(src), g(time), e.what()));
      }
    }
  }
  if (plots.empty()) return;
  std::string body = defs + "set samples 500\nset ylabel 'P(v / v_0)'\nset multiplot layout 2,2\n";
  for (const bool log : {false, true}) {
    body += log ? "set logscale y\nset format y '10^{%L}'\nset key off\n"
                : "unset logscale y\nset format y '%g'\nset key top right font ',8'\n";
    for (const char comp : {'x', 'y'}) {
      auto p = plots.count(comp) ? plots.at(comp) : std::string();
      if (p.empty()) continue;
      p.resize(p.size() - 2);
      body += fmt::format("set xlabel 'v_{} / v_0'\nset title 'P(v_{}){}'\nplot {}\n", comp, comp,
                          log ? ", log-linear" : "", p);
    }
  }
  body += "unset multiplot\n";
  f.figure.caption = caption + "v0 = the clusters' speed; histograms are densities (they integrate to 1).";
  out.figures.push_back(f.finish(body));
}

// --- pairs: E_f/E_i per collision
// -----------------------------------------------------------------------------------

void pairs_figure(const compare::RunData& run, const compare::CaseScore& score, const fs::path& report_dir,
                  const std::string& subdir, CaseFigures& out) {
  FigureFiles f(report_dir, subdir, "pairs");
  f.size = "1000,480";
  f.figure.title = "E_f/E_i of each pair collision (paper Sec. IV A)";
  const bool physical =
      run.resolved.units.system == core::Units::System::physical ||
      (!score.targets.empty() && score.targets.front().target.units == core::Units::System::physical);
  const double speed_scale = physical ? run.resolved.units.sound_speed_cm_s : 1.0;  // sigma/tau -> cm/s
  std::vector<double> impact, speed, ratio, head_on, eps_n;
  for (const auto& p : run.pairs) {
    impact.push_back(p.impact);
    speed.push_back(p.speed * speed_scale);
    ratio.push_back(p.energy_ratio);
    head_on.push_back(p.head_on ? 1.0 : 0.0);
    eps_n.push_back(p.eps_n);
  }
  const std::string vunit = physical ? "cm/s" : "σ/τ";
  const auto file = f.csv("collisions", {{"impact_b_over_2sigma", impact},
                                         {physical ? "speed_cm_s" : "speed_sigma_tau", speed},
                                         {"energy_ratio", ratio},
                                         {"head_on", head_on},
                                         {"eps_n", eps_n}});
  double lo = 0.1, hi = 0.6;  // Sec. IV A: E_f/E_i "typically falls in the range 0.1-0.6"
  for (const auto& ts : score.targets) {
    const auto r = ts.target.keys.find("range");
    if (ts.target.metric != "pair_energy_ratio" || r == ts.target.keys.end()) continue;
    if (const auto* v = std::get_if<std::vector<double>>(&r->second.value); v && v->size() == 2) {
      lo = (*v)[0];
      hi = (*v)[1];
    }
  }
  std::size_t inside = 0;
  for (const double x : ratio)
    inside += (x >= lo && x <= hi) ? 1 : 0;
  f.figure.caption = fmt::format(
      "{} collisions, {} inside the paper's range [{}, {}] (shaded); head-on collisions "
      "(b = 0) in red. Relative speed in {}.",
      ratio.size(), inside, g(lo), g(hi), vunit);
  const std::string band = fmt::format(
      "set object 1 rect from graph 0, first {} to graph 1, first {} fc rgb '#e0e0e0' fs solid 0.6 noborder "
      "behind\n",
      g(lo), g(hi));
  out.figures.push_back(f.finish(fmt::format(
      "set multiplot layout 1,2\nset yrange [0:1]\nset ylabel 'E_f / E_i'\n{}"
      "set xlabel 'impact parameter b / (2σ)'\n"
      "plot '{}' skip 1 using 1:($4 == 0 ? $3 : 1/0) with points pt 7 ps 1.2 lc rgb '#1f77b4' title "
      "'random', "
      "'' skip 1 using 1:($4 == 1 ? $3 : 1/0) with points pt 5 ps 1.2 lc rgb '#d62728' title 'head-on'\n"
      "set xlabel 'relative speed ({})'\n"
      "plot '{}' skip 1 using 2:($4 == 0 ? $3 : 1/0) with points pt 7 ps 1.2 lc rgb '#1f77b4' title "
      "'random', "
      "'' skip 1 using 2:($4 == 1 ? $3 : 1/0) with points pt 5 ps 1.2 lc rgb '#d62728' title 'head-on'\n"
      "unset multiplot\n",
      band, file, vunit, file)));
}

std::string shell_quote(const std::string& s) {
  std::string q = "'";
  for (const char ch : s)
    q += ch == '\'' ? std::string("'\\''") : std::string(1, ch);
  return q + "'";
}

}  // namespace

CaseFigures write_case_figures(const compare::RunData& run, const compare::CaseScore& score,
                               const fs::path& report_dir, const std::string& subdir) {
  CaseFigures out;
  const auto units = plot_units(run, score);
  const auto attempt = [&](std::string_view what, const auto& draw) {
    try {
      draw();
    } catch (const Error& e) {
      out.notes.push_back(fmt::format("{}: not drawn: {}", what, e.what()));
    }
  };
  if (run.sim || run.piv) {
    attempt("energy", [&] { energy_figure(run, units, report_dir, subdir, out); });
    const bool clusters = run.resolved.initial.source == core::InitialSource::clusters;
    const bool sigma_target = find_target(score, "sigma_exponent", core::TargetSource::simulation, units) ||
                              find_target(score, "sigma_exponent", core::TargetSource::piv, units);
    if (clusters || sigma_target)
      attempt("sigma", [&] { sigma_figure(run, score, units, report_dir, subdir, out); });
    std::set<double> times;
    for (const auto& ts : score.targets) {
      const auto tk = ts.target.keys.find("time");
      if (tk == ts.target.keys.end() || ts.target.units != units || !ts.target.keys.count("component"))
        continue;
      if (const auto* t = std::get_if<double>(&tk->second.value)) times.insert(*t);
    }
    for (const double t : times)
      attempt("velocity", [&] { velocity_figure(run, score, units, t, report_dir, subdir, out); });
    attempt("decay (Fig. 7)", [&] { decay_figure(run, score, units, report_dir, subdir, out); });
    attempt("frame (Fig. 5)",
            [&] { film_figures(run, units, case_t_jam(run, score, units), report_dir, subdir, out); });
  }
  if (!run.pairs.empty()) attempt("pairs", [&] { pairs_figure(run, score, report_dir, subdir, out); });
  return out;
}

bool collapse_curve(const compare::RunData& run, const compare::CaseScore& score, CollapseCurve& out) {
  if (!run.sim) return false;
  for (const auto& ts : score.targets) {
    if (ts.target.metric != "sigma_prefactor_ratio" || ts.target.source != core::TargetSource::simulation)
      continue;
    const double a = detail_of(ts, "a"), v0 = detail_of(ts, "v0");
    if (!(a > 0.0) || !(v0 > 0.0)) continue;
    // reduced units: v0 in sigma/tau and a in sigma are the details' units (compare/metrics_energy.cpp)
    const fits::Series s = compare::sigma_series(
        compare::energy_curve(run, plot_spec(core::Units::System::reduced, ts.target.source)));
    out.case_name = score.name;
    out.x.clear();
    out.sigma = s.y;
    for (const double t : s.t)
      out.x.push_back(v0 * t / a);
    out.phi0 = detail_of(ts, "phi0");
    out.phi_j = detail_of(ts, "phi_j", default_phi_j);
    return !out.x.empty();
  }
  return false;
}

bool experiment_sigma(const compare::RunData& run, const std::string& case_name, ExperimentSigma& out) {
  if (!run.resolved.is_experiment()) return false;
  const auto* film = run.find_side("experiment");
  const auto* model = run.find_side("model");
  if (film == nullptr || model == nullptr || !film->piv || !model->sim) return false;
  try {
    const auto s_film = compare::sigma_series(
        compare::energy_curve(*film, plot_spec(core::Units::System::physical, core::TargetSource::piv)));
    const auto s_model = compare::sigma_series(compare::energy_curve(
        *model, plot_spec(core::Units::System::physical, core::TargetSource::simulation)));
    out.case_name = case_name;
    out.t_film = s_film.t;
    out.sigma_film = s_film.y;
    out.t_model = s_model.t;
    out.sigma_model = s_model.y;
  } catch (const Error&) {
    return false;
  }
  return !out.t_film.empty() && !out.t_model.empty();
}

Figure write_experiments_sigma_figure(const std::vector<ExperimentSigma>& curves, const fs::path& report_dir,
                                      const std::string& subdir) {
  FigureFiles f(report_dir, subdir, "experiments_sigma");
  f.figure.title = fmt::format("Σ(t) of the {} experiments averaged (paper Fig. 6(a))", curves.size());
  std::vector<Curve> films, models;
  for (const auto& c : curves) {
    films.push_back({c.t_film, c.sigma_film});
    models.push_back({c.t_model, c.sigma_model});
  }
  const FilmsAndModels band = films_and_models(films, models, 0.005);
  const auto& grid = band.t;
  const auto& mean = band.film_mean;
  if (grid.empty()) throw InputError("experiments_sigma: the experiments' curves have no common time");
  const auto file = f.csv("mean", {{"t_s", grid},
                                   {"sigma_film_mean", mean},
                                   {"sigma_film_sd", band.film_sd},
                                   {"sigma_model_min", band.model_min},
                                   {"sigma_model_max", band.model_max}});
  std::string names;
  for (const auto& c : curves)
    names += (names.empty() ? "" : ", ") + c.case_name;
  f.figure.caption = fmt::format(
      "{}: points, the films' mean Σ (PIV, interpolated linearly between each film's frame pairs) with one "
      "standard deviation; band, the models' minimum to maximum "
      "(the paper's model from each film's measured state); dashed, t^(3/2) through the films' mean at 10 "
      "ms.",
      names);
  const double anchor = interpolate(grid, mean, 0.01);
  const std::string guide = std::isfinite(anchor) && anchor > 0.0
                                ? fmt::format("g(x) = {} * (x / 0.01)**1.5\n", g(anchor))
                                : std::string("g(x) = NaN\n");
  return f.finish(fmt::format(
      "set logscale xy\nset format y '10^{{%L}}'\nset xlabel 't since the impact (s)'\n"
      "set ylabel 'Σ = 1 - E_T/E_0'\nset key bottom right\nset yrange [0.01:1.2]\n{}"
      "plot '{}' skip 1 using 1:4:5 with filledcurves lc rgb '#f4a6a6' title 'model: min-max', "
      "'{}' skip 1 using 1:2:3 with yerrorbars pt 7 ps 0.6 lc rgb 'black' title 'film: mean ± sd', "
      "g(x) with lines dt 2 lc rgb '#555555' title 't^{{3/2}}'\n",
      guide, file, file));
}

Figure write_collapse_figure(const std::vector<CollapseCurve>& curves, const fs::path& report_dir,
                             const std::string& subdir) {
  FigureFiles f(report_dir, subdir, "collapse");
  f.figure.title = "The jamming-front cases collapsed: Σ against v0 t / a (paper Fig. 6(b))";
  std::string defs, plots, caption;
  const std::array<std::string_view, 6> colours = {"#1f77b4", "#d62728", "#2ca02c",
                                                   "#9467bd", "#8c564b", "#e377c2"};
  for (std::size_t i = 0; i < curves.size(); ++i) {
    const auto& c = curves[i];
    const auto colour = colours[i % colours.size()];
    const auto file = f.csv(c.case_name, {{"v0_t_over_a", c.x}, {"Sigma", c.sigma}});
    plots += fmt::format("'{}' skip 1 using 1:2 with lines lw 2 lc rgb '{}' title '{}' noenhanced, ", file,
                         colour, c.case_name);
    if (c.phi0 > 0.0 && c.phi0 < c.phi_j) {
      // Eq. (4) in these axes: Sigma = (4 sqrt2 / (3 pi)) (phi_J / (phi_J - phi0)) x^{3/2}, x = v0 t / a
      const double k = 4.0 * std::numbers::sqrt2 / (3.0 * std::numbers::pi) * c.phi_j / (c.phi_j - c.phi0);
      defs += fmt::format("eq4_{}(x) = {} * x**1.5\n", i, g(k));
      plots += fmt::format("eq4_{}(x) with lines dt 2 lw 1 lc rgb '{}' notitle, ", i, colour);
      caption += fmt::format("{}: phi0 = {:.4g}; ", c.case_name, c.phi0);
    }
  }
  f.figure.caption =
      caption + "dashed: Eq. (4), Σ = (4√2/3π) (φ_J/(φ_J − φ0)) (v0 t/a)^{3/2}, for each case's phi0.";
  if (!plots.empty()) plots.resize(plots.size() - 2);
  return f.finish(
      fmt::format("set logscale xy\nset format y '10^{{%L}}'\nset xlabel 'v_0 t / a'\n"
                  "set ylabel 'Σ = 1 - E_T/E_0'\nset key top left\n{}plot {}\n",
                  defs, plots));
}

std::vector<std::string> draw_figures(const fs::path& report_dir, const std::vector<Figure>& figures,
                                      int jobs, const std::string& gnuplot) {
  std::vector<std::string> errors;
  std::mutex mutex;
  std::atomic<std::size_t> next{0};
  const auto work = [&] {
    for (std::size_t i = next++; i < figures.size(); i = next++) {
      const fs::path script = report_dir / figures[i].script;
      const fs::path png = report_dir / figures[i].png;
      const fs::path log = script.string() + ".log";
      fs::remove(png);
      const std::string cmd =
          fmt::format("cd {} && {} {} > {} 2>&1", shell_quote(script.parent_path().string()), gnuplot,
                      shell_quote(script.filename().string()), shell_quote(log.filename().string()));
      const int rc = std::system(cmd.c_str());
      std::string message;
      if (rc != 0 || !is_image(png)) {
        std::ifstream in(log);
        const std::string text((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
        message = fmt::format("{}: gnuplot {} (exit {}): {}", figures[i].png,
                              rc != 0 ? "failed" : "left no valid image", rc, text.substr(0, 2000));
      }
      std::error_code ec;
      fs::remove(log, ec);
      if (!message.empty()) {
        const std::lock_guard lock(mutex);
        errors.push_back(std::move(message));
      }
    }
  };
  std::vector<std::thread> pool;
  const int n = std::clamp(jobs, 1, std::max<int>(1, static_cast<int>(figures.size())));
  for (int k = 0; k < n; ++k)
    pool.emplace_back(work);
  for (auto& t : pool)
    t.join();
  std::sort(errors.begin(), errors.end());
  return errors;
}

bool is_png(const fs::path& file, int* width, int* height) {
  std::ifstream in(file, std::ios::binary);
  std::array<unsigned char, 24> b{};
  if (!in.read(reinterpret_cast<char*>(b.data()), static_cast<std::streamsize>(b.size()))) return false;
  constexpr std::array<unsigned char, 8> signature = {0x89, 'P', 'N', 'G', '\r', '\n', 0x1a, '\n'};
  if (!std::equal(signature.begin(), signature.end(), b.begin())) return false;
  if (!(b[12] == 'I' && b[13] == 'H' && b[14] == 'D' && b[15] == 'R')) return false;
  const auto be32 = [&](std::size_t at) {
    return static_cast<int>((static_cast<unsigned>(b[at]) << 24) | (static_cast<unsigned>(b[at + 1]) << 16) |
                            (static_cast<unsigned>(b[at + 2]) << 8) | static_cast<unsigned>(b[at + 3]));
  };
  const int w = be32(16), h = be32(20);
  if (width) *width = w;
  if (height) *height = h;
  return w > 0 && h > 0;
}

int gif_frames(const fs::path& file, int* width, int* height) {
  // GIF89a (W3C, 1990): header, logical screen descriptor, global colour table, then blocks until the
  // trailer 0x3B: 0x21 extensions and 0x2C images (descriptor, local colour table, LZW code size), each
  // followed by data sub-blocks (a size byte, then that many bytes; size 0 ends them).
  std::ifstream in(file, std::ios::binary);
  const std::string b((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  if (b.size() < 13 || (b.compare(0, 6, "GIF89a") != 0 && b.compare(0, 6, "GIF87a") != 0)) return -1;
  const auto byte = [&](std::size_t i) { return static_cast<unsigned>(static_cast<unsigned char>(b[i])); };
  if (width) *width = static_cast<int>(byte(6) | (byte(7) << 8));
  if (height) *height = static_cast<int>(byte(8) | (byte(9) << 8));
  std::size_t at = 13;
  if (byte(10) & 0x80u) at += 3u * (1u << ((byte(10) & 7u) + 1u));
  const auto skip_sub_blocks = [&]() {
    while (at < b.size() && byte(at) != 0)
      at += 1 + byte(at);
    ++at;  // the terminating 0
    return at <= b.size();
  };
  int frames = 0;
  while (at < b.size()) {
    const unsigned kind = byte(at++);
    if (kind == 0x3B) return frames;
    if (kind == 0x21) {
      if (++at > b.size() || !skip_sub_blocks()) return -1;  // the label, then its data
    } else if (kind == 0x2C) {
      if (at + 9 > b.size()) return -1;
      const unsigned packed = byte(at + 8);
      at += 9;
      if (packed & 0x80u) at += 3u * (1u << ((packed & 7u) + 1u));
      if (++at > b.size() || !skip_sub_blocks()) return -1;  // the LZW minimum code size, then the data
      ++frames;
    } else {
      return -1;
    }
  }
  return -1;  // no trailer: truncated
}

bool is_image(const fs::path& file) {
  if (file.extension() == ".gif") return gif_frames(file) >= 1;
  return is_png(file);
}

}  // namespace gb::report
