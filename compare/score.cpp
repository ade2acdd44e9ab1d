// SPDX-License-Identifier: MIT
#include "compare/score.hpp"

#include <fmt/format.h>

#include <cmath>

#include "core/error.hpp"

namespace gb::compare {

namespace {
constexpr std::pair<Status, std::string_view> status_names[] = {{Status::pass, "pass"},
                                                                {Status::fail, "fail"},
                                                                {Status::known_finding, "known_finding"},
                                                                {Status::unexpected_pass, "unexpected_pass"},
                                                                {Status::error, "error"}};
}  // namespace

std::string_view to_string(Status s) {
  for (const auto& [v, name] : status_names)
    if (v == s) return name;
  return "?";
}

Status parse_status(std::string_view name) {
  for (const auto& [v, n] : status_names)
    if (n == name) return v;
  throw InputError(
      fmt::format("status \"{}\": expected pass, fail, known_finding, unexpected_pass or error", name));
}

bool fails_gate(Status s) {
  return s == Status::fail || s == Status::unexpected_pass || s == Status::error;
}

Score score(const core::TargetSpec& target, const MetricValue& measured) {
  Score s;
  s.measured = measured;
  const double v = measured.value;
  if (!std::isfinite(v)) {
    s.status = Status::error;
    s.error = "the metric's value is not finite";
    return s;
  }
  const double u = std::isfinite(measured.uncertainty) ? measured.uncertainty : 0.0;
  const double denominator = std::hypot(target.tolerance, u);
  double distance = 0.0;  // signed distance outside the expected value or range
  if (target.is_range) {
    if (v < target.expected_lo) distance = v - target.expected_lo;
    if (v > target.expected_hi) distance = v - target.expected_hi;
  } else {
    distance = v - target.expected_lo;
  }
  s.pass = std::abs(distance) <= target.tolerance;
  if (denominator > 0.0) {
    s.z = distance / denominator;
  } else {
    s.z = distance == 0.0 ? 0.0 : std::copysign(INFINITY, distance);
  }
  if (target.expect == core::Expectation::fail) {
    s.status = s.pass ? Status::unexpected_pass : Status::known_finding;
  } else {
    s.status = s.pass ? Status::pass : Status::fail;
  }
  return s;
}

Score evaluate(const core::TargetSpec& target, const RunData& run) {
  try {
    const MetricInfo& m = metric_of(target, run.resolved.file.string());
    const MetricArgs args = check_target(target, run.resolved.file.string());
    return score(target, m.evaluate(run, args));
  } catch (const InputError& e) {
    Score s;
    s.error = e.what();
    return s;
  } catch (const NumericalError& e) {
    Score s;
    s.error = e.what();
    return s;
  }
}

}  // namespace gb::compare
