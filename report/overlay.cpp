// SPDX-License-Identifier: MIT
#include "report/overlay.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <limits>
#include <set>

#include "compare/inputs.hpp"
#include "core/error.hpp"
#include "fits/tail.hpp"
#include "report/figure_files.hpp"

namespace gb::report {

namespace fs = std::filesystem;
using namespace detail;

std::string run_label(const std::string& what, const compare::Provenance& p) {
  if (!p.git_commit.empty()) return fmt::format("{} ({})", what, p.git_commit.substr(0, 12));
  if (!p.code_version.empty()) return fmt::format("{} ({})", what, p.code_version);
  return what;
}

namespace {

// The curves of one source of both runs, padded to equal length for one CSV (nan: gnuplot skips the row).
void overlay_pad(std::vector<Column>& cols) {
  std::size_t n = 0;
  for (const auto& c : cols)
    n = std::max(n, c.values.size());
  for (auto& c : cols)
    c.values.resize(n, std::numeric_limits<double>::quiet_NaN());
}

// A label as a gnuplot string literal's content (single-quoted: no quote inside), not enhanced.
std::string overlay_title(const std::string& s) {
  std::string out;
  for (const char ch : s)
    out += ch == '\'' ? std::string("`") : std::string(1, ch);
  return out;
}

std::vector<core::TargetSource> overlay_sources(const compare::RunData& a, const compare::RunData& b) {
  std::vector<core::TargetSource> s;
  if (a.sim && b.sim) s.push_back(core::TargetSource::simulation);
  if (a.piv && b.piv) s.push_back(core::TargetSource::piv);
  return s;
}

std::string_view overlay_colour(core::TargetSource s) {
  return s == core::TargetSource::piv ? "#d62728" : "#1f77b4";
}

std::string_view overlay_tag(core::TargetSource s) {
  return s == core::TargetSource::piv ? "piv" : "simulation";
}

// The two lines of a curve: this run solid, the other dashed, in the source's colour. Columns x, x + 1 of
// this run and x + 2, x + 3 of the other; `positive`: rows with y <= 0 left out (a log axis).
std::string overlay_lines(const std::string& file, int x, core::TargetSource src, const std::string& what,
                          const OverlayRun& here, const OverlayRun& other, std::string_view style = "lines",
                          bool positive = false) {
  const auto y = [&](int c) {
    return positive ? fmt::format("(${0} > 0 ? ${0} : 1/0)", c) : fmt::format("{}", c);
  };
  return fmt::format(
      "'{0}' skip 1 using {1}:{2} with {3} lw 2 lc rgb '{4}' title '{5} {6}, {7}' noenhanced, "
      "'{0}' skip 1 using {8}:{9} with {3} lw 2 dt 2 lc rgb '{4}' title '{5} {6}, {10}' noenhanced, ",
      file, x, y(x + 1), style, overlay_colour(src), what, source_name(src), overlay_title(here.label), x + 2,
      y(x + 3), overlay_title(other.label));
}

void overlay_energy(const OverlayRun& here, const OverlayRun& other, core::Units::System units,
                    const fs::path& report_dir, const std::string& subdir, CaseFigures& out) {
  FigureFiles f(report_dir, subdir, "energy");
  f.figure.title = "E_T/E0 since the impact, both runs (paper Fig. 4)";
  std::vector<Column> cols;
  std::string plots, caption;
  int x = 1;
  for (const auto src : overlay_sources(*here.run, *other.run)) {
    const auto a = compare::energy_curve(*here.run, plot_spec(units, src));
    const auto b = compare::energy_curve(*other.run, plot_spec(units, src));
    const std::string tag(overlay_tag(src));
    cols.push_back({"t_" + tag + "_this", a.t});
    cols.push_back({"E_T_over_E0_" + tag + "_this", a.E_T});
    cols.push_back({"t_" + tag + "_other", b.t});
    cols.push_back({"E_T_over_E0_" + tag + "_other", b.E_T});
    plots += overlay_lines(f.stem + "_curves.csv", x, src, "E_T/E_0", here, other);
    x += 4;
    caption += fmt::format("{}: E0 = {} here, {} there ({}). ", source_name(src), g(a.E0), g(b.E0),
                           src == core::TargetSource::piv ? "m_disk cm²/s²" : "reduced units");
  }
  if (cols.empty()) {
    out.notes.push_back("E_T/E0: the two runs have no source in common (simulation or PIV)");
    return;
  }
  overlay_pad(cols);
  f.csv("curves", cols);
  plots.resize(plots.size() - 2);
  f.figure.caption =
      fmt::format("Solid: {}; dashed: {}. {}Time since each run's impact.", here.label, other.label, caption);
  out.figures.push_back(
      f.finish(fmt::format("set xlabel 't since the impact ({})'\nset ylabel 'E_T / E_0'\n"
                           "set key top right font ',9'\nplot {}\n",
                           time_unit(units), plots)));
}

void overlay_sigma(const OverlayRun& here, const OverlayRun& other, core::Units::System units,
                   const fs::path& report_dir, const std::string& subdir, CaseFigures& out) {
  FigureFiles f(report_dir, subdir, "sigma");
  f.figure.title = "Σ(t) = 1 − E_T/E0, log-log, both runs (paper Fig. 6)";
  std::vector<Column> cols;
  std::string plots;
  int x = 1;
  for (const auto src : overlay_sources(*here.run, *other.run)) {
    const auto a = compare::sigma_series(compare::energy_curve(*here.run, plot_spec(units, src)));
    const auto b = compare::sigma_series(compare::energy_curve(*other.run, plot_spec(units, src)));
    if (a.t.empty() && b.t.empty()) continue;
    const std::string tag(overlay_tag(src));
    cols.push_back({"t_" + tag + "_this", a.t});
    cols.push_back({"Sigma_" + tag + "_this", a.y});
    cols.push_back({"t_" + tag + "_other", b.t});
    cols.push_back({"Sigma_" + tag + "_other", b.y});
    plots += overlay_lines(f.stem + "_curves.csv", x, src, "Σ", here, other);
    x += 4;
  }
  if (cols.empty()) {
    out.notes.push_back("Σ(t): no row with Σ > 0 after the impact in either run");
    return;
  }
  overlay_pad(cols);
  f.csv("curves", cols);
  plots.resize(plots.size() - 2);
  f.figure.caption =
      fmt::format("Solid: {}; dashed: {}. Rows with Σ > 0 after each run's impact.", here.label, other.label);
  out.figures.push_back(
      f.finish(fmt::format("set logscale xy\nset format y '10^{{%L}}'\nset format x '10^{{%L}}'\n"
                           "set xlabel 't since the impact ({})'\nset ylabel 'Σ = 1 - E_T/E_0'\n"
                           "set key top left font ',9'\nplot {}\n",
                           time_unit(units), plots)));
}

void overlay_velocity(const OverlayRun& here, const OverlayRun& other, core::Units::System units, double time,
                      const fs::path& report_dir, const std::string& subdir, CaseFigures& out) {
  FigureFiles f(report_dir, subdir, fmt::format("velocity_t{}", g(time)));
  f.size = "1000,420";
  f.figure.title = fmt::format("P(v_x) at t = {} {} since the impact, both runs (paper Fig. 8)", g(time),
                               time_unit(units));
  std::vector<Column> cols;
  std::string plots, log_plots, caption;
  int x = 1;
  for (const auto src : overlay_sources(*here.run, *other.run)) {
    double ta = 0.0, tb = 0.0;
    fits::Samples a, b;
    try {
      a = compare::velocity_samples(*here.run, plot_spec(units, src), time, 'x', &ta);
      b = compare::velocity_samples(*other.run, plot_spec(units, src), time, 'x', &tb);
    } catch (const Error& e) {
      out.notes.push_back(fmt::format("P(v_x) {} at t = {}: {}", source_name(src), g(time), e.what()));
      continue;
    }
    if (a.v.size() < 2 || b.v.size() < 2) continue;
    double vmax = 0.0;
    for (const auto* s : {&a, &b})
      for (const double v : s->v)
        vmax = std::max(vmax, std::abs(v));
    if (!(vmax > 0.0)) continue;
    // Rice's rule on the smaller sample, 2 n^(1/3) bins, 8 to 40, symmetric about 0: one set of bins for both
    const double n = static_cast<double>(std::min(a.v.size(), b.v.size()));
    const auto bins = static_cast<std::size_t>(std::clamp(std::round(2.0 * std::cbrt(n)), 8.0, 40.0));
    const fits::Window range{-vmax, vmax * (1.0 + 1e-12)};
    const fits::Histogram ha = fits::histogram(a, bins, range), hb = fits::histogram(b, bins, range);
    std::vector<double> centres(bins);
    for (std::size_t k = 0; k < bins; ++k)
      centres[k] = 0.5 * (ha.edges[k] + ha.edges[k + 1]);
    const std::string tag(overlay_tag(src));
    cols.push_back({"vx_over_v0_" + tag + "_this", centres});
    cols.push_back({"density_" + tag + "_this", ha.density});
    cols.push_back({"vx_over_v0_" + tag + "_other", centres});
    cols.push_back({"density_" + tag + "_other", hb.density});
    plots += overlay_lines(f.stem + "_curves.csv", x, src, "P(v_x)", here, other, "histeps");
    log_plots += overlay_lines(f.stem + "_curves.csv", x, src, "P(v_x)", here, other, "histeps", true);
    x += 4;
    caption += fmt::format("{}: {} samples at t = {} here, {} at t = {} there; ", source_name(src),
                           a.v.size(), g(ta), b.v.size(), g(tb));
  }
  if (cols.empty()) return;
  overlay_pad(cols);
  f.csv("curves", cols);
  plots.resize(plots.size() - 2);
  log_plots.resize(log_plots.size() - 2);
  f.figure.caption = fmt::format(
      "Solid: {}; dashed: {}. {}v0 = each run's clusters' speed; densities over the same bins (they "
      "integrate to 1).",
      here.label, other.label, caption);
  out.figures.push_back(f.finish(fmt::format(
      "set multiplot layout 1,2\nset xlabel 'v_x / v_0'\nset ylabel 'P(v_x / v_0)'\nset key top right font "
      "',8'\nplot {}\nset logscale y\nset format y '10^{{%L}}'\nset key off\nplot {}\nunset multiplot\n",
      plots, log_plots)));
}

}  // namespace

CaseFigures write_overlay_figures(const OverlayRun& here, const OverlayRun& other, const fs::path& report_dir,
                                  const std::string& subdir) {
  CaseFigures out;
  if (!here.run || !other.run || !here.score || !other.score)
    throw InputError("write_overlay_figures: both runs and their scores are needed");
  if (!(here.run->sim || here.run->piv) || !(other.run->sim || other.run->piv)) {
    out.notes.push_back(
        "no energy curves in both runs (no trajectory.h5 nor piv.h5 in one of them, e.g. a [pairs] case): no "
        "curve overlays");
    return out;
  }
  const auto units = plot_units(*here.run, *here.score);
  const auto attempt = [&](std::string_view what, const auto& draw) {
    try {
      draw();
    } catch (const Error& e) {
      out.notes.push_back(fmt::format("{} of both runs: not drawn: {}", what, e.what()));
    }
  };
  attempt("E_T/E0", [&] { overlay_energy(here, other, units, report_dir, subdir, out); });
  attempt("Σ(t)", [&] { overlay_sigma(here, other, units, report_dir, subdir, out); });
  std::set<double> times;
  for (const auto& ts : here.score->targets) {
    const auto tk = ts.target.keys.find("time");
    if (tk == ts.target.keys.end() || ts.target.units != units || !ts.target.keys.count("component"))
      continue;
    if (const auto* t = std::get_if<double>(&tk->second.value)) times.insert(*t);
  }
  for (const double t : times)
    attempt("P(v_x)", [&] { overlay_velocity(here, other, units, t, report_dir, subdir, out); });
  if (times.empty())
    out.notes.push_back("P(v_x): the case has no velocity target (time, component): not drawn");
  return out;
}

}  // namespace gb::report
