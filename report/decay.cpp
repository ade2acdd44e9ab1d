// SPDX-License-Identifier: MIT
// Fig. 7 of Burton, Lu & Nagel, PRE 88, 062204 (2013): the slow decay after the jamming front has crossed,
// E_T/E0 = K (t - t_jam)^{-gamma}, gamma = 1.8 +- 0.2 in the paper (Sec. IV E). The fit is compare's
// late_decay_gamma (compare/metrics_energy.cpp): the scorecard's when the case has that target, else the same
// metric evaluated here through compare::check_target / metric_of on a target of no case, so the figure shows
// exactly what a target would score.
#include <fmt/format.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <string>

#include "compare/inputs.hpp"
#include "compare/metric.hpp"
#include "core/error.hpp"
#include "report/figure_files.hpp"
#include "report/figures.hpp"

namespace gb::report {

namespace fs = std::filesystem;
using namespace detail;

namespace {

constexpr double paper_gamma = 1.8, paper_gamma_error = 0.2;  // Fig. 7, Sec. IV E

// A target of `metric` that no case wrote (index -1: "target 0"), checked against the metric's schema as
// compare checks a case's targets, and evaluated on the run.
compare::MetricValue evaluate_unlisted(const compare::RunData& run, const std::string& metric,
                                       core::TargetSource source, core::Units::System units) {
  core::TargetSpec spec;
  spec.metric = metric;
  spec.index = -1;
  spec.source = source;
  spec.units = units;
  const std::string where = "the report";
  const compare::MetricArgs args = compare::check_target(spec, where);
  return compare::metric_of(spec, where).evaluate(run, args);
}

// "target 0 (late_decay_gamma): 2 row(s) ..." -> "2 row(s) ...": the unlisted target has no number to show.
std::string without_label(std::string message, const std::string& metric) {
  const std::string label = fmt::format("target 0 ({}): ", metric);
  for (auto at = message.find(label); at != std::string::npos; at = message.find(label))
    message.erase(at, label.size());
  return message;
}

}  // namespace

DecayFit decay_fit(const compare::RunData& run, const compare::CaseScore& score, core::TargetSource source,
                   core::Units::System units) {
  DecayFit d;
  d.source = source;
  compare::MetricValue m;
  if (const auto* ts = find_target(score, "late_decay_gamma", source, units)) {
    m = ts->score.measured;
    d.target = ts->target.index + 1;
  } else {
    try {
      m = evaluate_unlisted(run, "late_decay_gamma", source, units);
    } catch (const Error& e) {
      throw InputError(without_label(e.what(), "late_decay_gamma"));
    }
  }
  const auto get = [&](const char* key) {
    const auto it = m.details.find(key);
    if (it == m.details.end() || !std::isfinite(it->second)) {
      throw InputError(fmt::format("late_decay_gamma gave no {} in its details", key));
    }
    return it->second;
  };
  d.gamma = m.value;
  d.gamma_uncertainty = m.uncertainty;
  d.t_jam = get("t_jam");
  d.t_jam_uncertainty = get("t_jam_uncertainty");
  d.window_lo = get("window_lo");
  d.window_hi = get("window_hi");
  d.method = m.uncertainty_method;
  // The rows the metric fits: E_T/E0 > 0 after t_jam, against t - t_jam (target units).
  const compare::EnergyCurve c = compare::energy_curve(run, plot_spec(units, source));
  double sum = 0.0;
  std::size_t n = 0;
  for (std::size_t i = 0; i < c.t.size(); ++i) {
    const double dt = c.t[i] - d.t_jam;
    if (!(dt > 0.0) || !(c.E_T[i] > 0.0)) continue;
    d.dt.push_back(dt);
    d.e.push_back(c.E_T[i]);
    // The prefactor of the log-log least squares with the metric's slope over its window (unweighted, as
    // fits::fit_offset_power_law fits it): ln K = mean(ln E + gamma ln(t - t_jam)).
    if (dt >= d.window_lo && dt <= d.window_hi) {
      sum += std::log(c.E_T[i]) + d.gamma * std::log(dt);
      ++n;
    }
  }
  if (n == 0) throw InputError("no row of E_T/E0 inside the fit window");
  d.prefactor = std::exp(sum / static_cast<double>(n));
  return d;
}

void decay_figure(const compare::RunData& run, const compare::CaseScore& score, core::Units::System units,
                  const fs::path& report_dir, const std::string& subdir, CaseFigures& out) {
  std::vector<DecayFit> fits;
  for (const auto src : sources_of(run)) {
    try {
      fits.push_back(decay_fit(run, score, src, units));
    } catch (const Error& e) {
      out.notes.push_back(
          fmt::format("E_T after t_jam (Fig. 7), {}: no late regime to fit: {}", source_name(src), e.what()));
    }
  }
  if (fits.empty()) return;
  FigureFiles f(report_dir, subdir, "decay");
  f.size = "800,600";
  f.figure.title = "E_T/E0 against t − t_jam, log-log (paper Fig. 7)";
  const std::array<std::string_view, 2> colours = {"#1f77b4", "#d62728"};
  std::string defs, plots, caption;
  const std::string tu = time_unit(units);
  double pivot_all = 0.0, e_pivot_all = 0.0;
  for (const auto& d : fits) {
    const bool piv = d.source == core::TargetSource::piv;
    const std::string tag = piv ? "piv" : "simulation";
    const std::string_view colour = colours[piv ? 1 : 0];
    const std::string data = f.csv(tag, {{"t_minus_t_jam", d.dt}, {"E_T_over_E0", d.e}});
    // The fit over its window on 60 points, log-spaced, with the band of gamma +- its uncertainty pivoting
    // at the window's logarithmic centre t_p (where a log-log fit's line is best determined):
    // E_fit = K dt^-gamma, band E_fit(t_p) (dt / t_p)^-(gamma -+ u).
    const double t_p = std::sqrt(d.window_lo * d.window_hi);
    const double e_p = d.prefactor * std::pow(t_p, -d.gamma);
    std::vector<double> t, fit, lo, hi;
    for (int i = 0; i < 60; ++i) {
      const double x = d.window_lo * std::pow(d.window_hi / d.window_lo, i / 59.0);
      t.push_back(x);
      fit.push_back(d.prefactor * std::pow(x, -d.gamma));
      const double a = e_p * std::pow(x / t_p, -(d.gamma - d.gamma_uncertainty));
      const double b = e_p * std::pow(x / t_p, -(d.gamma + d.gamma_uncertainty));
      lo.push_back(std::min(a, b));
      hi.push_back(std::max(a, b));
    }
    const std::string fitfile =
        f.csv(tag + "_fit", {{"t_minus_t_jam", t}, {"E_fit", fit}, {"band_lo", lo}, {"band_hi", hi}});
    plots += fmt::format(
        "'{}' skip 1 using 1:3:4 with filledcurves fc rgb '{}' fs transparent solid 0.25 noborder "
        "title 'γ ± 1σ ({})', ",
        fitfile, colour, source_name(d.source));
    plots += fmt::format("'{}' skip 1 using 1:2 with {} lc rgb '{}' title 'E_T/E_0 {}', ", data,
                         piv ? "points pt 7 ps 0.6" : "lines lw 2", colour, source_name(d.source));
    plots += fmt::format(
        "'{}' skip 1 using 1:2 with lines lw 3 dt 2 lc rgb 'black' title 'fit {}: γ = {:.3g} ± "
        "{:.2g}', ",
        fitfile, source_name(d.source), d.gamma, d.gamma_uncertainty);
    caption += fmt::format(
        "{}: t_jam = {} ± {} {} since the impact, γ = {} ± {} over t − t_jam in [{}, {}] {} ({}; {}). ",
        source_name(d.source), format_number(d.t_jam), format_number(d.t_jam_uncertainty), tu,
        format_number(d.gamma), format_number(d.gamma_uncertainty), format_number(d.window_lo),
        format_number(d.window_hi), tu,
        d.target > 0 ? fmt::format("target {}", d.target)
                     : std::string("late_decay_gamma evaluated for the figure: the case has no such target"),
        d.method);
    const double decades = std::log10(d.window_hi / d.window_lo);
    if (decades < 1.0) {
      const std::string warn = fmt::format(
          "{}: the fit window spans {:.2g} decade(s) of t − t_jam, less than one: the run is too short for "
          "a late regime, and γ says little (the paper's Fig. 7 spans about two)",
          source_name(d.source), decades);
      caption += warn + ". ";
      out.notes.push_back("Fig. 7, " + warn);
    }
    if (pivot_all == 0.0) {
      pivot_all = t_p;
      e_pivot_all = e_p;
    }
  }
  // The paper's gamma = 1.8 +- 0.2 through the first fit's pivot, for the slope to compare against.
  defs += fmt::format("tp = {}\nep = {}\n", g(pivot_all), g(e_pivot_all));
  defs += fmt::format("paper(x, gam) = ep * (x / tp)**(-gam)\n");
  plots += fmt::format(
      "'+' using 1:(paper($1, {})):(paper($1, {})) with filledcurves fc rgb '#bbbbbb' fs transparent solid "
      "0.3 noborder title 'paper: γ = 1.8 ± 0.2', ",
      g(paper_gamma - paper_gamma_error), g(paper_gamma + paper_gamma_error));
  plots += fmt::format("paper(x, {}) with lines lw 1 lc rgb '#555555' notitle, ", g(paper_gamma));
  plots.resize(plots.size() - 2);
  // The x range: the data after t_jam (positive by construction), a little wider.
  // The y range: the data's, a factor 3 wider (the paper's line is drawn through the fit and would
  // otherwise set the range).
  double xmin = fits.front().dt.front(), xmax = fits.front().dt.back();
  double ymin = fits.front().e.front(), ymax = ymin;
  for (const auto& d : fits) {
    xmin = std::min(xmin, d.dt.front());
    xmax = std::max(xmax, d.dt.back());
    for (const double e : d.e) {
      ymin = std::min(ymin, e);
      ymax = std::max(ymax, e);
    }
  }
  // Labelled y ticks at 1, 2, 5 x 10^k when the range is under two decades (else gnuplot labels one or two).
  std::string ytics;
  const double y0 = ymin / 3.0, y1 = ymax * 3.0;
  if (y1 / y0 < 100.0) {
    for (int k = static_cast<int>(std::floor(std::log10(y0)));
         k <= static_cast<int>(std::ceil(std::log10(y1))); ++k) {
      for (const double m : {1.0, 2.0, 5.0}) {
        const double y = m * std::pow(10.0, k);
        if (y >= y0 && y <= y1) ytics += (ytics.empty() ? "" : ", ") + fmt::format("'{:g}' {}", y, g(y));
      }
    }
    ytics = "set ytics (" + ytics + ")\n";
  }
  defs += ytics;
  f.figure.caption =
      caption +
      "Shaded: the fit's γ ± its uncertainty (pivoting at the window's logarithmic centre) and "
      "the paper's γ = 1.8 ± 0.2 through the same point.";
  out.figures.push_back(f.finish(fmt::format(
      "set logscale xy\nset format x '10^{{%L}}'\nset format y '10^{{%L}}'\nset samples 200\n"
      "set xrange [{}:{}]\nset yrange [{}:{}]\nset xlabel 't − t_{{jam}} ({})'\nset ylabel 'E_T / E_0'\n"
      "set key below maxrows 3 font ',9'\n{}plot {}\n",
      g(xmin / 1.2), g(xmax * 1.2), g(ymin / 3.0), g(ymax * 3.0), tu, defs, plots)));
}

double case_t_jam(const compare::RunData& run, const compare::CaseScore& score, core::Units::System units) {
  const auto src = core::TargetSource::simulation;
  if (const auto* ts = find_target(score, "t_jam", src, units)) return ts->score.measured.value;
  for (const char* metric : {"energy_after_jam", "late_decay_gamma"}) {
    if (const auto* ts = find_target(score, metric, src, units)) {
      const double t = detail_of(*ts, "t_jam");
      if (std::isfinite(t)) return t;
    }
  }
  if (!run.sim) return std::nan("");
  try {
    return evaluate_unlisted(run, "t_jam", src, units).value;
  } catch (const Error&) {
    return std::nan("");  // no end of the fast loss in the data
  }
}

}  // namespace gb::report
