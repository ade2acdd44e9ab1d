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
//   decay      E_T/E0 against t - t_jam, log-log, the late_decay_gamma fit, its band and the paper's gamma =
//              1.8 +- 0.2 (Fig. 7)
//   frame      one frame, disks coloured by |v|/v0, the PIV vectors over it, at half of t_jam (Fig. 5)
//   animation  the frames as an animated GIF coloured by |v|/v0 (at most 40 frames)
//   pairs      E_f/E_i of each collision of a [pairs] case against the paper's 0.1-0.6 (Sec. IV A)
// Times are in the units of the case's targets (s for a physical case, tau for a reduced one).
CaseFigures write_case_figures(const compare::RunData& run, const compare::CaseScore& score,
                               const std::filesystem::path& report_dir, const std::string& subdir);

// Fig. 7's fit of one source: compare's late_decay_gamma, E_T/E0 = K (t - t_jam)^{-gamma}, from the
// scorecard's target of that source and units when the case has one, else evaluated on the run here (a target
// of no case, checked by compare::check_target). Times in the target units.
struct DecayFit {
  core::TargetSource source = core::TargetSource::simulation;
  std::vector<double> dt, e;  // t - t_jam > 0 and E_T/E0 > 0: the rows the metric fits
  double t_jam = 0.0, t_jam_uncertainty = 0.0;
  double gamma = 0.0, gamma_uncertainty = 0.0;
  double window_lo = 0.0, window_hi = 0.0;  // the fit's window, t - t_jam
  double prefactor = 0.0;                   // K: ln K = mean(ln E + gamma ln(t - t_jam)) over the window
  int target = 0;                           // 1-based target of the scorecard; 0: evaluated for the figure
  std::string method;                       // the metric's uncertainty method
};
// Throws InputError with the metric's reason when there is no late regime (t_jam not found, fewer than 3 rows
// after it).
DecayFit decay_fit(const compare::RunData& run, const compare::CaseScore& score, core::TargetSource source,
                   core::Units::System units);
void decay_figure(const compare::RunData& run, const compare::CaseScore& score, core::Units::System units,
                  const std::filesystem::path& report_dir, const std::string& subdir, CaseFigures& out);

// t_jam of the simulation (target units, since the impact): a t_jam target's value, else the t_jam in the
// details of an energy_after_jam or late_decay_gamma target, else compare's t_jam metric on the run; NaN when
// the data show no end of the fast loss.
double case_t_jam(const compare::RunData& run, const compare::CaseScore& score, core::Units::System units);

// The valid PIV windows of the pair of piv.h5 nearest `time_s` (s): their centres (cm, /grid/x and /grid/y)
// and velocities (cm/s), the windows compare scores (mass > 0, finite, flag 0).
struct PivVectors {
  std::size_t pair = 0;
  double t = 0.0;     // s, the pair's midpoint
  double step = 0.0;  // cm, the grid's spacing
  std::vector<double> x, y, u, v;
  std::vector<std::size_t> col, row;  // the window's column and row in /grid
};
PivVectors piv_vectors(const compare::PivData& piv, double time_s);
// The same from a piv.h5 file (compare::read_piv).
PivVectors read_piv_vectors(const std::filesystem::path& file, double time_s);

// Fig. 5 ("frame": disks coloured by |v|/v0 at half of t_jam since the impact — t_jam as case_t_jam gives
// it, NaN: half-way through the frames —, the PIV vectors of the nearest pair over them) and the animation
// ("animation.gif"), for a run with frames.
void film_figures(const compare::RunData& run, core::Units::System units, double t_jam,
                  const std::filesystem::path& report_dir, const std::string& subdir, CaseFigures& out);

// One jamming-front case collapsed: Sigma against v0 t / a (reduced), with its Eq. (4) constants.
struct CollapseCurve {
  std::string case_name;
  std::vector<double> x;      // v0 t / a
  std::vector<double> sigma;  // 1 - E_T/E0
  double phi0 = 0.0, phi_j = 0.0;
};

// Fig. 6(a): Sigma(t) of the experiments averaged. Per experiment case of the suite, the film's Sigma (its
// experiment side, PIV) and the model's (its model side, simulation), in s since each one's impact.
struct ExperimentSigma {
  std::string case_name;
  std::vector<double> t_film, sigma_film;    // s, 1 - E_T/E0
  std::vector<double> t_model, sigma_model;  // s
};
// False when the run is not an experiment or a side's curve cannot be read.
bool experiment_sigma(const compare::RunData& run, const std::string& case_name, ExperimentSigma& out);
// On log-spaced times from 5 ms to the shortest curve's end: the films' mean Sigma with one standard
// deviation as error bars, and the models' minimum-maximum band (the paper's Fig. 6(a) draws the same),
// written into REPORT_DIR/<subdir>/experiments_sigma.{gp,png,csv}.
Figure write_experiments_sigma_figure(const std::vector<ExperimentSigma>& curves,
                                      const std::filesystem::path& report_dir, const std::string& subdir);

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

// The number of images of a GIF (GIF87a/89a, walked block by block to its trailer), its size when given; -1
// when FILE is not a complete GIF.
int gif_frames(const std::filesystem::path& file, int* width = nullptr, int* height = nullptr);
// A drawn figure: a GIF of at least one image for a .gif, else a PNG (is_png).
bool is_image(const std::filesystem::path& file);

// True when FILE starts with the PNG signature and an IHDR chunk of a nonzero size (width, height when
// given).
bool is_png(const std::filesystem::path& file, int* width = nullptr, int* height = nullptr);

}  // namespace gb::report
