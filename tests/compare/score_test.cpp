// SPDX-License-Identifier: MIT
// Scores, statuses, scorecards and baselines (compare/score.hpp, compare/scorecard.hpp): each rule of the
// header checked on numbers worked out by hand.
#include "compare/score.hpp"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <fstream>

#include "compare/scorecard.hpp"
#include "core/error.hpp"

namespace gb::compare {
namespace {

using testing::HasSubstr;
using testing::ThrowsMessage;

core::TargetSpec value_target(double expected, double tolerance) {
  core::TargetSpec t;
  t.metric = "sigma_exponent";
  t.expected_lo = t.expected_hi = expected;
  t.tolerance = tolerance;
  return t;
}

core::TargetSpec range_target(double lo, double hi, double tolerance) {
  core::TargetSpec t;
  t.metric = "energy_after_jam";
  t.is_range = true;
  t.expected_lo = lo;
  t.expected_hi = hi;
  t.tolerance = tolerance;
  return t;
}

MetricValue measured(double v, double u) {
  MetricValue m;
  m.value = v;
  m.uncertainty = u;
  return m;
}

TEST(Score, AValueTargetPassesWithinItsToleranceAndZUsesBothErrors) {
  const auto t = value_target(1.5, 0.15);
  const auto inside = score(t, measured(1.6, 0.2));
  EXPECT_TRUE(inside.pass);
  EXPECT_EQ(inside.status, Status::pass);
  EXPECT_NEAR(inside.z, 0.1 / std::hypot(0.15, 0.2), 1e-12);  // 0.4
  const auto outside = score(t, measured(1.27, 0.07));
  EXPECT_FALSE(outside.pass);
  EXPECT_EQ(outside.status, Status::fail);
  EXPECT_NEAR(outside.z, -0.23 / std::hypot(0.15, 0.07), 1e-12);
  // pass is decided by the tolerance alone: a large uncertainty does not rescue a value outside it.
  EXPECT_FALSE(score(t, measured(1.0, 10.0)).pass);
}

TEST(Score, ARangeIsZeroInsideAndTheDistanceToTheNearerEndOutside) {
  const auto t = range_target(0.05, 0.20, 0.01);
  EXPECT_EQ(score(t, measured(0.10, 0.02)).z, 0.0);
  const auto low = score(t, measured(0.045, 0.0));
  EXPECT_TRUE(low.pass);  // widened by the tolerance
  EXPECT_NEAR(low.z, -0.005 / 0.01, 1e-12);
  const auto high = score(t, measured(0.26, 0.03));
  EXPECT_FALSE(high.pass);
  EXPECT_NEAR(high.z, 0.06 / std::hypot(0.01, 0.03), 1e-12);
  // One-sided range.
  EXPECT_TRUE(score(range_target(-INFINITY, 0.0, 0.0), measured(-40.0, 3.0)).pass);
  EXPECT_FALSE(score(range_target(-INFINITY, 0.0, 0.0), measured(2.0, 3.0)).pass);
}

TEST(Score, KnownFindingsAndUnexpectedPasses) {
  auto t = value_target(1.5, 0.15);
  t.expect = core::Expectation::fail;
  t.reason = "measured 1.27 +- 0.07 (docs/model.md)";
  EXPECT_EQ(score(t, measured(1.27, 0.07)).status, Status::known_finding);
  EXPECT_EQ(score(t, measured(1.45, 0.07)).status, Status::unexpected_pass);
  EXPECT_FALSE(fails_gate(Status::known_finding));
  EXPECT_TRUE(fails_gate(Status::unexpected_pass));
  EXPECT_TRUE(fails_gate(Status::fail));
  EXPECT_TRUE(fails_gate(Status::error));
  EXPECT_FALSE(fails_gate(Status::pass));
}

TEST(Score, ZeroDenominatorAndNonFiniteValues) {
  const auto t = value_target(0.0, 0.0);
  EXPECT_EQ(score(t, measured(0.0, 0.0)).z, 0.0);
  EXPECT_TRUE(std::isinf(score(t, measured(1e-3, 0.0)).z));
  const auto bad = score(t, measured(NAN, 0.1));
  EXPECT_EQ(bad.status, Status::error);
  EXPECT_THAT(bad.error, HasSubstr("not finite"));
}

TEST(Score, StatusNamesRoundTrip) {
  for (const auto s :
       {Status::pass, Status::fail, Status::known_finding, Status::unexpected_pass, Status::error})
    EXPECT_EQ(parse_status(to_string(s)), s);
  EXPECT_THAT([] { parse_status("passed"); }, ThrowsMessage<InputError>(HasSubstr("expected pass, fail")));
}

Scorecard card_with(double value, double baseline_tolerance) {
  Scorecard card;
  card.provenance = make_provenance("test");
  CaseScore c;
  c.name = "default";
  c.variant = "ci";
  auto t = value_target(1.5, 0.3);
  t.index = 1;
  if (baseline_tolerance >= 0.0) t.baseline_tolerance = baseline_tolerance;
  c.targets.push_back({t, score(t, measured(value, 0.05))});
  card.cases.push_back(c);
  return card;
}

TEST(Baseline, DriftBeyondTheBaselineToleranceIsCaughtAndWithinItIsNot) {
  const auto base = card_with(1.40, 0.01);
  EXPECT_TRUE(check_baseline(card_with(1.405, 0.01), base).drifts.empty());
  const auto moved = check_baseline(card_with(1.42, 0.01), base);
  ASSERT_EQ(moved.drifts.size(), 1u);  // still inside the paper's tolerance 0.3, but moved
  EXPECT_NEAR(moved.drifts[0].baseline, 1.40, 1e-15);
  EXPECT_THAT(moved.drifts[0].describe(), HasSubstr("default (ci) target 2 sigma_exponent"));
  // Without a baseline_tolerance the target's tolerance applies.
  EXPECT_TRUE(check_baseline(card_with(1.65, -1.0), card_with(1.40, -1.0)).drifts.empty());
  EXPECT_EQ(check_baseline(card_with(1.75, -1.0), card_with(1.40, -1.0)).drifts.size(), 1u);
  // A target the baseline lacks is reported, not failed.
  Scorecard other = base;
  other.cases[0].variant = "full";
  const auto missing = check_baseline(card_with(1.40, 0.01), other);
  EXPECT_TRUE(missing.drifts.empty());
  ASSERT_EQ(missing.missing.size(), 1u);
}

TEST(Scorecard, JsonRoundTripKeepsWhatTheGateAndTheReportRead) {
  auto card = card_with(1.1, 0.01);
  card.cases[0].targets[0].target.expect = core::Expectation::fail;
  card.cases[0].targets[0].target.reason = "why";
  card.cases[0].targets[0].target.keys["window"] = core::TargetKey{std::vector<double>{0.02, 0.2}, 3};
  card.cases[0].targets[0].score = score(card.cases[0].targets[0].target, measured(1.1, 0.07));
  card.cases[0].targets[0].score.measured.details["n_points"] = 42;
  const auto dir = std::filesystem::temp_directory_path() / ("gb_scorecard_" + std::to_string(::getpid()));
  std::filesystem::create_directories(dir);
  write_scorecard(dir / "scorecard.json", card);
  const auto back = read_scorecard(dir / "scorecard.json");
  ASSERT_EQ(back.cases.size(), 1u);
  const auto& t = back.cases[0].targets[0];
  EXPECT_EQ(t.target.index, 1);
  EXPECT_EQ(t.target.metric, "sigma_exponent");
  EXPECT_EQ(t.target.expect, core::Expectation::fail);
  EXPECT_EQ(t.score.status, Status::known_finding);
  EXPECT_DOUBLE_EQ(t.score.measured.value, 1.1);
  EXPECT_DOUBLE_EQ(t.score.z, card.cases[0].targets[0].score.z);
  EXPECT_EQ(std::get<std::vector<double>>(t.target.keys.at("window").value),
            (std::vector<double>{0.02, 0.2}));
  EXPECT_EQ(t.score.measured.details.at("n_points"), 42.0);
  EXPECT_EQ(back.provenance.git_commit, card.provenance.git_commit);
  // Nothing half-written: only the scorecard is left in the folder.
  std::size_t files = 0;
  for ([[maybe_unused]] const auto& e : std::filesystem::directory_iterator(dir))
    ++files;
  EXPECT_EQ(files, 1u);
  std::filesystem::remove_all(dir);
}

TEST(Scorecard, UpdatedBaselineReplacesThisRunsCasesAndKeepsTheOthers) {
  auto base = card_with(1.40, 0.01);
  CaseScore other;
  other.name = "pairs";
  other.variant = "full";
  base.cases.push_back(other);
  const auto updated = updated_baseline(base, card_with(1.45, 0.01));
  ASSERT_EQ(updated.cases.size(), 2u);
  EXPECT_EQ(updated.cases[0].name, "default");
  EXPECT_DOUBLE_EQ(updated.cases[0].targets[0].score.measured.value, 1.45);
  EXPECT_EQ(updated.cases[1].name, "pairs");
}

TEST(Scorecard, ABadBaselineIsNamed) {
  const auto dir = std::filesystem::temp_directory_path() / ("gb_badcard_" + std::to_string(::getpid()));
  std::filesystem::create_directories(dir);
  std::ofstream(dir / "a.json") << "{\"schema\": \"granbench-scorecard/1\", \"provenance\": {}, \"cases\": "
                                   "[{\"name\": \"x\", \"variant\": \"ci\", \"targets\": [{\"index\": 1}]}]}";
  EXPECT_THAT([&] { read_scorecard(dir / "a.json"); },
              ThrowsMessage<InputError>(HasSubstr("a.json: cases[0] (x) targets[0]: missing \"metric\"")));
  std::ofstream(dir / "b.json") << "[1, 2";
  EXPECT_THAT([&] { read_scorecard(dir / "b.json"); },
              ThrowsMessage<InputError>(HasSubstr("not valid JSON")));
  std::ofstream(dir / "c.json") << "{\"cases\": []}";
  EXPECT_THAT([&] { read_scorecard(dir / "c.json"); },
              ThrowsMessage<InputError>(HasSubstr("not a scorecard")));
  std::filesystem::remove_all(dir);
}

TEST(Scorecard, TheTableListsGateFailuresFirst) {
  Scorecard card;
  CaseScore c;
  c.name = "default";
  c.variant = "ci";
  auto ok = value_target(1.5, 0.3);
  auto bad = range_target(0.05, 0.2, 0.0);
  c.targets.push_back({ok, score(ok, measured(1.45, 0.1))});
  c.targets.push_back({bad, score(bad, measured(0.3, 0.01))});
  card.cases.push_back(c);
  const auto table = format_table(card);
  EXPECT_LT(table.find("energy_after_jam"), table.find("sigma_exponent"));
  EXPECT_THAT(table, HasSubstr("2 targets: 1 pass, 1 fail"));
  EXPECT_THAT(table, HasSubstr("0.3 ± 0.01"));
}

TEST(Scorecard, FingerprintIsFnv1a64) {
  // Published FNV-1a 64 test vectors (Fowler, Noll, Vo; draft-eastlake-fnv).
  EXPECT_EQ(fingerprint(""), "cbf29ce484222325");
  EXPECT_EQ(fingerprint("a"), "af63dc4c8601ec8c");
  EXPECT_EQ(fingerprint("foobar"), "85944171f73967e8");
}

}  // namespace
}  // namespace gb::compare
