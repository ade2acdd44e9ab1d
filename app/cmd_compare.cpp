// SPDX-License-Identifier: MIT
// The comparison commands (docs/compare.md):
//   granbench pipeline CASE.toml --out DIR [--variant V] [--threads T] [--set K=V ...]   one case: run, film,
//   score granbench score RUN_DIR [--case CASE.toml] [--variant V]                            score an
//   existing run granbench suite CASES... --out DIR [--jobs N] [--variant ci|full] [--set K=V ...]   many
//   cases, in parallel granbench gate  CASES... --out DIR [...] [--baseline FILE [--update-baseline]] suite +
//   exit 1 on failure
// Exit status: 0 all targets pass or fail as recorded; 1 a target fails, passes unexpectedly or cannot be
// evaluated, or a metric drifted from the baseline (gate); 2 bad input; 3 numerical failure; 130 interrupted.
#include <fmt/core.h>

#include <filesystem>
#include <memory>
#include <optional>

#include "app/commands.hpp"
#include "app/interrupt.hpp"
#include "app/suite_mpi.hpp"
#include "compare/scorecard.hpp"
#include "core/error.hpp"
#include "pipeline/pipeline.hpp"
#include "pipeline/process.hpp"
#include "pipeline/suite.hpp"
#include "report/report.hpp"

namespace gb::app {

namespace {

std::filesystem::path self_executable() {
  std::error_code ec;
  auto p = std::filesystem::read_symlink("/proc/self/exe", ec);
  if (ec) throw IoError("cannot find the granbench executable (/proc/self/exe)");
  return p;
}

std::string command_line(int argc, char** argv) {
  std::string s;
  for (int i = 0; i < argc; ++i)
    s += (i ? " " : "") + std::string(argv[i]);
  return s;
}

int gate_status(const compare::Scorecard& card) {
  return compare::tally(card).gate_failures() > 0 ? 1 : 0;
}

struct SuiteArgs {
  std::vector<std::string> cases;
  std::string out = "run/suite";
  int jobs = 0;
  int threads = 0;
  std::string variant = "ci";
  std::vector<std::string> set;
  std::string baseline;
  bool update_baseline = false;
  bool quiet = false;
  bool no_report = false;
  bool rerun = false;
  bool native_only = false;
  std::string side_engine = "native";
  std::vector<std::string> emit_batch;  // suite only: KIND DIR
  std::string gather;                   // suite only: DIR
};

void add_suite_options(CLI::App* cmd, SuiteArgs& a) {
  cmd->add_option("cases", a.cases, "case files, or folders searched for case.toml");
  cmd->add_option("--out", a.out, "output folder: DIR/<case>/..., DIR/scorecard.json")->capture_default_str();
  cmd->add_option("--jobs", a.jobs, "cases at once (default: one per core); threads per case = cores / jobs");
  cmd->add_option("--threads", a.threads,
                  "threads per case (default: cores / jobs); results are bit-identical for a given count");
  cmd->add_option("--variant", a.variant, "ci (the cheap variants) or full; cases without it run as written")
      ->capture_default_str();
  cmd->add_option("--set", a.set, "override a key of every case, e.g. model.A=0.5 (repeatable)");
  cmd->add_flag("--quiet", a.quiet, "no progress lines");
  cmd->add_flag("--no-report", a.no_report, "do not write DIR/report/index.html (granbench report)");
  cmd->add_flag(
      "--rerun", a.rerun,
      "run every case again (default: reuse a case's result in DIR when neither it nor the code changed)");
  cmd->add_flag("--native-only", a.native_only,
                "do not run other engines: targets against = \"lammps\" score skipped");
  cmd->add_option("--side-engine", a.side_engine,
                  "the engine of the experiment cases' model sides (lammps: docs/lammps.md)")
      ->check(CLI::IsMember({"native", "lammps"}))
      ->capture_default_str();
}

pipeline::SuiteOptions suite_options(const SuiteArgs& a) {
  if (a.cases.empty()) throw InputError("no cases given: expected case files or folders (CASES...)");
  pipeline::SuiteOptions o;
  std::vector<std::filesystem::path> inputs(a.cases.begin(), a.cases.end());
  o.cases = pipeline::find_cases(inputs);
  o.groups = pipeline::find_groups(inputs);
  o.out = a.out;
  o.jobs = a.jobs;
  o.threads = a.threads;
  o.resume = !a.rerun;
  o.variant = a.variant;
  o.set = a.set;
  o.native_only = a.native_only;
  o.side_engine = a.side_engine;
  o.executable = self_executable();
  o.stop = &catch_interrupts();
  if (!a.quiet) o.progress = [](const std::string& line) { fmt::print(stderr, "  {}\n", line); };
  return o;
}

// The suite's scorecard: provenance, DIR/scorecard.json, the table, the report page.
void finish_suite(pipeline::SuiteResult& r, const std::filesystem::path& out, bool no_report,
                  const std::string& command) {
  r.card.provenance = [&] {
    auto p = compare::make_provenance(command);
    p.jobs = r.card.provenance.jobs;
    p.wall_time_s = r.card.provenance.wall_time_s;
    return p;
  }();
  compare::write_scorecard(out / "scorecard.json", r.card);
  fmt::print("\n{}", compare::format_table(r.card));
  fmt::print("scorecard: {}  ({:.1f} s, {} jobs)\n", (out / "scorecard.json").string(),
             r.card.provenance.wall_time_s, r.card.provenance.jobs);
  if (!no_report) {
    // The page is a view of the scorecard: a figure that cannot be drawn is reported, and never changes the
    // verdict.
    try {
      report::ReportOptions ro;
      ro.suite_dir = out;
      const auto page = report::write_report(ro);
      fmt::print("report: {}{}\n", page.index.string(),
                 page.errors.empty()
                     ? ""
                     : fmt::format(" ({} figures not drawn: see the page)", page.errors.size()));
    } catch (const Error& e) {
      fmt::print(stderr, "report: not written: {}\n", e.what());
    }
  }
}

// Runs the suite (over the MPI ranks under mpirun, app/suite_mpi.hpp); prints the table; returns the
// scorecard (written to DIR/scorecard.json). nullopt on the ranks other than 0, which leave all that to it.
std::optional<compare::Scorecard> run_suite_command(const SuiteArgs& a, const std::string& command,
                                                    bool& interrupted) {
  const auto o = suite_options(a);
  const auto ranks = launched_ranks();
  pipeline::SuiteResult r;
#ifdef GB_HAVE_MPI
  if (ranks.size > 1) {
    auto m = run_suite_mpi(o);
    if (m.rank != 0) return std::nullopt;
    r = std::move(m.result);
  } else {
    r = pipeline::run_suite(o);
  }
#else
  if (ranks.rank > 0) {
    fmt::print(stderr, "suite: rank {} of {}: this granbench was built without MPI; rank 0 runs the suite\n",
               ranks.rank, ranks.size);
    return std::nullopt;
  }
  r = pipeline::run_suite(o);
#endif
  finish_suite(r, o.out, a.no_report, command);
  interrupted = r.interrupted;
  return r.card;
}

}  // namespace

void add_compare_commands(CLI::App& app, int& status, int argc, char** argv) {
  const std::string command = command_line(argc, argv);

  {
    auto* cmd =
        app.add_subcommand("pipeline", "One case through its chain (run, film, PIV) and scored -> DIR");
    struct Args {
      std::string case_file, out, variant = "full";
      int threads = 0;
      bool fallback = false;
      bool native_only = false;
      std::string side_engine = "native";
      std::vector<std::string> set;
    };
    auto a = std::make_shared<Args>();
    cmd->add_option("case", a->case_file, "case.toml")->required();
    cmd->add_option("--out", a->out, "run folder (default: run/<case name>)");
    cmd->add_option("--variant", a->variant, "full, or a [variants.<name>] of the case")
        ->capture_default_str();
    cmd->add_flag("--fallback-to-full", a->fallback, "run the case as written when it has no such variant");
    cmd->add_option("--threads", a->threads, "threads of the simulation (default: the case's run.threads)");
    cmd->add_option("--set", a->set, "override a key, e.g. model.A=0.5 (repeatable)");
    cmd->add_flag("--native-only", a->native_only,
                  "do not run other engines: targets against = \"lammps\" score skipped");
    cmd->add_option("--side-engine", a->side_engine,
                    "an experiment case: the engine of its model sides (lammps: docs/lammps.md)")
        ->check(CLI::IsMember({"native", "lammps"}))
        ->capture_default_str();
    cmd->callback([a, command, &status] {
      core::CaseOptions co{a->variant, a->fallback, a->set, {}};
      const auto c = core::load_case(a->case_file, co);
      const std::filesystem::path out =
          a->out.empty() ? std::filesystem::path("run") / c.name : std::filesystem::path(a->out);
      pipeline::PipelineControl control;
      control.threads = a->threads;
      control.stop = &catch_interrupts();
      control.log = [](const std::string& line) { fmt::print("  {}\n", line); };
      control.executable = self_executable();
      control.case_options = co;
      control.native_only = a->native_only;
      control.side_engine = a->side_engine;
      auto r = pipeline::run_pipeline(c, out, control);
      compare::Scorecard card;
      card.provenance = compare::make_provenance(command);
      card.provenance.wall_time_s = r.score.wall_time_s;
      r.score.interrupted = r.interrupted;
      card.cases.push_back(r.score);
      compare::write_scorecard(out / "scorecard.json", card);
      fmt::print("{}", compare::format_table(card));
      status = r.interrupted ? 130 : gate_status(card);
    });
  }

  {
    auto* cmd = app.add_subcommand("score", "Score an existing run folder -> RUN_DIR/scorecard.json");
    struct Args {
      std::string run_dir, case_file, group_file, variant = "full";
    };
    auto a = std::make_shared<Args>();
    cmd->add_option("run_dir", a->run_dir, "a folder written by granbench run or pipeline")->required();
    cmd->add_option(
        "--group", a->group_file,
        "score a group file (group.toml) on its members' folders in RUN_DIR (a suite's folder) -> "
        "RUN_DIR/<group>/scorecard.json");
    cmd->add_option("--case", a->case_file,
                    "score against this case file (default: the case the run echoed)");
    cmd->add_option("--variant", a->variant, "with --case: the variant whose targets apply")
        ->capture_default_str();
    cmd->callback([a, command, &status] {
      if (!a->group_file.empty()) {
        if (!a->case_file.empty()) throw InputError("score: --group and --case: give one");
        const core::Group g = core::load_group(a->group_file, a->variant);
        compare::check_targets(g);
        compare::Scorecard card;
        card.provenance = compare::make_provenance(command);
        card.cases.push_back(pipeline::score_group_folders(g, a->run_dir, command));
        const auto file = std::filesystem::path(a->run_dir) / g.name / "scorecard.json";
        fmt::print("{}scorecard: {}\n", compare::format_table(card), file.string());
        status = gate_status(card);
        return;
      }
      std::optional<std::filesystem::path> case_file;
      if (!a->case_file.empty()) case_file = a->case_file;
      core::CaseOptions co;
      co.variant = a->variant;
      co.fallback_to_full = true;
      compare::Scorecard card;
      card.provenance = compare::make_provenance(command);
      card.cases.push_back(pipeline::score_folder(a->run_dir, case_file, co));
      const auto file = std::filesystem::path(a->run_dir) / "scorecard.json";
      compare::write_scorecard(file, card);
      fmt::print("{}scorecard: {}\n", compare::format_table(card), file.string());
      status = gate_status(card);
    });
  }

  {
    auto* cmd = app.add_subcommand("suite", "Run, film, measure and score many cases -> DIR/scorecard.json");
    auto a = std::make_shared<SuiteArgs>();
    add_suite_options(cmd, *a);
    auto* emit =
        cmd->add_option("--emit-batch", a->emit_batch,
                        "write the suite as batch jobs into DIR (KIND slurm: a Slurm array "
                        "script, shell: a script running the cases one after the other), run nothing")
            ->expected(2)
            ->type_name("KIND DIR");
    cmd->add_option("--gather", a->gather,
                    "gather the scorecards the batch jobs wrote in DIR into DIR/scorecard.json")
        ->type_name("DIR")
        ->excludes(emit);
    cmd->callback([a, command, &status] {
      if (!a->emit_batch.empty()) {
        const std::string& kind = a->emit_batch[0];
        if (kind != "slurm" && kind != "shell")
          throw InputError(fmt::format("suite: --emit-batch {}: expected slurm or shell", kind));
        auto o = suite_options(*a);
        o.out = a->emit_batch[1];
        const auto files = pipeline::emit_batch(
            o, kind == "slurm" ? pipeline::BatchKind::slurm : pipeline::BatchKind::shell);
        fmt::print("{} job{}: {}\n{}", files.jobs, files.jobs == 1 ? "" : "s", files.script.string(),
                   pipeline::file_text(files.readme));
        status = 0;
        return;
      }
      if (!a->gather.empty()) {
        if (!a->cases.empty())
          throw InputError("suite: --gather DIR reads its cases from DIR/batch.json: give no CASES");
        auto r = pipeline::gather_suite(a->gather);
        finish_suite(r, a->gather, a->no_report, command);
        status = 0;
        return;
      }
      bool interrupted = false;
      run_suite_command(*a, command, interrupted);
      status = interrupted ? 130 : 0;
    });
  }

  {
    auto* cmd = app.add_subcommand(
        "gate",
        "Like suite; exit 1 when a target fails, a known finding passes, or a metric left its baseline");
    auto a = std::make_shared<SuiteArgs>();
    add_suite_options(cmd, *a);
    cmd->add_option("--baseline", a->baseline,
                    "a committed scorecard: metrics must stay within baseline_tolerance");
    cmd->add_flag("--update-baseline", a->update_baseline,
                  "rewrite --baseline with this run's values (atomically)");
    cmd->callback([a, command, &status] {
      if (a->update_baseline && a->baseline.empty())
        throw InputError("gate: --update-baseline needs --baseline FILE");
      std::optional<compare::Scorecard> baseline;
      if (!a->baseline.empty() && !(a->update_baseline && !std::filesystem::exists(a->baseline))) {
        baseline = compare::read_scorecard(a->baseline);  // read first: a bad baseline fails before the runs
      }
      bool interrupted = false;
      const auto ran = run_suite_command(*a, command, interrupted);
      if (!ran) {
        status = 0;  // a rank other than 0: rank 0 gates
        return;
      }
      const auto& card = *ran;
      if (interrupted) {
        status = 130;
        return;
      }
      int failures = 0;
      for (const auto& c : card.cases) {
        if (!c.error.empty()) {
          fmt::print("gate: FAIL {} ({}): {}\n", c.name, c.variant, c.error);
          ++failures;
        }
        for (const auto& t : c.targets) {
          if (!compare::fails_gate(t.score.status)) continue;
          ++failures;
          const auto& tg = t.target;
          fmt::print("gate: FAIL {} ({}) {}: {}: value {:.6g} ± {:.3g}, expected {}, tolerance {:.3g}{}\n",
                     c.name, c.variant, tg.label(), compare::to_string(t.score.status),
                     t.score.measured.value, t.score.measured.uncertainty,
                     tg.is_range ? fmt::format("[{:.6g}, {:.6g}]", tg.expected_lo, tg.expected_hi)
                                 : fmt::format("{:.6g}", tg.expected_lo),
                     tg.tolerance, t.score.error.empty() ? "" : " — " + t.score.error);
        }
      }
      if (baseline && !a->update_baseline) {
        const auto check = compare::check_baseline(card, *baseline);
        for (const auto& d : check.drifts) {
          fmt::print("gate: FAIL baseline drift: {}\n", d.describe());
          ++failures;
        }
        for (const auto& m : check.skipped)
          fmt::print("gate: note: {}: not compared with the baseline\n", m);
        for (const auto& m : check.missing)
          fmt::print("gate: note: {} is not in the baseline {} (--update-baseline adds it)\n", m,
                     a->baseline);
      }
      if (a->update_baseline) {
        const auto updated = compare::updated_baseline(baseline.value_or(compare::Scorecard{}), card);
        compare::write_scorecard(a->baseline, updated);
        fmt::print("gate: baseline {} updated ({} cases)\n", a->baseline, updated.cases.size());
      }
      fmt::print("gate: {}\n", failures == 0 ? "pass" : fmt::format("FAIL ({} failing)", failures));
      status = failures == 0 ? 0 : 1;
    });
  }
}

}  // namespace gb::app
