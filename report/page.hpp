// SPDX-License-Identifier: MIT
// The report's page model: what a scorecard yields (the summary, the target tables failing first, one section
// per case with its figures) and the HTML it is written as (docs/report.md). No plotting here: a Figure names
// the files that report/figures.cpp wrote and gnuplot drew.
#pragma once

#include <optional>
#include <string>
#include <vector>

#include "compare/scorecard.hpp"

namespace gb::report {

// One target of a scorecard, formatted for a table.
struct TargetRow {
  std::string case_name;
  std::string variant;
  int index = 0;  // 1-based, as in the scorecard
  std::string metric;
  std::string source;    // simulation | piv
  std::string value;     // "0.0812 ± 0.004", or "—" when not finite
  std::string expected;  // "1.5", "[0.05, 0.2]", "[-inf, 0]"
  std::string tolerance;
  std::string z;
  compare::Status status = compare::Status::error;
  std::string note;    // the error, or the known finding's reason
  std::string method;  // how the uncertainty was obtained
};

// 0 for the statuses that fail the gate, 1 known findings, 2 passes: the order of the tables.
int status_rank(compare::Status s);

// The rows of a case, or of every case, ordered by status_rank (stable: the case's order within a rank).
std::vector<TargetRow> target_rows(const compare::CaseScore& c);
std::vector<TargetRow> target_rows(const compare::Scorecard& card);

// A figure: an image drawn by gnuplot from its script, with the data files it plots, all in one folder of the
// report. Paths are relative to the report's folder (index.html's).
struct Figure {
  std::string png;                // "default/energy.png"
  std::string script;             // "default/energy.gp"
  std::vector<std::string> data;  // "default/energy_simulation.csv", ...
  std::string title;
  std::string caption;
};

struct CaseSection {
  compare::CaseScore score;  // the case as the scorecard has it (name, variant, model, times, error)
  std::vector<TargetRow> rows;
  std::vector<Figure> figures;
  std::vector<std::string> notes;  // what could not be drawn, and why
};

// A target present in two scorecards (the same case, variant, target number, metric and source: the pairing
// of compare::check_baseline, with the source too), for `granbench report DIR --against OTHER`.
struct ChangeRow {
  std::string case_name, variant, metric, source;
  int index = 0;                                // 1-based
  double value = 0.0, uncertainty = 0.0;        // this run
  double other = 0.0, other_uncertainty = 0.0;  // the run it is compared against
  double change = 0.0;                          // value - other
  // |change| / sqrt(u^2 + u_other^2) (NaN when an uncertainty is not finite; inf when one value is not
  // finite and the other is)
  double significance = 0.0;
  compare::Status status = compare::Status::error, other_status = compare::Status::error;
};

// The curves of a case of both runs overlaid (report/overlay.hpp), or why there are none.
struct CaseOverlay {
  std::string case_name, variant;
  std::vector<Figure> figures;
  std::vector<std::string> notes;
};

struct Comparison {
  std::string against;  // the other suite folder, as given
  compare::Provenance other;
  // Largest |change| / uncertainty first: a value that appeared or vanished (inf), then the finite ones,
  // then those without an uncertainty, then those not finite in both; ties in the scorecard's order.
  std::vector<ChangeRow> rows;
  std::vector<std::string> only_here, only_there;  // "case (variant) target N metric source"
  // One per case of this run: both runs' curves overlaid, or the reason there are none (the case is not in
  // the other run, or its run folder is not there).
  std::vector<CaseOverlay> overlays;
  std::vector<std::string> overlay_notes;  // for all cases (OTHER is a lone scorecard.json)
};

// The targets of `card` that `other` also has, with both values and the change, sorted as above.
Comparison compare_scorecards(const compare::Scorecard& card, const compare::Scorecard& other,
                              std::string against);

struct Page {
  compare::Provenance provenance;
  compare::Tally tally;
  std::string suite_dir;        // as given
  std::vector<TargetRow> rows;  // every target, failing first
  std::vector<CaseSection> cases;
  std::vector<Figure> suite_figures;
  std::vector<std::string> suite_notes;
  std::optional<Comparison> comparison;  // --against: the second scorecard, after the failing targets
};

// The page's sections and tables for a scorecard, without figures (report/report.cpp adds them).
Page make_page(const compare::Scorecard& card, std::string suite_dir);

// "0.0812", "1.2e-13", "inf": numbers as the tables show them (4 significant digits).
std::string format_number(double x);

// The page as one HTML5 document: inline CSS, no script, images and links relative to its folder.
std::string render_html(const Page& page);

// Text escaped for HTML (&, <, >, ").
std::string escape_html(std::string_view text);

}  // namespace gb::report
