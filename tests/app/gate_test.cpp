// SPDX-License-Identifier: MIT
// End-to-end: `granbench score`, `suite` and `gate` as a user calls them. The test that proves the gate
// works: the same case passes, and a copy with a changed model fails naming the metric that moved, so neither
// a gate that always exits 0 nor one that always exits 1 can pass it.
#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <string>

#include "tests/common/run_cli.hpp"
#include "tests/common/temp_dir.hpp"

namespace {

using testing::HasSubstr;
using testing::Not;

using gb::test::granbench;

class Gate : public gb::test::TempDirTest {
 protected:
  Gate() : TempDirTest("gb_gate_") {}
  static nlohmann::json read_json(const std::filesystem::path& p) {
    std::ifstream in(p);
    return nlohmann::json::parse(in);
  }
};

// Paper Sec. IV A: collisions of two disks at 30-80 cm/s. With the paper's A = 10 the head-on eps_n is about
// 0.2, far inside the measured bound eps_n <= 0.78; with A = 0.5 the disks are nearly elastic and break the
// bound.
const std::string pairs_case = R"(
name = "pairs"
[units]
system = "physical"
[pairs]
count = 4
speed = [30.0, 80.0]
seed = 7
[model]
A = 10.0
beta = 1.0
mu = 0.5
[[target]]
metric = "pair_head_on_eps_n"
expected = [0.0, 0.78]
[[target]]
metric = "momentum_drift"
expected = 0.0
tolerance = 1e-10
)";

std::string replaced(std::string s, const std::string& from, const std::string& to) {
  const auto at = s.find(from);
  EXPECT_NE(at, std::string::npos) << from;
  return s.replace(at, from.size(), to);
}

TEST_F(Gate, AModelChangeIsCaughtAndNamedAndTheSameCasePasses) {
  const auto same = write("same/case.toml", pairs_case);
  const auto ok =
      granbench("gate " + gb::test::quoted(same.string(), "--out", (dir_ / "ok").string(), "--quiet"));
  EXPECT_EQ(ok.status, 0) << ok.output;
  EXPECT_THAT(ok.output, HasSubstr("gate: pass"));

  const auto changed = write("changed/case.toml", replaced(pairs_case, "A = 10.0", "A = 0.5"));
  const auto bad =
      granbench("gate " + gb::test::quoted(changed.string(), "--out", (dir_ / "bad").string(), "--quiet"));
  EXPECT_EQ(bad.status, 1) << bad.output;
  EXPECT_THAT(bad.output, HasSubstr("gate: FAIL pairs (full) target 1 (pair_head_on_eps_n)"));
  EXPECT_THAT(bad.output, Not(HasSubstr("momentum_drift fail")));  // what did not move is not blamed

  // The same change made with --set on the unchanged file.
  const auto set = granbench("gate " + gb::test::quoted(same.string(), "--out", (dir_ / "set").string(),
                                                        "--quiet", "--set", "model.A=0.5"));
  EXPECT_EQ(set.status, 1) << set.output;
  EXPECT_THAT(set.output, HasSubstr("pair_head_on_eps_n"));
}

TEST_F(Gate, ABaselineCatchesDriftThatTheTolerancesAllow) {
  const auto c = write("pairs/case.toml", replaced(pairs_case, "expected = [0.0, 0.78]",
                                                   "expected = [0.0, 0.78]\nbaseline_tolerance = 1e-6"));
  const auto baseline = dir_ / "baseline.json";
  const auto made =
      granbench("gate " + gb::test::quoted(c.string(), "--out", (dir_ / "a").string(), "--quiet",
                                           "--baseline", baseline.string(), "--update-baseline"));
  ASSERT_EQ(made.status, 0) << made.output;
  ASSERT_TRUE(std::filesystem::exists(baseline));
  const auto card = read_json(baseline);
  EXPECT_EQ(card["cases"][0]["name"], "pairs");

  const auto same = granbench("gate " + gb::test::quoted(c.string(), "--out", (dir_ / "b").string(),
                                                         "--quiet", "--baseline", baseline.string()));
  EXPECT_EQ(same.status, 0) << same.output;
  EXPECT_THAT(same.output, Not(HasSubstr("baseline drift")));

  // A = 9 moves eps_n by a few per cent: still inside the paper's bound, but not inside the baseline's 1e-6.
  const auto moved =
      granbench("gate " + gb::test::quoted(c.string(), "--out", (dir_ / "c").string(), "--quiet",
                                           "--baseline", baseline.string(), "--set", "model.A=9.0"));
  EXPECT_EQ(moved.status, 1) << moved.output;
  EXPECT_THAT(moved.output, HasSubstr("baseline drift: pairs (full) target 1 pair_head_on_eps_n"));
  EXPECT_THAT(moved.output, Not(HasSubstr("FAIL pairs (full) target 1 (pair_head_on_eps_n)")));
}

TEST_F(Gate, KnownFindingsPassTheGateAndUnexpectedPassesFailIt) {
  const std::string finding =
      replaced(pairs_case, "expected = [0.0, 0.78]",
               "expected = [0.78, 1.0]\nexpect = \"fail\"\nreason = \"too dissipative\"");
  const auto known = granbench("gate " + gb::test::quoted(write("k/case.toml", finding).string(), "--out",
                                                          (dir_ / "k").string(), "--quiet"));
  EXPECT_EQ(known.status, 0) << known.output;
  EXPECT_THAT(known.output, HasSubstr("known_finding"));
  EXPECT_THAT(known.output, HasSubstr("too dissipative"));
  const auto flipped =
      granbench("gate " + gb::test::quoted(write("u/case.toml", finding).string(), "--out",
                                           (dir_ / "u").string(), "--quiet", "--set", "model.A=0.5"));
  EXPECT_EQ(flipped.status, 1) << flipped.output;
  EXPECT_THAT(flipped.output, HasSubstr("unexpected_pass"));
}

TEST_F(Gate, ScoreRescoresARunFolderAndTheSuiteWritesOneScorecard) {
  const auto c = write("pairs/case.toml", pairs_case);
  const auto suite =
      granbench("suite " + gb::test::quoted((dir_ / "pairs").string(), "--out", (dir_ / "s").string()));
  ASSERT_EQ(suite.status, 0) << suite.output;
  EXPECT_THAT(suite.output, HasSubstr("[1/1 done, 0 running, 0 queued"));
  const auto card = read_json(dir_ / "s" / "scorecard.json");
  EXPECT_EQ(card["schema"], "granbench-scorecard/1");
  EXPECT_EQ(card["summary"]["targets"], 2);
  EXPECT_EQ(card["cases"][0]["variant"], "full");
  EXPECT_FALSE(card["provenance"]["git_commit"].get<std::string>().empty());
  const auto again = granbench("score " + gb::test::quoted((dir_ / "s" / "pairs").string()));
  EXPECT_EQ(again.status, 0) << again.output;
  const auto rescored = read_json(dir_ / "s" / "pairs" / "scorecard.json");
  EXPECT_EQ(rescored["cases"][0]["targets"][0]["value"], card["cases"][0]["targets"][0]["value"]);
}

TEST_F(Gate, ASuiteReusesWhatDidNotChangeAndRerunsWhatDid) {
  const auto c = write("pairs/case.toml", pairs_case);
  const auto out = (dir_ / "s").string();
  const auto first = granbench("suite " + gb::test::quoted(c.string(), "--out", out, "--no-report"));
  ASSERT_EQ(first.status, 0) << first.output;
  EXPECT_THAT(first.output, Not(HasSubstr("up to date")));
  const auto card = read_json(dir_ / "s" / "scorecard.json");
  const auto again = granbench("suite " + gb::test::quoted(c.string(), "--out", out, "--no-report"));
  EXPECT_EQ(again.status, 0) << again.output;
  EXPECT_THAT(again.output, HasSubstr("pairs (full): up to date, not rerun"));
  EXPECT_EQ(read_json(dir_ / "s" / "scorecard.json")["cases"][0]["targets"], card["cases"][0]["targets"]);
  // A changed case is run again, and so is every case with --rerun.
  write("pairs/case.toml", replaced(pairs_case, "seed = 7", "seed = 8"));
  const auto changed = granbench("suite " + gb::test::quoted(c.string(), "--out", out, "--no-report"));
  EXPECT_THAT(changed.output, Not(HasSubstr("up to date")));
  const auto forced =
      granbench("suite " + gb::test::quoted(c.string(), "--out", out, "--no-report", "--rerun"));
  EXPECT_THAT(forced.output, Not(HasSubstr("up to date")));
  const auto cached = granbench("suite " + gb::test::quoted(c.string(), "--out", out, "--no-report"));
  EXPECT_THAT(cached.output, HasSubstr("up to date"));
}

TEST_F(Gate, BadInputExitsTwoNamingFileTargetAndKey) {
  const auto unknown = write("u/case.toml", replaced(pairs_case, "pair_head_on_eps_n", "pair_head_on_epsn"));
  const auto r1 = granbench("gate " + gb::test::quoted(unknown.string(), "--out", (dir_ / "o").string()));
  EXPECT_EQ(r1.status, 2) << r1.output;
  EXPECT_THAT(r1.output, HasSubstr(unknown.string() + ":14: target 1 (pair_head_on_epsn): metric"));
  EXPECT_THAT(r1.output, HasSubstr("did you mean 'pair_head_on_eps_n'?"));
  EXPECT_FALSE(std::filesystem::exists(dir_ / "o" / "pairs"));  // nothing ran

  const auto key = write("k/case.toml",
                         replaced(pairs_case, "expected = [0.0, 0.78]", "expected = [0.0, 0.78]\nrange = 3"));
  const auto r2 = granbench("gate " + gb::test::quoted(key.string(), "--out", (dir_ / "o").string()));
  EXPECT_EQ(r2.status, 2) << r2.output;
  EXPECT_THAT(r2.output, HasSubstr(key.string() + ":16: target 1 (pair_head_on_eps_n): range: unknown key"));

  const auto empty = dir_ / "empty";
  std::filesystem::create_directories(empty);
  const auto r3 = granbench("score " + gb::test::quoted(empty.string()));
  EXPECT_EQ(r3.status, 2) << r3.output;
  EXPECT_THAT(r3.output, HasSubstr("not a run folder"));

  const auto r4 = granbench("gate " + gb::test::quoted(write("p/case.toml", pairs_case).string(), "--out",
                                                       (dir_ / "o").string(), "--baseline",
                                                       (dir_ / "missing.json").string()));
  EXPECT_EQ(r4.status, 2) << r4.output;
  EXPECT_THAT(r4.output, HasSubstr("missing.json: cannot open scorecard"));
}

// Two runs compared by their curves, as a cross-check of two models or engines does: a run against itself is
// at distance 0 exactly, and against a run of a changed model it is not.
TEST_F(Gate, TwoRunFoldersAreComparedByTheirEnergyCurvesAndVelocities) {
  const std::string scene = R"(
name = "small"
[box]
width = 60.0
height = 40.0
[initial.clusters]
n = 12
v0 = 1e-3
gap = 0.5
[model]
A = 10.0
[run]
t_end = 3000.0
observe_interval = 25.0
frame_interval = 500.0
)";
  const auto c = write("small/case.toml", scene);
  for (const auto& [dir, set] : {std::pair{"a", "model.A=10.0"}, std::pair{"b", "model.A=2.0"}}) {
    const auto r = granbench(
        "run " + gb::test::quoted(c.string(), "--out", (dir_ / dir).string(), "--quiet", "--set", set));
    ASSERT_EQ(r.status, 0) << r.output;
  }
  const auto against = write("against/case.toml", scene + R"(
[[target]]
metric = "rms_log_energy"
against = "reference"
reference = ")" + (dir_ / "a").string() + R"("
expected = 0.0
tolerance = 1e-3
[[target]]
metric = "ks_velocity"
against = "reference"
reference = ")" + (dir_ / "a").string() + R"("
time = 2000.0
expected = [0.0, 0.3]
)");
  const auto same = granbench("score " + gb::test::quoted((dir_ / "a").string(), "--case", against.string()));
  EXPECT_EQ(same.status, 0) << same.output;
  const auto card = read_json(dir_ / "a" / "scorecard.json");
  EXPECT_EQ(card["cases"][0]["targets"][0]["value"], 0.0);
  EXPECT_EQ(card["cases"][0]["targets"][1]["value"], 0.0);
  const auto changed =
      granbench("score " + gb::test::quoted((dir_ / "b").string(), "--case", against.string()));
  EXPECT_EQ(changed.status, 1) << changed.output;
  const auto moved = read_json(dir_ / "b" / "scorecard.json");
  EXPECT_GT(moved["cases"][0]["targets"][0]["value"].get<double>(), 1e-3);
  EXPECT_EQ(moved["cases"][0]["targets"][0]["status"], "fail");
}

}  // namespace
