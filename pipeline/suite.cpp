// SPDX-License-Identifier: MIT
#include "pipeline/suite.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <chrono>
#include <fstream>
#include <map>
#include <optional>
#include <set>
#include <sstream>
#include <thread>
#include <variant>

#include <nlohmann/json.hpp>

#include "compare/metric.hpp"
#include "core/atomic_file.hpp"
#include "core/error.hpp"
#include "pipeline/pipeline.hpp"
#include "pipeline/process.hpp"

namespace gb::pipeline {

namespace {

using clock = std::chrono::steady_clock;

std::string summary(const compare::CaseScore& c) {
  std::map<compare::Status, int> n;
  for (const auto& t : c.targets)
    ++n[t.score.status];
  std::string s;
  for (const auto& [status, count] : n)
    s += fmt::format("{}{} {}", s.empty() ? "" : ", ", count, compare::to_string(status));
  return s.empty() ? "no targets" : s;
}

// What a case's result is made from: the case as the suite runs it (resolved, with its thread count), the
// files it reads (initial conditions, reference curves), and the executable. Two equal keys give
// bit-identical results (a run is deterministic for a given thread count).
std::string result_key(const core::Case& c, int threads, const std::string& executable_hash, bool native_only,
                       const std::string& side_engine) {
  core::Case run = c;
  run.run.threads = threads;
  std::string text = run.resolved_toml();
  if (c.initial.source == core::InitialSource::csv) text += file_text(c.initial.csv_file);
  for (const auto& t : c.targets) {
    const auto it = t.keys.find("reference");
    if (it == t.keys.end()) continue;
    if (const auto* path = std::get_if<std::string>(&it->second.value);
        path != nullptr && std::filesystem::is_regular_file(*path)) {
      text += file_text(*path);
    }
  }
  // Whether a second engine runs here is part of what the result is made from (a skipped cross-check is
  // rerun once lmp is installed, or without --native-only).
  for (const auto& e : compare::engines_wanted(c))
    text += fmt::format("\nengine {}: {}", e, native_only ? "not run" : engine_unavailable(e));
  if (c.is_experiment() && side_engine != "native") text += fmt::format("\nmodel sides by {}", side_engine);
  return fmt::format("case {} code {}\n", compare::fingerprint(text), executable_hash);
}

// The earlier result in `dir` when it was made from `key` and is complete.
std::optional<compare::CaseScore> earlier_result(const std::filesystem::path& dir, const std::string& key) {
  if (!std::filesystem::exists(dir / ".suite-key") || file_text(dir / ".suite-key") != key)
    return std::nullopt;
  try {
    auto card = compare::read_scorecard(dir / "scorecard.json");
    if (card.cases.size() != 1 || !card.cases.front().error.empty() || card.cases.front().interrupted) {
      return std::nullopt;
    }
    return std::move(card.cases.front());
  } catch (const Error&) {
    return std::nullopt;  // unreadable: run it again
  }
}

}  // namespace

std::vector<std::filesystem::path> find_cases(const std::vector<std::filesystem::path>& inputs) {
  std::vector<std::filesystem::path> out;
  for (const auto& p : inputs) {
    if (std::filesystem::is_regular_file(p)) {
      out.push_back(p);
    } else if (std::filesystem::is_directory(p)) {
      std::vector<std::filesystem::path> found;
      for (const auto& e : std::filesystem::recursive_directory_iterator(p)) {
        if (e.is_regular_file() && e.path().filename() == "case.toml") found.push_back(e.path());
      }
      if (found.empty())
        throw InputError(fmt::format("{}: no case.toml in this folder or below", p.string()));
      std::sort(found.begin(), found.end());
      out.insert(out.end(), found.begin(), found.end());
    } else {
      throw InputError(fmt::format("{}: no such case file or folder", p.string()));
    }
  }
  if (out.empty()) throw InputError("no cases given");
  return out;
}

compare::CaseScore score_group_folders(const core::Group& g, const std::filesystem::path& suite_dir,
                                       const std::string& command) {
  std::vector<compare::RunData> runs;
  for (const auto& m : g.members) {
    try {
      runs.push_back(compare::load_run(suite_dir / m));
    } catch (const InputError& e) {
      throw InputError(fmt::format("group {}: member {}: {}", g.name, m, e.what()));
    }
  }
  const auto dir = suite_dir / g.name;
  const auto start = clock::now();
  auto card = compare::score_group(g, std::move(runs), dir);
  card.wall_time_s = std::chrono::duration<double>(clock::now() - start).count();
  card.stage_s["score"] = card.wall_time_s;
  std::filesystem::create_directories(dir);
  compare::Scorecard one;
  one.provenance = compare::make_provenance(command);
  one.cases.push_back(card);
  compare::write_scorecard(dir / "scorecard.json", one);
  return card;
}

std::vector<std::filesystem::path> find_groups(const std::vector<std::filesystem::path>& inputs) {
  std::vector<std::filesystem::path> out;
  for (const auto& p : inputs) {
    if (!std::filesystem::is_directory(p)) continue;
    for (const auto& e : std::filesystem::recursive_directory_iterator(p)) {
      if (e.is_regular_file() && e.path().filename() == "group.toml") out.push_back(e.path());
    }
  }
  std::sort(out.begin(), out.end());
  return out;
}

std::vector<core::Case> load_suite_cases(const std::vector<std::filesystem::path>& files,
                                         const std::string& variant, const std::vector<std::string>& set) {
  std::vector<core::Case> cases;
  std::set<std::string> names;
  for (const auto& f : files) {
    core::CaseOptions o;
    o.variant = variant;
    o.fallback_to_full = true;
    o.set = set;
    auto c = core::load_case(f, o);
    compare::check_targets(c);
    if (!names.insert(c.name).second) {
      throw InputError(
          fmt::format("{}: case name '{}' is used by another case of the suite; names must differ "
                      "(each case writes DIR/<name>)",
                      f.string(), c.name));
    }
    cases.push_back(std::move(c));
  }
  return cases;
}

namespace {

// The groups of the suite, checked; a group whose members are not all in the suite is an error (a suite run
// on part of a folder gives the files it wants instead).
std::vector<core::Group> load_suite_groups(const SuiteOptions& o, const std::vector<core::Case>& cases) {
  std::vector<core::Group> groups;
  for (const auto& f : o.groups) {
    auto g = core::load_group(f, o.variant);
    compare::check_targets(g);
    for (const auto& m : g.members) {
      const bool found =
          std::any_of(cases.begin(), cases.end(), [&m](const core::Case& c) { return c.name == m; });
      if (!found) {
        throw InputError(fmt::format("{}: members: '{}' is not a case of this suite", f.string(), m));
      }
    }
    if (std::any_of(cases.begin(), cases.end(), [&g](const core::Case& c) { return c.name == g.name; })) {
      throw InputError(fmt::format(
          "{}: name '{}' is also a case's: names must differ (each writes DIR/<name>)", f.string(), g.name));
    }
    groups.push_back(std::move(g));
  }
  return groups;
}

// A group scored on its members' run folders (DIR/<member>) when every member ran without error; else a
// CaseScore with the error. Targets of the variant: none means nothing to score (nullopt).
std::optional<compare::CaseScore> score_suite_group(const core::Group& g, const SuiteOptions& o,
                                                    const std::vector<compare::CaseScore>& scored) {
  if (g.targets.empty()) return std::nullopt;
  const auto dir = o.out / g.name;
  compare::CaseScore failed;
  failed.name = g.name;
  failed.variant = g.variant;
  failed.case_file = g.file.string();
  failed.run_dir = dir.string();
  failed.members = g.members;
  for (const auto& m : g.members) {
    const auto it =
        std::find_if(scored.begin(), scored.end(), [&m](const compare::CaseScore& c) { return c.name == m; });
    if (it == scored.end() || !it->error.empty() || it->interrupted) {
      failed.error = fmt::format("member {} {}: the group is not scored", m,
                                 it == scored.end() ? "did not run"
                                 : it->interrupted  ? "was interrupted"
                                                    : "failed");
      return failed;
    }
  }
  try {
    return score_group_folders(g, o.out, "granbench suite (group " + g.name + ")");
  } catch (const Error& e) {
    failed.error = e.what();
    return failed;
  }
}

std::vector<compare::CaseScore> score_groups(const SuiteOptions& o, const std::vector<core::Group>& groups,
                                             const std::vector<compare::CaseScore>& scored) {
  std::vector<compare::CaseScore> out;
  for (const auto& g : groups) {
    auto score = score_suite_group(g, o, scored);
    if (!score) continue;
    if (o.progress) {
      o.progress(fmt::format("group {} ({}): {}{}", g.name, g.variant, summary(*score),
                             score->error.empty() ? "" : " — " + score->error));
    }
    out.push_back(std::move(*score));
  }
  return out;
}

}  // namespace

std::vector<compare::CaseScore> score_suite_groups(const SuiteOptions& o,
                                                   const std::vector<compare::CaseScore>& scored) {
  const auto cases = load_suite_cases(o.cases, o.variant, o.set);
  return score_groups(o, load_suite_groups(o, cases), scored);
}

std::vector<std::string> case_command(const SuiteOptions& o, const std::filesystem::path& case_file,
                                      const std::filesystem::path& dir, int threads) {
  std::vector<std::string> argv = {
      o.executable.string(), "pipeline", case_file.string(),   "--out",     dir.string(),
      "--variant",           o.variant,  "--fallback-to-full", "--threads", std::to_string(threads)};
  for (const auto& s : o.set) {
    argv.push_back("--set");
    argv.push_back(s);
  }
  if (o.native_only) argv.push_back("--native-only");
  if (o.side_engine != "native") {
    argv.push_back("--side-engine");
    argv.push_back(o.side_engine);
  }
  return argv;
}

SuiteResult run_suite(const SuiteOptions& o) {
  const auto cases = load_suite_cases(o.cases, o.variant, o.set);
  const auto groups = load_suite_groups(o, cases);
  const int cores = std::max(1, static_cast<int>(std::thread::hardware_concurrency()));
  const int jobs = std::clamp(o.jobs > 0 ? o.jobs : cores, 1, static_cast<int>(cases.size()));
  const int threads = o.threads > 0 ? o.threads : std::max(1, cores / jobs);  // jobs x threads <= cores
  std::filesystem::create_directories(o.out);
  const auto say = [&o](const std::string& line) {
    if (o.progress) o.progress(line);
  };

  SuiteResult result;
  result.card.provenance.jobs = jobs;
  std::vector<std::optional<compare::CaseScore>> scores(cases.size());
  std::size_t running = 0;  // cases started and not ended
  std::size_t taken = 0, done = 0, ran = 0;
  bool exhausted = false;  // no case left to take
  // The next case this process runs: the next in order, or the one o.next_case hands out (MPI ranks).
  const auto take = [&]() -> std::optional<std::size_t> {
    if (exhausted) return std::nullopt;
    std::optional<std::size_t> i;
    if (o.next_case) {
      i = o.next_case();
    } else if (taken < cases.size()) {
      i = taken;
    }
    if (!i) {
      exhausted = true;
      return std::nullopt;
    }
    ++taken;
    return i;
  };
  double finished_seconds = 0.0;
  const std::string executable_hash = compare::fingerprint(file_text(o.executable));
  std::vector<std::string> keys(cases.size());
  const auto start = clock::now();

  const auto status_line = [&](const std::string& event) {
    const std::size_t queued = o.next_case ? 0 : cases.size() - taken;
    std::string eta = "";
    if (ran > 0) {
      const double per_case = finished_seconds / static_cast<double>(ran);
      const double left = per_case * static_cast<double>(queued + running) / jobs;
      eta = fmt::format(", ETA {:.0f} s", left);
    }
    say(fmt::format("[{}/{} done, {} running, {} queued{}] {}", done, cases.size(), running, queued, eta,
                    event));
  };

  PoolOptions pool;
  pool.jobs = jobs;
  pool.stop = o.stop;
  pool.poll = o.poll;
  const bool stopped = run_pool(
      pool,
      [&]() -> std::optional<Command> {
        while (const auto got = take()) {
          const std::size_t next = *got;
          const auto& c = cases[next];
          const auto dir = o.out / c.name;
          keys[next] = result_key(c, threads, executable_hash, o.native_only, o.side_engine);
          if (o.resume) {
            if (auto earlier = earlier_result(dir, keys[next])) {
              status_line(fmt::format("{} ({}): up to date, not rerun ({}; --rerun runs it again)", c.name,
                                      c.variant, summary(*earlier)));
              scores[next] = std::move(*earlier);
              ++done;
              continue;
            }
          }
          std::filesystem::create_directories(dir);
          std::filesystem::remove(dir / "scorecard.json");
          std::filesystem::remove(dir / ".suite-key");
          ++running;
          status_line(fmt::format("{} ({}): started, {} thread{}", c.name, c.variant, threads,
                                  threads > 1 ? "s" : ""));
          return Command{case_command(o, o.cases[next], dir, threads), dir / "log.txt", c.name, next};
        }
        return std::nullopt;
      },
      [&](const Command& command, const Outcome& out) {
        --running;
        ++done;
        ++ran;
        const std::size_t index = command.tag;
        const auto& c = cases[index];
        const auto dir = o.out / c.name;
        finished_seconds += out.wall_time_s;
        const int code = out.exit_status;
        compare::CaseScore score;
        if ((code == 0 || code == 1) && std::filesystem::exists(dir / "scorecard.json")) {
          auto card = compare::read_scorecard(dir / "scorecard.json");
          if (card.cases.size() == 1) score = std::move(card.cases.front());
          if (!score.name.empty() && !score.interrupted)
            core::write_text_atomically(dir / ".suite-key", keys[index]);
        }
        if (score.name.empty()) {
          score.name = c.name;
          score.variant = c.variant;
          score.run_dir = dir.string();
          score.case_file = o.cases[index].string();
          if (code == 130) {
            score.interrupted = true;
          } else {
            score.error = fmt::format("exit status {}: {} (log: {})", code, log_tail(dir / "log.txt"),
                                      (dir / "log.txt").string());
          }
        }
        score.wall_time_s = out.wall_time_s;
        status_line(fmt::format("{} ({}): {:.1f} s, {}{}", c.name, score.variant, out.wall_time_s,
                                summary(score), score.error.empty() ? "" : " — " + score.error));
        scores[index] = std::move(score);
      });
  for (auto& s : scores)
    if (s) result.card.cases.push_back(std::move(*s));
  if (!stopped) {
    for (auto& g : score_groups(o, groups, result.card.cases))
      result.card.cases.push_back(std::move(g));
  }
  result.interrupted = stopped;
  result.card.provenance.wall_time_s = std::chrono::duration<double>(clock::now() - start).count();
  return result;
}

namespace {

// A word for sh: single-quoted, with ' written as '\''.
std::string sh_quote(const std::string& word) {
  std::string out = "'";
  for (const char ch : word) {
    if (ch == '\'') {
      out.append("'\\''");
    } else {
      out.push_back(ch);
    }
  }
  out.push_back('\'');
  return out;
}

std::string sh_command(const std::vector<std::string>& argv) {
  std::string out;
  for (const auto& a : argv) {
    if (!out.empty()) out.push_back(' ');
    out.append(sh_quote(a));
  }
  return out;
}

// One job's lines: the case's folder, its stale scorecard removed (a failed job must not leave an earlier
// one to be gathered), the pipeline with its log. A Slurm task exits with the pipeline's status (0 pass, 1 a
// target failed, 2 bad input, 3 numerical failure: what sacct shows); the shell script says a status other
// than 0 and goes on to the next case.
std::string job_lines(const std::vector<std::string>& argv, const std::filesystem::path& dir,
                      const std::string& name, BatchKind kind) {
  const std::string d = sh_quote(dir.string());
  const std::string indent = kind == BatchKind::slurm ? "    " : "";
  const std::string tail =
      kind == BatchKind::slurm ? "" : fmt::format(" || echo \"{}: exit status $?\" >&2", name);
  return fmt::format("{0}mkdir -p {1} && rm -f {1}/scorecard.json\n{0}{2} > {3} 2>&1{4}\n", indent, d,
                     sh_command(argv), sh_quote((dir / "log.txt").string()), tail);
}

}  // namespace

BatchFiles emit_batch(const SuiteOptions& o, BatchKind kind) {
  const auto cases = load_suite_cases(o.cases, o.variant, o.set);
  const auto groups = load_suite_groups(o, cases);
  const int threads = o.threads > 0 ? o.threads : 1;
  const auto out = std::filesystem::absolute(o.out).lexically_normal();
  std::filesystem::create_directories(out);
  SuiteOptions abs = o;
  abs.executable = std::filesystem::absolute(o.executable);

  nlohmann::json manifest = {{"schema", "granbench-batch/1"},
                             {"executable", abs.executable.string()},
                             {"variant", o.variant},
                             {"set", o.set},
                             {"native_only", o.native_only},
                             {"side_engine", o.side_engine},
                             {"threads", threads},
                             {"cases", nlohmann::json::array()},
                             {"groups", nlohmann::json::array()}};
  std::vector<std::string> jobs;
  for (std::size_t i = 0; i < cases.size(); ++i) {
    const auto file = std::filesystem::absolute(o.cases[i]).lexically_normal();
    const auto dir = out / cases[i].name;
    manifest["cases"].push_back({{"name", cases[i].name}, {"case_file", file.string()}});
    jobs.push_back(job_lines(case_command(abs, file, dir, threads), dir, cases[i].name, kind));
  }
  for (const auto& g : o.groups)
    manifest["groups"].push_back(std::filesystem::absolute(g).lexically_normal().string());

  BatchFiles files;
  files.jobs = cases.size();
  files.manifest = out / batch_manifest_name;
  files.readme = out / "README";
  std::string script;
  if (kind == BatchKind::slurm) {
    files.script = out / "suite.slurm";
    script = fmt::format(
        "#!/bin/bash\n# granbench suite as a Slurm array: task i runs case i of {} into {}/<case>/.\n"
        "#SBATCH --job-name=granbench-suite\n#SBATCH --array=0-{}\n#SBATCH --cpus-per-task={}\n"
        "#SBATCH --output={}/slurm-%A_%a.out\ncase \"$SLURM_ARRAY_TASK_ID\" in\n",
        files.manifest.string(), out.string(), cases.size() - 1, threads, out.string());
    for (std::size_t i = 0; i < jobs.size(); ++i)
      script += fmt::format("  {}) # {}\n{}    ;;\n", i, cases[i].name, jobs[i]);
    script += "  *) echo \"no case for task $SLURM_ARRAY_TASK_ID\" >&2; exit 2 ;;\nesac\n";
  } else {
    files.script = out / "suite.sh";
    script = fmt::format(
        "#!/bin/sh\n# granbench suite as a shell script: every case of {}, one after the other, into "
        "{}/<case>/.\n# A case's exit status 1 (a target failed) still wrote its scorecard; every case "
        "runs.\n",
        files.manifest.string(), out.string());
    for (std::size_t i = 0; i < jobs.size(); ++i)
      script += fmt::format("# {}\n{}", cases[i].name, jobs[i]);
  }
  const std::string gather = sh_command({abs.executable.string(), "suite", "--gather", out.string()});
  const std::string run = kind == BatchKind::slurm ? "sbatch " + sh_quote(files.script.string())
                                                   : "sh " + sh_quote(files.script.string());
  core::write_text_atomically(files.manifest, manifest.dump(2) + "\n");
  core::write_text_atomically(files.script, script);
  std::filesystem::permissions(files.script, std::filesystem::perms::owner_exec,
                               std::filesystem::perm_options::add);
  core::write_text_atomically(
      files.readme,
      fmt::format("{} case{} as {}. Run them, then gather their scorecards into {}/scorecard.json:\n  {}\n  "
                  "{}\n",
                  cases.size(), cases.size() == 1 ? "" : "s",
                  kind == BatchKind::slurm ? "a Slurm array job" : "a shell script", out.string(), run,
                  gather));
  return files;
}

SuiteResult gather_suite(const std::filesystem::path& dir) {
  const auto manifest_file = dir / batch_manifest_name;
  nlohmann::json m;
  try {
    m = nlohmann::json::parse(file_text(manifest_file));
  } catch (const nlohmann::json::exception& e) {
    throw InputError(fmt::format("{}: not a batch manifest (granbench suite --emit-batch writes it): {}",
                                 manifest_file.string(), e.what()));
  }
  SuiteOptions o;
  o.out = dir;
  try {
    o.variant = m.at("variant").get<std::string>();
    o.set = m.at("set").get<std::vector<std::string>>();
    for (const auto& c : m.at("cases"))
      o.cases.emplace_back(c.at("case_file").get<std::string>());
    for (const auto& g : m.at("groups"))
      o.groups.emplace_back(g.get<std::string>());
  } catch (const nlohmann::json::exception& e) {
    throw InputError(fmt::format("{}: {}", manifest_file.string(), e.what()));
  }
  const auto cases = load_suite_cases(o.cases, o.variant, o.set);
  const auto groups = load_suite_groups(o, cases);
  SuiteResult result;
  double total = 0.0;
  for (std::size_t i = 0; i < cases.size(); ++i) {
    const auto& c = cases[i];
    const auto cd = dir / c.name;
    compare::CaseScore score;
    if (std::filesystem::exists(cd / "scorecard.json")) {
      auto card = compare::read_scorecard(cd / "scorecard.json");
      if (card.cases.size() == 1) score = std::move(card.cases.front());
    }
    if (score.name.empty()) {
      score.name = c.name;
      score.variant = c.variant;
      score.run_dir = cd.string();
      score.case_file = o.cases[i].string();
      score.error = fmt::format("no scorecard.json: the job did not run or did not finish ({}; log: {})",
                                log_tail(cd / "log.txt"), (cd / "log.txt").string());
    }
    total += score.wall_time_s;
    result.card.cases.push_back(std::move(score));
  }
  for (auto& g : score_groups(o, groups, result.card.cases))
    result.card.cases.push_back(std::move(g));
  result.card.provenance.jobs = static_cast<int>(cases.size());
  result.card.provenance.wall_time_s = total;
  return result;
}

}  // namespace gb::pipeline
