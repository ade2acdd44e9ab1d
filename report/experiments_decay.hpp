// SPDX-License-Identifier: MIT
// The suite's figure of the experiments' regime II (paper Fig. 7), drawn when a group of them has scored its
// joint gamma (compare's late_decay_gamma_joint on the film and the model).
#pragma once

#include <filesystem>
#include <optional>
#include <string>
#include <vector>

#include "compare/scorecard.hpp"
#include "report/figures.hpp"

namespace gb::report {

// E_T/E0 against t - t_jam (each member's t_jam from the group's details) on log-spaced times from 10 ms to
// the shortest curve's end: the films' mean with one standard deviation, the models' minimum-maximum band,
// and the two joint fits from the latest member's regime-II start, into
// REPORT_DIR/<subdir>/experiments_decay.{gp,png} and experiments_decay_mean.csv. nullopt when the group has
// no joint gamma on both the film and the model.
std::optional<Figure> write_experiments_decay_figure(const std::vector<ExperimentSigma>& curves,
                                                     const compare::CaseScore& group,
                                                     const std::filesystem::path& report_dir,
                                                     const std::string& subdir);

}  // namespace gb::report
