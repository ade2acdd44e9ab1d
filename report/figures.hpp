// SPDX-License-Identifier: MIT
// The report's figures (docs/report.md): for each, the data as CSV and a gnuplot script that draws them,
// written side by side in one folder of the report, so that a reader can redraw or restyle any figure with
// `gnuplot NAME.gp` in that folder. The curves are those the metrics read (compare/inputs.hpp): E_T/E0 and
// Sigma since the impact, velocities over v0, pairs.csv; the fitted lines are the scorecard's.
#pragma once

#include <filesystem>
#include <string>
#include <vector>

#include "compare/run_data.hpp"
#include "compare/scorecard.hpp"
#include "report/page.hpp"

namespace gb::report {

struct CaseFigures {
  std::vector<Figure> figures;     // written (CSV + script), not yet drawn
  std::vector<std::string> notes;  // a figure the case's data cannot give, and why
};

// Writes the data and scripts of a case's figures into REPORT_DIR/<subdir>/ (Figure paths relative to
// REPORT_DIR):
//   energy     E_T/E0, E_R/E0 against t since the impact, simulation and PIV (paper Fig. 4)
//   sigma      Sigma = 1 - E_T/E0, log-log, the scorecard's sigma_exponent fit over its window, Eq. (4) (Fig.
//   6) velocity_t<T>  P(v_x), P(v_y) over v0 at each time of the case's velocity targets, linear and
//   log-linear,
//              with the maximum-likelihood exponential and Gaussian fits of fits::fit_tail (Fig. 8)
//   pairs      E_f/E_i of each collision of a [pairs] case against the paper's 0.1-0.6 (Sec. IV A)
// Times are in the units of the case's targets (s for a physical case, tau for a reduced one).
CaseFigures write_case_figures(const compare::RunData& run, const compare::CaseScore& score,
                               const std::filesystem::path& report_dir, const std::string& subdir);

// One jamming-front case collapsed: Sigma against v0 t / a (reduced), with its Eq. (4) constants.
struct CollapseCurve {
  std::string case_name;
  std::vector<double> x;      // v0 t / a
  std::vector<double> sigma;  // 1 - E_T/E0
  double phi0 = 0.0, phi_j = 0.0;
};

// The curve of a case that has a simulated sigma_prefactor_ratio target (its a, v0, phi0 from the scorecard's
// details); false when the case has none or its data cannot give it.
bool collapse_curve(const compare::RunData& run, const compare::CaseScore& score, CollapseCurve& out);

// The suite's figure of the jamming-front cases on Sigma against v0 t/a, with Eq. (4) for each case's phi0,
// written into REPORT_DIR/<subdir>/collapse.{gp,png} and collapse_<case>.csv.
Figure write_collapse_figure(const std::vector<CollapseCurve>& curves,
                             const std::filesystem::path& report_dir, const std::string& subdir);

// Runs `gnuplot` on each figure's script in its folder, `jobs` at a time. Returns one message per figure that
// was not drawn (gnuplot failed, or left no valid PNG), with gnuplot's own output.
std::vector<std::string> draw_figures(const std::filesystem::path& report_dir,
                                      const std::vector<Figure>& figures, int jobs,
                                      const std::string& gnuplot = "gnuplot");

// True when FILE starts with the PNG signature and an IHDR chunk of a nonzero size (width, height when
// given).
bool is_png(const std::filesystem::path& file, int* width = nullptr, int* height = nullptr);

}  // namespace gb::report
