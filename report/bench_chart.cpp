// SPDX-License-Identifier: MIT
#include "report/bench_chart.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <fstream>
#include <limits>
#include <sstream>

#include "core/error.hpp"
#include "report/figure_files.hpp"

namespace gb::report {

namespace fs = std::filesystem;

namespace {

std::vector<std::string> bench_fields(const std::string& line) {
  std::vector<std::string> f;
  std::stringstream ss(line);
  std::string cell;
  while (std::getline(ss, cell, '\t'))
    f.push_back(cell);
  return f;
}

// The median of a sorted sample (the mean of the two middle values for an even count, as scripts/bench.sh's
// statistics.median).
double bench_median(const std::vector<double>& v) {
  const std::size_t n = v.size();
  return n % 2 ? v[n / 2] : 0.5 * (v[n / 2 - 1] + v[n / 2]);
}

}  // namespace

std::vector<BenchRun> read_bench_results(const fs::path& file) {
  std::ifstream in(file);
  if (!in)
    throw InputError(fmt::format("{}: cannot be read (the results of scripts/bench.sh)", file.string()));
  const std::vector<std::string> header = {
      "scene", "n", "threads", "steps", "code", "rep", "particle_steps_per_s"};
  std::string line;
  if (!std::getline(in, line) || bench_fields(line) != header) {
    throw InputError(
        fmt::format("{}: line 1: expected the header \"scene n threads steps code rep "
                    "particle_steps_per_s\" (tab-separated, scripts/bench.sh)",
                    file.string()));
  }
  std::vector<BenchRun> runs;
  for (int number = 2; std::getline(in, line); ++number) {
    if (line.empty()) continue;
    const auto f = bench_fields(line);
    const auto bad = [&](const std::string& what) {
      return InputError(fmt::format("{}: line {}: {}", file.string(), number, what));
    };
    if (f.size() != header.size())
      throw bad(fmt::format("expected {} tab-separated fields, found {}", header.size(), f.size()));
    BenchRun r;
    r.scene = f[0];
    r.code = f[4];
    try {
      std::size_t used = 0;
      const auto whole = [&](const std::string& s) {
        const long v = std::stol(s, &used);
        if (used != s.size()) throw std::invalid_argument(s);
        return v;
      };
      r.n = whole(f[1]);
      r.threads = static_cast<int>(whole(f[2]));
      r.steps = whole(f[3]);
      r.rep = static_cast<int>(whole(f[5]));
      r.rate = std::stod(f[6], &used);
      if (used != f[6].size()) throw std::invalid_argument(f[6]);
    } catch (const std::logic_error&) {
      throw bad("n, threads, steps and rep must be whole numbers and particle_steps_per_s a number");
    }
    if (r.code != "granbench" && r.code != "lammps")
      throw bad(fmt::format("code \"{}\": expected granbench or lammps", r.code));
    if (!(r.rate > 0.0) || !std::isfinite(r.rate) || r.n <= 0 || r.threads <= 0)
      throw bad("n, threads and particle_steps_per_s must be positive");
    runs.push_back(r);
  }
  if (runs.empty()) throw InputError(fmt::format("{}: no run (only the header)", file.string()));
  return runs;
}

std::vector<BenchConfig> bench_configs(const std::vector<BenchRun>& runs) {
  std::vector<BenchConfig> out;
  std::vector<std::vector<double>> rates[2];
  for (const auto& r : runs) {
    std::size_t k = 0;
    while (k < out.size() && !(out[k].scene == r.scene && out[k].n == r.n && out[k].threads == r.threads))
      ++k;
    if (k == out.size()) {
      BenchConfig c;
      c.scene = r.scene;
      c.n = r.n;
      c.threads = r.threads;
      out.push_back(c);
      rates[0].emplace_back();
      rates[1].emplace_back();
    }
    rates[r.code == "granbench" ? 0 : 1][k].push_back(r.rate);
  }
  const double nan = std::numeric_limits<double>::quiet_NaN();
  for (std::size_t k = 0; k < out.size(); ++k) {
    for (int code = 0; code < 2; ++code) {
      auto& v = rates[code][k];
      std::sort(v.begin(), v.end());
      auto& c = out[k];
      c.runs[code] = static_cast<int>(v.size());
      c.median[code] = v.empty() ? nan : bench_median(v);
      c.min[code] = v.empty() ? nan : v.front();
      c.max[code] = v.empty() ? nan : v.back();
    }
    out[k].ratio = out[k].median[0] / out[k].median[1];
  }
  return out;
}

Figure write_bench_figure(const std::vector<BenchConfig>& configs, const fs::path& report_dir,
                          const std::string& subdir, const std::string& source) {
  detail::FigureFiles f(report_dir, subdir, "bench");
  f.size = "900,700";
  f.figure.title = "Speed: granbench and LAMMPS (make bench)";
  // The CSV has a text column (the configuration, gnuplot's xtic labels), so it is written here rather than
  // by detail::write_csv.
  std::string csv =
      "x,configuration,granbench_median,granbench_min,granbench_max,lammps_median,lammps_min,lammps_max,"
      "ratio\n";
  std::string caption;
  for (std::size_t k = 0; k < configs.size(); ++k) {
    const auto& c = configs[k];
    csv += fmt::format("{},{} N={} T={},{},{},{},{},{},{},{}\n", k, c.scene, c.n, c.threads,
                       detail::g(c.median[0]), detail::g(c.min[0]), detail::g(c.max[0]),
                       detail::g(c.median[1]), detail::g(c.min[1]), detail::g(c.max[1]), detail::g(c.ratio));
    caption += fmt::format("{} N = {}, {} thread(s): {} and {} runs, ratio {}; ", c.scene, c.n, c.threads,
                           c.runs[0], c.runs[1], format_number(c.ratio));
  }
  const std::string name = "bench_configs.csv";
  detail::write_text(f.dir / name, csv);
  f.figure.data.push_back(subdir + "/" + name);
  f.figure.caption = fmt::format(
      "Particle-steps per second of the time loop (set-up excluded), medians of the runs with min–max error "
      "bars, granbench (blue) and LAMMPS (red) on the same scene, dt and steps; below, the ratio of the "
      "medians. {}From {}.",
      caption, source);
  const double xmax = static_cast<double>(configs.size()) - 0.5;
  return f.finish(fmt::format(
      "set multiplot layout 2,1\nset xrange [-0.5:{0}]\nset xtics rotate by -20 noenhanced\n"
      "set logscale y\nset format y '10^{{%L}}'\nset ylabel 'particle-steps / s'\nset key top right\n"
      "set lmargin 12\n"
      "plot '{1}' skip 1 using 1:(NaN):xtic(2) notitle, "
      "'' skip 1 using ($1 - 0.1):3:4:5 with yerrorbars pt 7 ps 1.2 lc rgb '#1f77b4' "
      "title 'granbench', "
      "'' skip 1 using ($1 + 0.1):6:7:8 with yerrorbars pt 5 ps 1.2 lc rgb '#d62728' title 'LAMMPS'\n"
      "unset logscale y\nset format y '%g'\nset ylabel 'granbench / LAMMPS'\nset yrange [0:*]\n"
      "plot '{1}' skip 1 using 1:9:xtic(2) with linespoints pt 7 ps 1.2 lw 2 lc rgb 'black' title 'ratio of "
      "the medians', 1 with lines dt 2 lc rgb '#555555' notitle\nunset multiplot\n",
      detail::g(xmax), name));
}

}  // namespace gb::report
