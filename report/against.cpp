// SPDX-License-Identifier: MIT
// `granbench report DIR --against OTHER`: each target of DIR's scorecard beside the same target of OTHER's,
// ordered by how far it moved in units of its uncertainty, so that a reviewer of a model change sees first
// what it moved.
#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <limits>

#include "report/page.hpp"

namespace gb::report {

namespace {

std::string describe(const compare::CaseScore& c, const compare::TargetScore& ts) {
  return fmt::format("{} ({}) target {} {} {}", c.name, c.variant, ts.target.index + 1, ts.target.metric,
                     core::to_string(ts.target.source));
}

bool same_target(const compare::TargetScore& a, const compare::TargetScore& b) {
  return a.target.index == b.target.index && a.target.metric == b.target.metric &&
         a.target.source == b.target.source;
}

const compare::CaseScore* find_case(const compare::Scorecard& card, const compare::CaseScore& c) {
  for (const auto& x : card.cases) {
    if (x.name == c.name && x.variant == c.variant) return &x;
  }
  return nullptr;
}

// The sort's groups: 0 a value appeared or vanished, 1 finite significance, 2 no uncertainty, 3 neither
// value finite.
int group(const ChangeRow& r) {
  const bool a = std::isfinite(r.value), b = std::isfinite(r.other);
  if (a != b) return 0;
  if (!a) return 3;
  return std::isfinite(r.significance) ? 1 : 2;
}

}  // namespace

Comparison compare_scorecards(const compare::Scorecard& card, const compare::Scorecard& other,
                              std::string against) {
  Comparison out;
  out.against = std::move(against);
  out.other = other.provenance;
  for (const auto& c : card.cases) {
    const compare::CaseScore* oc = find_case(other, c);
    for (const auto& ts : c.targets) {
      const compare::TargetScore* ot = nullptr;
      if (oc) {
        for (const auto& x : oc->targets)
          if (same_target(ts, x)) ot = &x;
      }
      if (!ot) {
        out.only_here.push_back(describe(c, ts));
        continue;
      }
      ChangeRow r;
      r.case_name = c.name;
      r.variant = c.variant;
      r.metric = ts.target.metric;
      r.source = std::string(core::to_string(ts.target.source));
      r.index = ts.target.index + 1;
      r.value = ts.score.measured.value;
      r.uncertainty = ts.score.measured.uncertainty;
      r.other = ot->score.measured.value;
      r.other_uncertainty = ot->score.measured.uncertainty;
      r.change = r.value - r.other;
      r.status = ts.score.status;
      r.other_status = ot->score.status;
      if (std::isfinite(r.value) != std::isfinite(r.other)) {
        r.significance = std::numeric_limits<double>::infinity();
      } else {
        const double u = std::hypot(r.uncertainty, r.other_uncertainty);  // independent runs
        r.significance = !(u > 0.0) || !std::isfinite(u)
                             ? (r.change == 0.0 && std::isfinite(u) ? 0.0 : std::nan(""))
                             : std::abs(r.change) / u;
      }
      out.rows.push_back(r);
    }
  }
  for (const auto& c : other.cases) {
    const compare::CaseScore* here = find_case(card, c);
    for (const auto& ts : c.targets) {
      const bool found =
          here && std::any_of(here->targets.begin(), here->targets.end(),
                              [&](const compare::TargetScore& x) { return same_target(ts, x); });
      if (!found) out.only_there.push_back(describe(c, ts));
    }
  }
  std::stable_sort(out.rows.begin(), out.rows.end(), [](const ChangeRow& a, const ChangeRow& b) {
    const int ga = group(a), gb = group(b);
    if (ga != gb) return ga < gb;
    return ga == 1 && a.significance > b.significance;
  });
  return out;
}

}  // namespace gb::report
