// SPDX-License-Identifier: MIT
// The apparatus' sections of a case: [field] (ramps, tilt, g) and [initial] source = "release": parsed into
// reduced units, echoed by resolved_toml() as an equivalent case, and bad input named by file:line and key.
#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <cmath>

#include "core/case.hpp"
#include "core/error.hpp"
#include "tests/core/round_trip.hpp"

namespace gb::core {
namespace {

using testing::HasSubstr;
using testing::ThrowsMessage;

// The experiment's apparatus in cm (paper Sec. II): a 61 x 61 cm plate with 25 cm ramps.
const std::string apparatus = R"(name = "a"
[units]
system = "physical"
[box]
width = 111.0
height = 111.0
[field]
tilt = [1e-3, -2e-3]
[field.ramps]
plate = [61.0, 61.0]
angle_deg = 8.0
[initial]
source = "release"
[[initial.release.cluster]]
n = 60
side = "left"
up_slope = 4.0
[[initial.release.cluster]]
n = 55
side = "right"
up_slope = 3.5
offset = -2.0
seed = 9
gap = 2e-3
radius_spread = 0.05
[run]
t_end = 1.5
)";

std::string with(const std::string& from, const std::string& to) {
  std::string s = apparatus;
  const auto at = s.find(from);
  EXPECT_NE(at, std::string::npos) << from;
  return s.replace(at, from.size(), to);
}

TEST(CaseApparatus, ParsesTheFieldAndTheReleaseInReducedUnits) {
  const Case c = parse_case(apparatus, "cases/a/case.toml");
  const double sigma = 0.8, c2 = 3e5 * 3e5;
  ASSERT_TRUE(c.field.enabled);
  EXPECT_DOUBLE_EQ(c.field.g, 981.0 * sigma / c2);  // the default, cm/s^2 -> sigma/tau^2
  EXPECT_TRUE(c.field.ramps.enabled);
  EXPECT_DOUBLE_EQ(c.field.ramps.plate_width, 61.0 / sigma);
  EXPECT_DOUBLE_EQ(c.field.ramps.plate_height, 61.0 / sigma);
  EXPECT_EQ(c.field.ramps.angle_deg, 8.0);
  EXPECT_EQ(c.field.tilt_x, 1e-3);
  EXPECT_EQ(c.field.tilt_y, -2e-3);
  EXPECT_EQ(c.initial.source, InitialSource::release);
  ASSERT_EQ(c.initial.release.size(), 2u);
  const auto& a = c.initial.release[0];
  EXPECT_EQ(a.n, 60);
  EXPECT_EQ(a.side, RampSide::left);
  EXPECT_DOUBLE_EQ(a.up_slope, 4.0 / sigma);
  EXPECT_EQ(a.offset, 0.0);  // defaults
  EXPECT_EQ(a.seed, 1u);
  EXPECT_EQ(a.gap, 1e-3);
  EXPECT_EQ(a.radius_spread, 0.0);
  EXPECT_EQ(a.line, 14);
  const auto& b = c.initial.release[1];
  EXPECT_EQ(b.side, RampSide::right);
  EXPECT_DOUBLE_EQ(b.offset, -2.0 / sigma);
  EXPECT_EQ(b.seed, 9u);
  EXPECT_EQ(b.gap, 2e-3);
  EXPECT_EQ(b.radius_spread, 0.05);
  // A case without [field] has it off; g given in reduced units is taken as is.
  EXPECT_FALSE(parse_case("[box]\nwidth = 9.0\nheight = 9.0\n[initial.clusters]\nn = 3\nv0 = 1e-4\n[run]\n"
                          "t_end = 1.0\n",
                          "t.toml")
                   .field.enabled);
  const Case r = parse_case(
      "[box]\nwidth = 9.0\nheight = 9.0\n[field]\ng = 2e-8\n[initial.clusters]\nn = 3\nv0 = 1e-4\n[run]\n"
      "t_end = 1.0\n",
      "t.toml");
  EXPECT_EQ(r.field.g, 2e-8);
  EXPECT_FALSE(r.field.ramps.enabled);
  EXPECT_DOUBLE_EQ(parse_case(with("[field]\n", "[field]\ng = 1000.0\n"), "a.toml").field.g,
                   1000.0 * sigma / c2);
}

TEST(CaseApparatus, ResolvedTomlIsAnEquivalentCase) {
  const Case a = parse_case(apparatus, "cases/a/case.toml");
  const Case b = parse_case(a.resolved_toml(), "resolved.toml");
  test::expect_equivalent(a, b);
  EXPECT_EQ(b.initial.source, InitialSource::release);
  ASSERT_EQ(b.initial.release.size(), 2u);
  // and once more: the echo of the echo is the same text
  EXPECT_EQ(b.resolved_toml(), a.resolved_toml());
}

TEST(CaseApparatus, BadInputNamesFileLineKeyAndExpectation) {
  const std::pair<std::string, std::string> bad[] = {
      {with("angle_deg = 8.0", "angle_deg = 8.0\nslope = 2"),
       "cases/a/case.toml:12: field.ramps.slope = 2: unknown key"},
      {with("tilt = [1e-3, -2e-3]", "tilt = [1e-3, -2e-3]\ngravity = 981.0"),
       "cases/a/case.toml:9: field.gravity = 981.0: unknown key"},
      {with("angle_deg = 8.0", "angle_deg = 90.0"),
       "cases/a/case.toml:11: field.ramps.angle_deg = 90.0: must be in (0, 90) degrees"},
      {with("angle_deg = 8.0", "angle_deg = 0.0"),
       "cases/a/case.toml:11: field.ramps.angle_deg = 0.0: must be > 0"},
      {with("plate = [61.0, 61.0]", "plate = [61.0, 120.0]"),
       "cases/a/case.toml:10: field.ramps.plate = an array: the plate must fit in the box"},
      {with("plate = [61.0, 61.0]", "plate = 61.0"),
       "field.ramps.plate = 61.0: expected [width, height] of the flat"},
      {with("plate = [61.0, 61.0]\n", ""), "field.ramps.plate: missing, expected [width, height]"},
      {with("tilt = [1e-3, -2e-3]", "tilt = [1.0, 1.0]"), "field.tilt = an array: |tilt| must be <= 1"},
      {with("tilt = [1e-3, -2e-3]", "g = -981.0"), "cases/a/case.toml:8: field.g = -981.0: must be > 0"},
      {with("side = \"left\"", "side = \"lfet\""),
       "cases/a/case.toml:16: initial.release.cluster[1].side = \"lfet\": expected 'left', 'right', 'bottom' "
       "or "
       "'top'"},
      {with("n = 60", "n = 0"),
       "cases/a/case.toml:15: initial.release.cluster[1].n = 0: expected an integer number of disks, >= 1"},
      {with("n = 55", "n = 5.5"),
       "cases/a/case.toml:19: initial.release.cluster[2].n = 5.5: expected an integer"},
      {with("up_slope = 3.5", "upslope = 3.5"),
       "initial.release.cluster[2].up_slope: missing, expected a number"},
      {with("radius_spread = 0.05", "radius_spread = 1.0"),
       "cases/a/case.toml:25: initial.release.cluster[2].radius_spread = 1.0: must be in [0, 1)"},
      {with("gap = 2e-3", "gap = 2e-3\ncolour = \"white\""),
       "cases/a/case.toml:25: initial.release.cluster[2].colour = \"white\": unknown key"},
      {with("side = \"left\"\n", ""), "initial.release.cluster[1].side: missing"},
      {with("[field.ramps]\nplate = [61.0, 61.0]\nangle_deg = 8.0\n", ""),
       "field.ramps: missing: initial.source = \"release\" puts clusters on the ramps"},
      {with("source = \"release\"", "source = \"clusters\""),
       "initial.release: only used with source = \"release\""},
      {with("source = \"release\"", "source = \"relase\""),
       "initial.source = \"relase\": expected 'clusters', 'csv', 'release' or 'film'"},
  };
  for (const auto& [text, message] : bad) {
    EXPECT_THAT([&] { parse_case(text, "cases/a/case.toml"); },
                ThrowsMessage<InputError>(testing::AllOf(HasSubstr("cases/a/case.toml"), HasSubstr(message))))
        << message;
  }
  // A [pairs] case has no apparatus either.
  EXPECT_THAT([] { parse_case("[pairs]\nspeed = [1e-4, 2e-4]\n[field]\ng = 1e-8\n", "p.toml"); },
              ThrowsMessage<InputError>(HasSubstr("field = a table: a [pairs] case has no scene")));
}

}  // namespace
}  // namespace gb::core
