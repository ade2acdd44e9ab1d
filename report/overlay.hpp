// SPDX-License-Identifier: MIT
// `granbench report DIR --against OTHER`: per case present in both runs, the curves of both overlaid
// (docs/report.md, "Changes against another run"): E_T/E0 since the impact (paper Fig. 4), Sigma = 1 - E_T/E0
// log-log (Fig. 6) and P(v_x/v0) at each time of the case's velocity targets (Fig. 8); this run solid, the
// other dashed, each labelled with its run's commit. The curves are compare's (compare/inputs.hpp), exactly
// those the metrics score, in the units of this run's targets.
#pragma once

#include <filesystem>
#include <string>

#include "compare/run_data.hpp"
#include "compare/scorecard.hpp"
#include "report/figures.hpp"

namespace gb::report {

// One side of an overlay: a run as loaded, its case in its scorecard, and the label its curves carry.
struct OverlayRun {
  const compare::RunData* run = nullptr;
  const compare::CaseScore* score = nullptr;
  std::string label;  // "this run (abc1234)"
};

// "<what> (<commit>)": the run's commit (12 characters), else its code version, else `what` alone.
std::string run_label(const std::string& what, const compare::Provenance& p);

// Writes REPORT_DIR/<subdir>/{energy,sigma,velocity_t<T>}.{gp,csv} (Figure paths relative to REPORT_DIR)
// for the sources (simulation, PIV) both runs have. Each figure has one CSV, `<figure>_curves.csv`, with both
// runs' columns side by side (`..._this`, `..._other`; the shorter padded with nan, which gnuplot skips).
// P(v_x) of both runs uses the same bins: 2 n^{1/3} (8 to 40, n the smaller sample), symmetric about 0 over
// the larger |v_x|. Times: the velocity targets of this run's case (`time` and `component` keys), in its
// target units. What cannot be drawn is a note.
CaseFigures write_overlay_figures(const OverlayRun& here, const OverlayRun& other,
                                  const std::filesystem::path& report_dir, const std::string& subdir);

}  // namespace gb::report
