// SPDX-License-Identifier: MIT
// granbench report SUITE_DIR [--out DIR] [--jobs N] [--against OTHER] [--bench RESULTS_TSV]: the suite's
// results as a page (docs/report.md) -> SUITE_DIR/report/index.html. Exit status: 0 written; 2 bad input (no
// scorecard.json, an OUT that is not a report); 3 a figure could not be drawn (gnuplot missing or failed; the
// page is still written, saying so).
#include <fmt/core.h>

#include <memory>

#include "app/commands.hpp"
#include "report/report.hpp"

namespace gb::app {

void add_report_command(CLI::App& app, int& status) {
  auto* cmd = app.add_subcommand(
      "report", "The suite's results as a page with the paper's figures -> SUITE_DIR/report/");
  struct Args {
    std::string suite_dir, out, gnuplot = "gnuplot", against, bench;
    int jobs = 0;
  };
  auto a = std::make_shared<Args>();
  cmd->add_option("suite_dir", a->suite_dir, "a folder written by granbench suite, gate or pipeline")
      ->required();
  cmd->add_option("--out", a->out, "the report's folder (default: SUITE_DIR/report)");
  cmd->add_option("--jobs", a->jobs, "figures drawn at once (default: one per core)");
  cmd->add_option("--gnuplot", a->gnuplot, "the gnuplot command")->capture_default_str();
  cmd->add_option("--against", a->against,
                  "a second suite folder (or scorecard.json): every target in both, with the change, largest "
                  "first");
  cmd->add_option("--bench", a->bench,
                  "scripts/bench.sh's results.tsv, drawn as the speed chart (default: "
                  "SUITE_DIR/../bench/results.tsv when it exists)");
  cmd->callback([a, &status] {
    report::ReportOptions o;
    o.suite_dir = a->suite_dir;
    o.out = a->out;
    o.jobs = a->jobs;
    o.gnuplot = a->gnuplot;
    o.against = a->against;
    o.bench = a->bench;
    const auto r = report::write_report(o);
    std::size_t figures = r.page.suite_figures.size();
    for (const auto& c : r.page.cases)
      figures += c.figures.size();
    for (const auto& e : r.errors)
      fmt::print(stderr, "granbench: report: figure not drawn: {}\n", e);
    fmt::print("report: {}  ({} figures, {:.1f} s)\n", r.index.string(), figures, r.seconds);
    if (r.page.comparison) {
      const auto& c = *r.page.comparison;
      std::size_t overlays = 0;
      for (const auto& ov : c.overlays)
        overlays += ov.figures.size();
      fmt::print("against {}: {} targets in both, {} only here, {} only there; {} curve overlays\n",
                 c.against, c.rows.size(), c.only_here.size(), c.only_there.size(), overlays);
    }
    status = r.errors.empty() ? 0 : 3;
  });
}

}  // namespace gb::app
