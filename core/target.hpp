// SPDX-License-Identifier: MIT
// What a case must reproduce: its [[target]] tables, parsed with the case (core/case.cpp) into this struct.
// The common keys (metric, source, expected, tolerance, ...) are typed here; each metric's own keys (window,
// time, ...) are kept as written, with their lines, and checked by compare/ against the metric's schema
// (docs/compare.md), so that core knows nothing of the metrics.
#pragma once

#include <map>
#include <optional>
#include <string>
#include <variant>
#include <vector>

#include "core/units.hpp"

namespace gb::core {

enum class TargetSource { simulation, piv };
enum class Expectation { pass, fail };

std::string_view to_string(TargetSource);
std::string_view to_string(Expectation);

// One of a metric's own keys as written: a number, a string, or an array of numbers.
struct TargetKey {
  std::variant<double, std::string, std::vector<double>> value;
  int line = 0;  // 1-based line in the case file; 0 when not known

  bool operator==(const TargetKey&) const = default;
};

struct TargetSpec {
  int index = 0;  // 0-based position among the case's [[target]] tables as written
  int line = 0;   // line of the target's `metric` key
  std::string metric;
  TargetSource source = TargetSource::simulation;
  // The expected value, or the range [lo, hi] (is_range); the target's units, see `units`.
  double expected_lo = 0.0;
  double expected_hi = 0.0;
  bool is_range = false;
  double tolerance = 0.0;                    // widens the value or range on both sides; >= 0
  std::optional<double> baseline_tolerance;  // allowed drift from a baseline scorecard; default tolerance
  Expectation expect = Expectation::pass;    // fail: a known finding, with its reason
  std::string reason;
  // The unit system of expected, tolerance and the metric's keys: times in s and velocities in cm/s for
  // physical, tau and sigma/tau for reduced. Defaults to the case's [units] system.
  Units::System units = Units::System::reduced;
  // Which run of an experiment case it reads (core::Case::sides()); empty: the case's only run (for an
  // experiment case, "model").
  std::string side;
  std::map<std::string, TargetKey> keys;  // the metric's own keys

  double expected_value() const { return expected_lo; }  // for a value (not a range)
  // "target 3 (sigma_exponent)": how messages and tables name it (1-based, as a person counts).
  std::string label() const;

  bool operator==(const TargetSpec&) const = default;
};

}  // namespace gb::core
