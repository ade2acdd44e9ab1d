// SPDX-License-Identifier: MIT
// The speed chart of `make bench` in the report (docs/report.md, "Speed"): scripts/bench.sh's results.tsv
// (one line per run: scene, n, threads, steps, code, rep, particle_steps_per_s) as particle-steps/s of
// granbench and LAMMPS per configuration, medians with min-max error bars, and their ratio.
#pragma once

#include <filesystem>
#include <string>
#include <vector>

#include "report/page.hpp"

namespace gb::report {

struct BenchRun {
  std::string scene;
  long n = 0;
  int threads = 0;
  long steps = 0;
  std::string code;  // granbench | lammps
  int rep = 0;
  double rate = 0.0;  // particle-steps/s of the time loop
};

// Reads results.tsv (a header line naming the 7 columns, then one line per run; tab-separated). Throws
// InputError naming the file, the line and what was expected.
std::vector<BenchRun> read_bench_results(const std::filesystem::path& file);

// One (scene, n, threads), in the order of first appearance: per code (0 granbench, 1 LAMMPS) the median,
// minimum and maximum rate over its runs (NaN and 0 runs when the code has none) and the ratio of the
// medians.
struct BenchConfig {
  std::string scene;
  long n = 0;
  int threads = 0;
  double median[2] = {0.0, 0.0}, min[2] = {0.0, 0.0}, max[2] = {0.0, 0.0};
  int runs[2] = {0, 0};
  double ratio = 0.0;  // granbench / LAMMPS medians
};
std::vector<BenchConfig> bench_configs(const std::vector<BenchRun>& runs);

// REPORT_DIR/<subdir>/bench.{gp,png} and bench_configs.csv (x, configuration, the medians, minima and
// maxima of both codes, the ratio); `source` names the results file in the caption.
Figure write_bench_figure(const std::vector<BenchConfig>& configs, const std::filesystem::path& report_dir,
                          const std::string& subdir, const std::string& source);

}  // namespace gb::report
