// SPDX-License-Identifier: MIT
// The suite's figure of the four experiments' regime II (paper Fig. 7): E_T/E0 against t - t_jam on log-log
// axes, the films' mean with one standard deviation, the models' minimum-maximum band, and the group's joint
// gamma (compare's late_decay_gamma_joint) from where regime II starts.
#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <limits>
#include <string>
#include <vector>

#include "core/error.hpp"
#include "report/experiments_decay.hpp"
#include "report/figure_files.hpp"

namespace gb::report {

namespace fs = std::filesystem;
using detail::Curve;
using detail::FigureFiles;
using detail::films_and_models;
using detail::FilmsAndModels;
using detail::g;
using detail::interpolate;

namespace {

// The group's late_decay_gamma_joint target on `side`, or nullptr.
const compare::TargetScore* joint_target(const compare::CaseScore& group, const std::string& side) {
  for (const auto& ts : group.targets) {
    const std::string s = ts.target.side.empty() ? "model" : ts.target.side;
    if (ts.target.metric == "late_decay_gamma_joint" && s == side && std::isfinite(ts.score.measured.value)) {
      return &ts;
    }
  }
  return nullptr;
}

// E_T/E0 = 1 - Sigma against t - t_jam (t > t_jam).
Curve shifted(const std::vector<double>& t, const std::vector<double>& sigma, double t_jam) {
  Curve s;
  for (std::size_t i = 0; i < t.size(); ++i) {
    if (t[i] > t_jam && sigma[i] < 1.0) {
      s.t.push_back(t[i] - t_jam);
      s.y.push_back(1.0 - sigma[i]);
    }
  }
  return s;
}

}  // namespace

std::optional<Figure> write_experiments_decay_figure(const std::vector<ExperimentSigma>& curves,
                                                     const compare::CaseScore& group,
                                                     const fs::path& report_dir, const std::string& subdir) {
  const compare::TargetScore* film = joint_target(group, "experiment");
  const compare::TargetScore* model = joint_target(group, "model");
  if (film == nullptr || model == nullptr) return std::nullopt;
  std::vector<Curve> films, models;
  std::vector<double> film_edges, model_edges;
  std::string names;
  for (const auto& c : curves) {
    const double tj_film = detail::detail_of(*film, "t_jam_" + c.case_name);
    const double tj_model = detail::detail_of(*model, "t_jam_" + c.case_name);
    if (!std::isfinite(tj_film) || !std::isfinite(tj_model)) continue;  // not a member of the group
    films.push_back(shifted(c.t_film, c.sigma_film, tj_film));
    models.push_back(shifted(c.t_model, c.sigma_model, tj_model));
    film_edges.push_back(detail::detail_of(*film, "window_lo_" + c.case_name) - tj_film);
    model_edges.push_back(detail::detail_of(*model, "window_lo_" + c.case_name) - tj_model);
    names += (names.empty() ? "" : ", ") + c.case_name;
  }
  if (films.size() < 2) {
    throw InputError(
        fmt::format("experiments_decay: {} of the group {}'s members have curves: expected two or more",
                    films.size(), group.name));
  }
  for (std::size_t k = 0; k < films.size(); ++k) {
    if (films[k].t.empty() || models[k].t.empty())
      throw InputError("experiments_decay: a member's curve is empty");
  }
  const FilmsAndModels band = films_and_models(films, models, 0.01);  // from 10 ms after t_jam
  const auto& grid = band.t;
  const auto& mean = band.film_mean;
  if (grid.empty()) throw InputError("experiments_decay: the experiments' curves have no common time");
  FigureFiles f(report_dir, subdir, "experiments_decay");
  f.figure.title = fmt::format("E_T/E0 of the {} experiments against t − t_jam (paper Fig. 7)", films.size());
  const auto file = f.csv("mean", {{"t_minus_t_jam_s", grid},
                                   {"E_T_film_mean", mean},
                                   {"E_T_film_sd", band.film_sd},
                                   {"E_T_model_min", band.model_min},
                                   {"E_T_model_max", band.model_max}});
  // Each joint fit drawn through the films' mean (models' band centre) at the latest member's regime-II
  // start.
  const double film_start = *std::max_element(film_edges.begin(), film_edges.end());
  const double model_start = *std::max_element(model_edges.begin(), model_edges.end());
  const double film_anchor = interpolate(grid, mean, film_start);
  const double model_anchor = std::sqrt(interpolate(grid, band.model_min, model_start) *
                                        interpolate(grid, band.model_max, model_start));
  const double gf = film->score.measured.value, gm = model->score.measured.value;
  const auto line = [](double anchor, double start, double gamma) {
    return std::isfinite(anchor) && anchor > 0.0
               ? fmt::format("{} * (x / {})**(-{})", g(anchor), g(start), g(gamma))
               : std::string("NaN");
  };
  f.figure.caption = fmt::format(
      "{}: points, the films' mean E_T/E0 (PIV) with one standard deviation; band, the models' minimum to "
      "maximum "
      "(the paper's model from each film's measured state); lines, the joint regime-II fits from where the "
      "disks "
      "reach the plate's edges: film γ = {:.2f} ± {:.2f}, model γ = {:.2f} ± {:.2f} (the paper: 1.8 ± 0.2).",
      names, gf, film->score.measured.uncertainty, gm, model->score.measured.uncertainty);
  return f.finish(fmt::format(
      "set logscale xy\nset format y '10^{{%L}}'\nset xlabel 't − t_jam (s)'\nset ylabel 'E_T / E_0'\n"
      "set key bottom left\nfilm(x) = x >= {} ? {} : NaN\nmodel(x) = x >= {} ? {} : NaN\nset samples 200\n"
      "plot '{}' skip 1 using 1:4:5 with filledcurves lc rgb '#f4a6a6' title 'model: min-max', "
      "'{}' skip 1 using 1:2:3 with yerrorbars pt 7 ps 0.6 lc rgb 'black' title 'film: mean ± sd', "
      "film(x) with lines lw 2 lc rgb '#1f77b4' title sprintf('film: γ = %.2f', {}), "
      "model(x) with lines lw 2 dt 2 lc rgb '#d62728' title sprintf('model: γ = %.2f', {})\n",
      g(film_start), line(film_anchor, film_start, gf), g(model_start), line(model_anchor, model_start, gm),
      file, file, g(gf), g(gm)));
}

}  // namespace gb::report
