// SPDX-License-Identifier: MIT
// `granbench report SUITE_DIR`: the suite's scorecard and run folders as one self-contained folder,
// SUITE_DIR/report/ (docs/report.md): index.html, and one folder per case with its figures, each figure's
// data as CSV and the gnuplot script that drew it. Opens offline; no script in the page.
#pragma once

#include <filesystem>
#include <string>
#include <vector>

#include "report/page.hpp"

namespace gb::report {

struct ReportOptions {
  std::filesystem::path suite_dir;  // holds scorecard.json and one run folder per case (granbench suite)
  std::filesystem::path out;        // default SUITE_DIR/report
  int jobs = 0;                     // gnuplot processes at once; 0: one per core
  std::string gnuplot = "gnuplot";  // the command that draws the figures
  // --against: a second suite folder (or its scorecard.json) whose targets are shown beside these
  std::filesystem::path against;
  // --bench: scripts/bench.sh's results.tsv, drawn as the suite's speed chart. Empty: SUITE_DIR/../bench/
  // results.tsv when it exists (where `make bench` keeps it beside run/suite and run/full).
  std::filesystem::path bench;
};

struct ReportResult {
  std::filesystem::path index;      // OUT/index.html
  Page page;                        // what it shows
  std::vector<std::string> errors;  // figures that were not drawn (the page says so too)
  double seconds = 0.0;             // wall time
};

// Throws InputError when SUITE_DIR has no scorecard.json (naming it) or the scorecard does not parse, or when
// OUT exists, is not empty and is not a report (it is replaced only when it holds an index.html), or when
// `against` is given and has no scorecard.json or it does not parse, or when `bench` is given and cannot be
// read (naming it; nothing is written then).
ReportResult write_report(const ReportOptions& options);

// The run folder of a case of the scorecard: SUITE_DIR/<name> when it exists, else the scorecard's run_dir
// (as written, then relative to SUITE_DIR), else SUITE_DIR itself when it is a run folder (granbench
// pipeline). Empty when none exists.
std::filesystem::path find_run_dir(const std::filesystem::path& suite_dir, const compare::CaseScore& c);

}  // namespace gb::report
