// SPDX-License-Identifier: MIT
// Internal to report/: the files of one figure (its CSVs, its gnuplot script, its image) and the small
// helpers the figure writers share (report/figures.cpp, decay.cpp, film.cpp). Not installed; not for other
// modules.
#pragma once

#include <cmath>
#include <filesystem>
#include <string>
#include <string_view>
#include <vector>

#include "compare/run_data.hpp"
#include "compare/scorecard.hpp"
#include "report/page.hpp"

namespace gb::report::detail {

inline constexpr double default_phi_j = 0.907;  // pi / sqrt(12), the paper's phi_J (Sec. IV D), as compare/

struct Column {
  std::string name;
  std::vector<double> values;
};

// A CSV of equal-length columns: one header line, then the numbers (10 significant digits). With `blocks`
// (row counts summing to the columns' length), the rows are split into gnuplot data blocks, two empty lines
// between blocks (`index k` in a script).
void write_csv(const std::filesystem::path& file, const std::vector<Column>& cols,
               const std::vector<std::size_t>& blocks = {});
void write_text(const std::filesystem::path& file, const std::string& text);

// The figure's files: REPORT_DIR/<subdir>/<stem>.{gp,png|gif} and the named CSVs beside them.
struct FigureFiles {
  std::filesystem::path dir;
  std::string subdir, stem;
  Figure figure;
  std::string size = "800,560";
  FigureFiles(const std::filesystem::path& report_dir, const std::string& sub, std::string name,
              std::string_view extension = "png");
  // Writes a CSV beside the figure; returns its file name (as the script refers to it).
  std::string csv(const std::string& suffix, const std::vector<Column>& cols,
                  const std::vector<std::size_t>& blocks = {});
  // Writes the script: the header (how to redraw), the terminal (pngcairo; for a .gif, gnuplot's gif
  // terminal animated, `gif_delay` hundredths of a second a frame, looping), then `body`.
  Figure finish(const std::string& body, int gif_delay = 10);
};

// The unit system the case's figures use: its targets' (they say which the paper's figure has), else the
// case's.
core::Units::System plot_units(const compare::RunData& run, const compare::CaseScore& score);
// A target of no metric, for compare's inputs (energy_curve, velocity_samples) in the given units.
core::TargetSpec plot_spec(core::Units::System units, core::TargetSource source);
std::string time_unit(core::Units::System u);  // "s" or "τ"
std::string_view source_name(core::TargetSource s);
std::vector<core::TargetSource> sources_of(const compare::RunData& run);
// The first target of the case of that metric, source and units with a finite value; nullptr when none.
const compare::TargetScore* find_target(const compare::CaseScore& score, std::string_view metric,
                                        core::TargetSource source, core::Units::System units);
double detail_of(const compare::TargetScore& ts, const std::string& name, double fallback = std::nan(""));
std::string g(double x);  // 10 significant digits, as the CSVs and scripts write numbers

// Linear interpolation of (t, y) at x (t sorted); NaN outside [t.front(), t.back()].
double interpolate(const std::vector<double>& t, const std::vector<double>& y, double x);

// The experiments' curves on one clock (paper Figs. 6(a) and 7): on log-spaced times t0 10^(k/20) up to the
// shortest curve's end, the films' mean with its sample standard deviation and the models' minimum and maximum
// (each curve interpolated linearly), at the times where at least one film and one model have a value.
struct Curve {
  std::vector<double> t, y;
};
struct FilmsAndModels {
  std::vector<double> t, film_mean, film_sd, model_min, model_max;
};
FilmsAndModels films_and_models(const std::vector<Curve>& films, const std::vector<Curve>& models, double t0);

}  // namespace gb::report::detail
