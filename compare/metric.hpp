// SPDX-License-Identifier: MIT
// Metrics: what a target measures. A metric is a name, its own keys (a schema checked when the case is read),
// the sources it can read, and a function of the run's data that returns a value with an honest uncertainty.
// The registry is one list (all_metrics(), compare/metric.cpp) gathered from the families below; every metric
// is documented in docs/compare.md (definition, the window or time it reads, where its uncertainty comes
// from).
#pragma once

#include <cmath>
#include <filesystem>
#include <functional>
#include <limits>
#include <map>
#include <optional>
#include <span>
#include <string>
#include <string_view>
#include <vector>

#include "compare/run_data.hpp"
#include "core/error.hpp"
#include "core/target.hpp"
#include "fits/series.hpp"

namespace gb::compare {

inline constexpr double nan = std::numeric_limits<double>::quiet_NaN();

// The sample standard deviation (n - 1 in the denominator) of at least two values.
inline double sample_sd(std::span<const double> v) {
  double mean = 0.0;
  for (double x : v)
    mean += x;
  mean /= static_cast<double>(v.size());
  double ss = 0.0;
  for (double x : v)
    ss += (x - mean) * (x - mean);
  return std::sqrt(ss / static_cast<double>(v.size() - 1));
}

// What a metric returns. The value and its uncertainty are in the target's units (core::TargetSpec::units:
// s or tau for times; most metrics are dimensionless).
struct MetricValue {
  double value = nan;
  double uncertainty = nan;  // 1 sigma, > 0: never 0 by omission (a floor is stated when nothing else is)
  std::string uncertainty_method;  // in words, for the scorecard
  // What the metric read and found besides the value (the window it used, t_jam, points, ...), for the
  // scorecard and the report.
  std::map<std::string, double> details;
};

// The type of one of a metric's own keys.
enum class KeyKind {
  number,  // a finite number
  range,   // [low, high], low <= high
  text,    // one of `choices`
};

struct KeySpec {
  std::string name;
  KeyKind kind = KeyKind::number;
  std::string doc;                   // one line: meaning and unit ("time since impact", ...)
  std::vector<std::string> choices;  // text keys: the allowed values (first = default when optional)
  bool required = false;
  std::optional<double> default_number;  // number keys
};

// A target's own keys after checking, with typed access. Every accessor names the key in its error.
class MetricArgs {
 public:
  MetricArgs() = default;
  MetricArgs(const core::TargetSpec& target, std::map<std::string, double> numbers,
             std::map<std::string, fits::Window> ranges, std::map<std::string, std::string> texts)
      : target_(&target),
        numbers_(std::move(numbers)),
        ranges_(std::move(ranges)),
        texts_(std::move(texts)) {}

  // A number key: the value written, or the key's default; nullopt when neither.
  std::optional<double> number(const std::string& key) const;
  std::optional<fits::Window> range(const std::string& key) const;
  std::string text(const std::string& key) const;  // the value written, or the first choice

  const core::TargetSpec& target() const { return *target_; }
  core::TargetSource source() const { return target_->source; }
  core::Units::System units() const { return target_->units; }

 private:
  const core::TargetSpec* target_ = nullptr;
  std::map<std::string, double> numbers_;
  std::map<std::string, fits::Window> ranges_;
  std::map<std::string, std::string> texts_;
};

struct MetricInfo {
  std::string name;                         // the `metric` value in a case file
  std::string summary;                      // one line, for --help and the report
  std::vector<core::TargetSource> sources;  // which measurements it can read
  bool reads_scene = true;                  // scores the run of a scene (clusters or a CSV)
  bool reads_pairs = false;                 // scores the collisions of a [pairs] case
  bool value_is_time = false;               // the value is a time (s or tau, as the target's units)
  std::vector<KeySpec> keys;
  std::function<MetricValue(const RunData&, const MetricArgs&)> evaluate;
  // Scores a group of cases (core::Group): evaluate reads RunData::members, one run per member case.
  bool reads_group = false;
};

// A metric's evaluate with every InputError naming the target (fits' and the front's messages name only the
// series or the window); the families register their metrics through it.
std::function<MetricValue(const RunData&, const MetricArgs&)> naming_target(
    MetricValue (*f)(const RunData&, const MetricArgs&));

// The families, one file each: compare/metrics_<family>.cpp.
std::vector<MetricInfo> energy_metrics();        // sigma_exponent, sigma_prefactor_ratio, t_jam, ...
std::vector<MetricInfo> velocity_metrics();      // tail_alpha, tail_kurtosis, tail_aic_..., ks_velocity
std::vector<MetricInfo> front_metrics();         // front_speed_ratio, front_speed_change, phi_behind_front,
                                                 // sigma_prefactor_ratio_front, sigma_collapse_spread
std::vector<MetricInfo> conservation_metrics();  // momentum_drift, angular_momentum_drift, piv_energy_ratio,
                                                 // pair_energy_ratio, pair_head_on_eps_n

// The keys of a metric that compares with another run's folder (against = "reference"):
//   reference_side    an experiment case's side to compare with (core::Case::sides()); the scorer
//                     (compare/score.hpp) turns it into that side's folder as `reference`
//   reference_source  which source of the other run: "same" (the target's), "piv" or "simulation"
KeySpec reference_side_key();
KeySpec reference_source_key();
// The target as read from the other run: its source replaced by reference_source unless "same".
core::TargetSpec reference_target(const MetricArgs& args);

// A target that cannot be scored on this machine, for a stated reason (its second run was not made: no `lmp`,
// or --native-only): compare::evaluate scores it Status::skipped, never pass or fail.
class Skipped : public Error {
 public:
  using Error::Error;
};

// The engines a case's targets compare the native run with (rms_log_energy with against = "lammps": the
// same case run by LAMMPS), sorted, without repetition; empty for most cases. The pipeline runs the case once
// more with each of them into engine_run_dir(run folder, engine).
std::vector<std::string> engines_wanted(const core::Case& c);
// RUN_DIR/engines/<engine>: where the pipeline puts the run of the same case by another engine. When that run
// was not made, the folder holds engine_skipped_file (the reason: the target scores skipped) or
// engine_failed_file (the engine's error: the target scores error), and no trajectory.
std::filesystem::path engine_run_dir(const std::filesystem::path& run_dir, std::string_view engine);
inline constexpr std::string_view engine_skipped_file = "skipped.txt";
inline constexpr std::string_view engine_failed_file = "failed.txt";
// The folder of the run by `engine` that a target of `label` reads, once it holds `needed` (trajectory.h5,
// pairs.csv). Throws Skipped with the reason when the run was not made, InputError with the engine's error when
// it failed, and InputError when the folder lacks `needed` (no pipeline made it).
std::filesystem::path engine_result_dir(const std::filesystem::path& run_dir, std::string_view engine,
                                        const std::string& label, std::string_view needed);

// Every metric, by name.
const std::vector<MetricInfo>& all_metrics();

// The metric of `target`, its keys checked against the metric's schema (unknown key -> the nearest known one;
// wrong type; a source the metric cannot read). Throws InputError "file:line: target N (metric): key: ...".
const MetricInfo& metric_of(const core::TargetSpec& target, const std::string& case_file);
MetricArgs check_target(const core::TargetSpec& target, const std::string& case_file);

// Checks every target of a case (at load, before anything runs).
void check_targets(const core::Case& c);
// Checks every target of a group: each metric must read a group.
void check_targets(const core::Group& g);

}  // namespace gb::compare
