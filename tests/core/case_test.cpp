// SPDX-License-Identifier: MIT
// The case file: typed parsing, unit conversion, defaults, and a message for every kind of bad input.
#include "core/case.hpp"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include "core/error.hpp"
#include "tests/core/round_trip.hpp"

#include <filesystem>

namespace gb::core {
namespace {

using testing::HasSubstr;
using testing::ThrowsMessage;

const std::string valid = R"(
name = "t"
[box]
width = 400.0
height = 300.0
[initial.clusters]
n = 100
v0 = 1.6e-4
[model]
A = 10.0
[run]
t_end = 1000.0
)";

Case parse(const std::string& text) {
  return parse_case(text, "cases/t/case.toml");
}

// `valid` with one line replaced (or added after a section header).
std::string with(const std::string& from, const std::string& to) {
  std::string s = valid;
  const auto at = s.find(from);
  EXPECT_NE(at, std::string::npos) << from;
  return s.replace(at, from.size(), to);
}

TEST(Case, ParsesWithDefaults) {
  const Case c = parse(valid);
  EXPECT_EQ(c.name, "t");
  EXPECT_EQ(c.box.width, 400.0);
  EXPECT_EQ(c.box.walls, Walls::specular);
  EXPECT_EQ(c.initial.source, InitialSource::clusters);
  EXPECT_EQ(c.initial.clusters.n, 100);
  EXPECT_EQ(c.initial.clusters.packing, Packing::hex_expanded);
  EXPECT_EQ(c.initial.clusters.phi0, 0.71);
  EXPECT_FALSE(c.run.dt.has_value());
  EXPECT_EQ(c.run.steps_per_contact, default_steps_per_contact);
  EXPECT_EQ(c.model.law, "hertz_viscoelastic");
  EXPECT_EQ(c.model.params.values().at("A"), 10.0);
}

TEST(Case, ConvertsPhysicalUnitsToReduced) {
  const Case c =
      parse(with("name = \"t\"", "[units]\nsystem = \"physical\"\nsigma_cm = 0.8\nsound_speed_cm_s = 3e5"));
  EXPECT_DOUBLE_EQ(c.box.width, 400.0 / 0.8);
  EXPECT_DOUBLE_EQ(c.initial.clusters.v0, 1.6e-4 / 3e5);
  EXPECT_DOUBLE_EQ(c.run.t_end, 1000.0 * 3e5 / 0.8);  // seconds over tau = sigma/c
}

TEST(Case, ResolvedTomlIsAnEquivalentCase) {
  // Physical units and a non-default value for every kind of key, so that a field the echo drops or
  // misconverts shows as a difference of the whole struct.
  const Case a = parse(
      with("name = \"t\"",
           "name = \"t\"\ndescription = \"a round trip\"\n[units]\nsystem = \"physical\"\nsigma_cm = 0.7\n"
           "sound_speed_cm_s = 2e5") +
      "dt = 0.001\nthreads = 2\nobserve_interval = 0.5\nframe_interval = 2.0\nsteps_per_contact = 150.0\n"
      "friction_dt_fraction = 0.25\n");
  const Case a2 =
      parse_case(a.resolved_toml(), "resolved.toml",
                 {"full",
                  false,
                  {"initial.clusters.packing=\"hex_vacancies\"", "initial.clusters.seed=7", "model.mu=0.25"},
                  {}});
  for (const Case* c : {&a, &a2}) {
    const Case b = parse_case(c->resolved_toml(), "resolved.toml");
    test::expect_equivalent(*c, b);
  }
  EXPECT_EQ(a2.initial.clusters.packing, Packing::hex_vacancies);
  EXPECT_EQ(a2.model.params.values().at("mu"), 0.25);
}

TEST(Case, BadInputNamesFileLineKeyAndExpectation) {
  const std::pair<std::string, std::string> bad[] = {
      {with("width = 400.0", "widht = 400.0"), "cases/t/case.toml: box.width: missing, expected a number"},
      {with("height = 300.0", "height = 300.0\nwidht = 1.0"),
       "box.widht = 1.0: unknown key (did you mean 'width'?)"},
      {with("width = 400.0", "width = \"big\""),
       "cases/t/case.toml:4: box.width = \"big\": expected a number"},
      {with("width = 400.0", "width = -4.0"), "box.width = -4.0: must be > 0"},
      {with("width = 400.0", "width = inf"), "box.width = inf: must be finite"},
      {with("height = 300.0", "height = 300.0\nwalls = \"periodic\""),
       "box.walls = \"periodic\": expected 'specular' or 'none'"},
      {with("n = 100", "n = 100\nsemi_axes = [10.0, 10.0]"), "give exactly one of 'n'"},
      {with("n = 100", "n = 100\nphi0 = 0.9375"), "initial.clusters.phi0 = 0.9375: must be <= pi/sqrt(12)"},
      {with("n = 100", "n = 100\npacking = \"hex\""),
       "expected 'hex_expanded', 'random_sequential' or 'hex_vacancies'"},
      {with("v0 = 1.6e-4", ""), "initial.clusters.v0: missing, expected a number"},
      {with("t_end = 1000.0", "t_end = 1000.0\ndt = \"small\""),
       "run.dt = \"small\": expected \"auto\" or a time"},
      {with("t_end = 1000.0", "t_end = 1000.0\nthreads = 0"), "run.threads = 0: must be >= 1"},
      {with("[model]", "[modle]"), "modle = a table: unknown key (did you mean 'model'?)"},
      {with("[run]", "[run"), "cases/t/case.toml:11: not valid TOML"},
      {with("[initial.clusters]", "[initial]\nsource = \"csv\"\n[initial.clusters]"),
       "initial.file: missing, expected the initial-conditions CSV"},
  };
  for (const auto& [text, message] : bad) {
    EXPECT_THAT([&] { parse(text); },
                ThrowsMessage<InputError>(testing::AllOf(HasSubstr("cases/t/case.toml"), HasSubstr(message))))
        << message;
  }
}

TEST(Case, ModelParametersAreValidatedByTheLaw) {
  // The [model] table is read as numbers here; names and ranges are the law's to check (sim).
  EXPECT_THAT([&] { parse(with("A = 10.0", "A = \"ten\"")); },
              ThrowsMessage<InputError>(HasSubstr("model.A = \"ten\": expected a number")));
  const Case c = parse(with("A = 10.0", "A = -1.0"));
  EXPECT_THAT([&] { c.model.params.get("A", 10.0, Accept::non_negative); },
              ThrowsMessage<InputError>(HasSubstr("cases/t/case.toml: model.A = -1: must be >= 0")));
}

TEST(Case, MissingFileIsAnIoError) {
  EXPECT_THAT([] { load_case("/nonexistent/case.toml"); },
              ThrowsMessage<IoError>(HasSubstr("/nonexistent/case.toml: cannot open case file")));
}

}  // namespace
}  // namespace gb::core

namespace gb::core {
namespace {

using testing::HasSubstr;
using testing::ThrowsMessage;

const std::string with_targets = R"toml(
name = "t"
[units]
system = "physical"
[box]
width = 60.0
height = 60.0
[initial.clusters]
n = 10
v0 = 52.0
[run]
t_end = 0.5
frame_interval = 0.01
[film]
px_per_cm = 12.5
size = [400, 300]
[[target]]
metric = "energy_after_jam"
expected = [0.05, 0.20]
[[target]]
metric = "sigma_exponent"
source = "piv"
expected = 1.5
tolerance = 0.25
window = [0.02, 0.2]
reference = "ref.csv"
component = "x"
[[target]]
metric = "t_jam"
expected = 0.1
expect = "fail"
reason = "the paper's model is too elastic (Sec. IV C)"
variants = ["full"]
[variants.ci]
why = "fewer disks keep the front's shape; a shorter run still holds the collision"
[variants.ci.initial.clusters]
n = 4
[variants.ci.run]
t_end = 0.2
)toml";

TEST(CaseTargets, CommonKeysTypedAndTheMetricsKeysKeptWithTheirLines) {
  const Case c = parse_case(with_targets, "cases/t/case.toml");
  ASSERT_EQ(c.targets.size(), 3u);
  const auto& a = c.targets[0];
  EXPECT_EQ(a.metric, "energy_after_jam");
  EXPECT_TRUE(a.is_range);
  EXPECT_EQ(a.expected_lo, 0.05);
  EXPECT_EQ(a.expected_hi, 0.20);
  EXPECT_EQ(a.source, TargetSource::simulation);
  EXPECT_EQ(a.units, Units::System::physical);  // the case's system
  EXPECT_EQ(a.line, 18);
  const auto& b = c.targets[1];
  EXPECT_EQ(b.source, TargetSource::piv);
  EXPECT_FALSE(b.is_range);
  EXPECT_EQ(b.expected_value(), 1.5);
  EXPECT_EQ(b.tolerance, 0.25);
  EXPECT_EQ(std::get<std::vector<double>>(b.keys.at("window").value), (std::vector<double>{0.02, 0.2}));
  EXPECT_EQ(b.keys.at("window").line, 25);
  EXPECT_EQ(std::get<std::string>(b.keys.at("component").value), "x");
  // A file named by a target is relative to the case file, made absolute.
  EXPECT_EQ(std::get<std::string>(b.keys.at("reference").value),
            (std::filesystem::absolute("cases/t") / "ref.csv").lexically_normal().string());
  EXPECT_EQ(c.targets[2].expect, Expectation::fail);
  EXPECT_EQ(c.targets[2].label(), "target 3 (t_jam)");
  EXPECT_TRUE(c.film.enabled);
  EXPECT_EQ(c.film.width, 400);
  EXPECT_EQ(c.variant, "full");
  EXPECT_EQ(c.variants, std::vector<std::string>{"ci"});
}

TEST(CaseTargets, AVariantOverridesKeysAndSelectsItsTargets) {
  const Case full = parse_case(with_targets, "cases/t/case.toml");
  const Case ci = parse_case(with_targets, "cases/t/case.toml", {"ci", false, {}, {}});
  EXPECT_EQ(ci.variant, "ci");
  EXPECT_THAT(ci.variant_why, HasSubstr("fewer disks"));
  EXPECT_EQ(ci.initial.clusters.n, 4);
  EXPECT_EQ(full.initial.clusters.n, 10);
  EXPECT_DOUBLE_EQ(ci.run.t_end, 0.2 / ci.units.tau_s());
  EXPECT_DOUBLE_EQ(ci.initial.clusters.v0, full.initial.clusters.v0);  // untouched keys stay
  ASSERT_EQ(ci.targets.size(), 2u);  // the third is for the full variant only
  EXPECT_EQ(ci.targets[1].index, 1);
  // A variant the case lacks: an error, or the case as written when asked to fall back.
  EXPECT_THAT(
      [&] {
        parse_case(with_targets, "cases/t/case.toml", {"cj", false, {}, {}});
      },
      ThrowsMessage<InputError>(HasSubstr("variant 'cj': not defined (did you mean 'ci'?)")));
  EXPECT_EQ(parse_case(with_targets, "cases/t/case.toml", {"quick", true, {}, {}}).variant, "full");
}

TEST(CaseTargets, SetOverridesAKeyAndNamesItselfWhenWrong) {
  const Case c =
      parse_case(with_targets, "cases/t/case.toml", {"full", false, {"model.A=0.5", "run.t_end=0.3"}, {}});
  EXPECT_EQ(c.model.params.values().at("A"), 0.5);
  EXPECT_DOUBLE_EQ(c.run.t_end, 0.3 / c.units.tau_s());
  EXPECT_THAT(
      [&] {
        parse_case(with_targets, "cases/t/case.toml", {"full", false, {"box.width=-1.0"}, {}});
      },
      ThrowsMessage<InputError>(HasSubstr("--set 'box.width=-1.0': box.width = -1.0: must be > 0")));
  EXPECT_THAT(
      [&] {
        parse_case(with_targets, "cases/t/case.toml", {"full", false, {"model.A"}, {}});
      },
      ThrowsMessage<InputError>(HasSubstr("--set 'model.A': expected KEY=VALUE")));
}

TEST(CaseTargets, ResolvedTomlKeepsTheVariantsTargetsWithTheirUnits) {
  const Case ci = parse_case(with_targets, "cases/t/case.toml", {"ci", false, {}, {}});
  const Case back = parse_case(ci.resolved_toml(), "run/t/case.toml");
  EXPECT_EQ(back.variant, "ci");
  EXPECT_EQ(back.variant_why, ci.variant_why);
  ASSERT_EQ(back.targets.size(), 2u);
  EXPECT_EQ(back.targets[1].index, 1);  // numbered as in the case file, also when a variant dropped one
  EXPECT_EQ(back.targets[1].units, Units::System::physical);  // times stay in s although the case is reduced
  EXPECT_EQ(back.targets[1].tolerance, 0.25);
  EXPECT_EQ(back.targets[1].keys.at("window").value, ci.targets[1].keys.at("window").value);
  EXPECT_EQ(back.units.system, Units::System::reduced);
  EXPECT_DOUBLE_EQ(back.run.t_end, ci.run.t_end);
  EXPECT_TRUE(back.film.enabled);
  test::expect_equivalent(ci, back);
  const Case full = parse_case(with_targets, "cases/t/case.toml");
  test::expect_equivalent(full, parse_case(full.resolved_toml(), "run/t/case.toml"));
}

TEST(CaseTargets, BadTargetsNameTheFileTheTargetAndTheKey) {
  const auto target = [](const std::string& body) {
    return with_targets.substr(0, with_targets.find("[[target]]")) + "[[target]]\n" + body + "\n";
  };
  const std::pair<std::string, std::string> bad[] = {
      {target("expected = 1.0"), "target[1].metric: missing, expected the name of a metric"},
      {target("metric = \"t_jam\""), "target[1].expected: missing, expected a value or [low, high]"},
      {target("metric = \"t_jam\"\nexpected = [0.3, 0.1]"), "target[1].expected = an array: low > high"},
      {target("metric = \"t_jam\"\nexpected = 0.1\ntolerance = -0.01"),
       "target[1].tolerance = -0.01: must be >= 0"},
      {target("metric = \"t_jam\"\nexpected = 0.1\nexpect = \"fail\""),
       "target[1].expect = \"fail\": a known finding needs its reason"},
      {target("metric = \"t_jam\"\nexpected = 0.1\nsource = \"film\""),
       "target[1].source = \"film\": expected 'simulation' or 'piv'"},
      {target("metric = \"t_jam\"\nexpected = 0.1\nwindow = {lo = 1}"),
       "target[1].window = a table: expected a number, a string or an array of numbers"},
  };
  for (const auto& [text, message] : bad) {
    EXPECT_THAT([&] { parse_case(text, "cases/t/case.toml"); },
                ThrowsMessage<InputError>(testing::AllOf(HasSubstr("cases/t/case.toml"), HasSubstr(message))))
        << message;
  }
  // A PIV target in a case that is not filmed.
  std::string unfilmed = with_targets;
  unfilmed.erase(unfilmed.find("[film]"),
                 std::string("[film]\npx_per_cm = 12.5\nsize = [400, 300]\n").size());
  EXPECT_THAT(
      [&] { parse_case(unfilmed, "cases/t/case.toml"); },
      ThrowsMessage<InputError>(HasSubstr("cases/t/case.toml:18: target 2 (sigma_exponent): source = \"piv\" "
                                          "needs film, and the case has no [film] table")));
  // A variant must say why it is a fair test.
  std::string no_why = with_targets;
  no_why.replace(no_why.find("why = "), 3, "who");
  EXPECT_THAT(
      [&] {
        parse_case(no_why, "cases/t/case.toml", {"ci", false, {}, {}});
      },
      ThrowsMessage<InputError>(HasSubstr("variants.ci.why: missing")));
}

TEST(CaseTargets, APairsCaseHasNoScene) {
  const std::string pairs = R"(
[units]
system = "physical"
[pairs]
count = 15
speed = [30.0, 80.0]
seed = 3
)";
  const Case c = parse_case(pairs, "cases/pairs/case.toml");
  EXPECT_TRUE(c.is_pairs());
  EXPECT_EQ(c.pairs.count, 15);
  EXPECT_DOUBLE_EQ(c.pairs.speed_hi, 80.0 / 3.0e5);
  EXPECT_EQ(c.pairs.impact_hi, 1.0);
  EXPECT_THAT([&] { parse_case(pairs + "[box]\nwidth = 1.0\nheight = 1.0\n", "p.toml"); },
              ThrowsMessage<InputError>(HasSubstr("a [pairs] case has no scene")));
  EXPECT_THAT(
      [&] { parse_case(pairs + "impact_parameter = [0.0, 1.5]\n", "p.toml"); },
      ThrowsMessage<InputError>(HasSubstr("pairs.impact_parameter = an array: expected b / (2 sigma)")));
}

}  // namespace
}  // namespace gb::core
