// SPDX-License-Identifier: MIT
#include "pipeline/suite.hpp"

#include <fcntl.h>
#include <fmt/format.h>
#include <spawn.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <cerrno>
#include <chrono>
#include <csignal>
#include <cstring>
#include <fstream>
#include <map>
#include <optional>
#include <set>
#include <sstream>
#include <thread>
#include <variant>

#include "compare/metric.hpp"
#include "core/atomic_file.hpp"
#include "core/error.hpp"
#include "pipeline/process.hpp"

namespace gb::pipeline {

namespace {

using clock = std::chrono::steady_clock;

struct Job {
  std::size_t index = 0;  // into the case list
  pid_t pid = -1;
  clock::time_point started;
};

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
std::string result_key(const core::Case& c, int threads, const std::string& executable_hash) {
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

}  // namespace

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
  std::vector<Job> running;
  std::size_t next = 0, done = 0, ran = 0;
  double finished_seconds = 0.0;
  const std::string executable_hash = compare::fingerprint(file_text(o.executable));
  std::vector<std::string> keys(cases.size());
  const auto start = clock::now();
  bool stopping = false;

  const auto status_line = [&](const std::string& event) {
    const std::size_t queued = cases.size() - next;
    std::string eta = "";
    if (ran > 0) {
      const double per_case = finished_seconds / static_cast<double>(ran);
      const double left = per_case * static_cast<double>(queued + running.size()) / jobs;
      eta = fmt::format(", ETA {:.0f} s", left);
    }
    say(fmt::format("[{}/{} done, {} running, {} queued{}] {}", done, cases.size(), running.size(), queued,
                    eta, event));
  };

  while (done < cases.size()) {
    if (o.stop != nullptr && o.stop->load() && !stopping) {
      stopping = true;
      for (const auto& j : running)
        ::kill(j.pid, SIGINT);
    }
    while (!stopping && static_cast<int>(running.size()) < jobs && next < cases.size()) {
      const auto& c = cases[next];
      const auto dir = o.out / c.name;
      keys[next] = result_key(c, threads, executable_hash);
      if (o.resume) {
        if (auto earlier = earlier_result(dir, keys[next])) {
          status_line(fmt::format("{} ({}): up to date, not rerun ({}; --rerun runs it again)", c.name,
                                  c.variant, summary(*earlier)));
          scores[next] = std::move(*earlier);
          ++next;
          ++done;
          continue;
        }
      }
      std::filesystem::create_directories(dir);
      std::filesystem::remove(dir / "scorecard.json");
      std::filesystem::remove(dir / ".suite-key");
      std::vector<std::string> argv = {
          o.executable.string(), "pipeline", o.cases[next].string(), "--out",     dir.string(),
          "--variant",           o.variant,  "--fallback-to-full",   "--threads", std::to_string(threads)};
      for (const auto& s : o.set) {
        argv.push_back("--set");
        argv.push_back(s);
      }
      running.push_back({next, spawn(argv, dir / "log.txt"), clock::now()});
      ++next;
      status_line(
          fmt::format("{} ({}): started, {} thread{}", c.name, c.variant, threads, threads > 1 ? "s" : ""));
    }
    if (stopping && next < cases.size()) {
      done += cases.size() - next;  // queued cases are dropped
      next = cases.size();
    }
    if (running.empty()) break;
    // Polled, so that an interrupt is seen while the cases run (a blocking waitpid is restarted after the
    // handler has run).
    int raw = 0;
    const pid_t pid = ::waitpid(-1, &raw, WNOHANG);
    if (pid == 0) {
      std::this_thread::sleep_for(std::chrono::milliseconds(50));
      continue;
    }
    if (pid < 0) {
      if (errno == EINTR) continue;
      throw IoError(fmt::format("waiting for a case: {}", std::strerror(errno)));
    }
    const auto it =
        std::find_if(running.begin(), running.end(), [pid](const Job& j) { return j.pid == pid; });
    if (it == running.end()) continue;
    const Job job = *it;
    running.erase(it);
    ++done;
    const auto& c = cases[job.index];
    const auto dir = o.out / c.name;
    const double seconds = std::chrono::duration<double>(clock::now() - job.started).count();
    finished_seconds += seconds;
    ++ran;
    const int code = WIFEXITED(raw) ? WEXITSTATUS(raw) : 128 + WTERMSIG(raw);
    compare::CaseScore score;
    if ((code == 0 || code == 1) && std::filesystem::exists(dir / "scorecard.json")) {
      auto card = compare::read_scorecard(dir / "scorecard.json");
      if (card.cases.size() == 1) score = std::move(card.cases.front());
      if (!score.name.empty() && !score.interrupted)
        core::write_text_atomically(dir / ".suite-key", keys[job.index]);
    }
    if (score.name.empty()) {
      score.name = c.name;
      score.variant = c.variant;
      score.run_dir = dir.string();
      score.case_file = o.cases[job.index].string();
      if (code == 130) {
        score.interrupted = true;
      } else {
        score.error = fmt::format("exit status {}: {} (log: {})", code, log_tail(dir / "log.txt"),
                                  (dir / "log.txt").string());
      }
    }
    score.wall_time_s = seconds;
    status_line(fmt::format("{} ({}): {:.1f} s, {}{}", c.name, score.variant, seconds, summary(score),
                            score.error.empty() ? "" : " — " + score.error));
    scores[job.index] = std::move(score);
  }
  for (auto& s : scores)
    if (s) result.card.cases.push_back(std::move(*s));
  if (!stopping) {
    for (const auto& g : groups) {
      auto score = score_suite_group(g, o, result.card.cases);
      if (!score) continue;
      say(fmt::format("group {} ({}): {}{}", g.name, g.variant, summary(*score),
                      score->error.empty() ? "" : " — " + score->error));
      result.card.cases.push_back(std::move(*score));
    }
  }
  result.interrupted = stopping;
  result.card.provenance.wall_time_s = std::chrono::duration<double>(clock::now() - start).count();
  return result;
}

}  // namespace gb::pipeline
