// SPDX-License-Identifier: MIT
// A [pairs] case: the documented draws, reproducibility, the head-on calibration rows against sim::collide,
// and the conservation laws (momentum and angular momentum about the centre of mass) on every collision.
#include <gmock/gmock.h>
#include <gtest/gtest.h>
#include <unistd.h>

#include <cmath>
#include <fstream>
#include <sstream>
#include <string>
#include <vector>

#include "core/error.hpp"
#include "sim/collide.hpp"
#include "sim/contact/laws/linear_dashpot.hpp"
#include "sim/pairs.hpp"

namespace gb::sim {
namespace {

// The paper's collisions: 30-80 cm/s with sigma = 0.8 cm, c = 3e5 cm/s; A = 10, beta = 1, mu = 0.5.
core::Case pairs_case(int count, std::uint64_t seed) {
  const std::string text = fmt::format(R"(name = "pairs_test"
[units]
system = "physical"
[pairs]
count = {}
speed = [30.0, 80.0]
impact_parameter = [0.0, 0.9]
seed = {}
[model]
A = 10.0
beta = 1.0
mu = 0.5
)",
                                       count, seed);
  return core::parse_case(text, "pairs_test.toml");
}

std::filesystem::path temp_dir(const std::string& name) {
  const auto dir = std::filesystem::temp_directory_path() / fmt::format("gb_pairs_{}_{}", ::getpid(), name);
  std::filesystem::remove_all(dir);
  return dir;
}

std::string slurp(const std::filesystem::path& p) {
  std::ifstream in(p, std::ios::binary);
  std::ostringstream s;
  s << in.rdbuf();
  return s.str();
}

struct Row {
  std::string kind;
  std::vector<double> v;  // speed .. L_after, in header order
};

std::vector<Row> read_rows(const std::filesystem::path& p) {
  std::ifstream in(p);
  std::string line;
  std::vector<Row> rows;
  std::getline(in, line);  // comment
  std::getline(in, line);  // header
  while (std::getline(in, line)) {
    std::istringstream s(line);
    Row r;
    std::getline(s, r.kind, ',');
    std::string cell;
    while (std::getline(s, cell, ','))
      r.v.push_back(std::stod(cell));
    rows.push_back(std::move(r));
  }
  return rows;
}

enum Col {
  speed,
  impact,
  energy_ratio,
  eps_n,
  eps_t,
  px_before,
  py_before,
  px_after,
  py_after,
  L_before,
  L_after
};

TEST(Pairs, DrawsAreTheDocumentedTransformsOfMt19937_64) {
  const auto c = pairs_case(15, 42);
  const auto draws = draw_pairs(c.pairs);
  ASSERT_EQ(draws.size(), 15u);
  // Independent: the generator by hand, the top 53 bits of each output scaled by 2^-53.
  std::mt19937_64 g(42);
  for (const auto& d : draws) {
    const double u1 = std::ldexp(static_cast<double>(g() >> 11), -53);
    const double u2 = std::ldexp(static_cast<double>(g() >> 11), -53);
    EXPECT_EQ(d.speed, c.pairs.speed_lo + (c.pairs.speed_hi - c.pairs.speed_lo) * u1);
    EXPECT_EQ(d.impact, 0.9 * u2);
    EXPECT_GE(d.speed, 30.0 / 3e5);
    EXPECT_LE(d.speed, 80.0 / 3e5);
    EXPECT_GE(d.impact, 0.0);
    EXPECT_LT(d.impact, 0.9);
  }
}

TEST(Pairs, SameSeedSameFileOtherSeedAnother) {
  const auto a = temp_dir("a"), b = temp_dir("b"), o = temp_dir("o");
  const auto ra = run_pairs(pairs_case(4, 7), a);
  run_pairs(pairs_case(4, 7), b);
  run_pairs(pairs_case(4, 8), o);
  EXPECT_EQ(ra.random, 4u);
  EXPECT_EQ(ra.head_on, 3u);
  EXPECT_GT(ra.seconds, 0.0);
  EXPECT_EQ(ra.file, a / "pairs.csv");
  const std::string text = slurp(a / "pairs.csv");
  EXPECT_EQ(text, slurp(b / "pairs.csv"));
  EXPECT_NE(text, slurp(o / "pairs.csv"));
  EXPECT_THAT(text, testing::StartsWith("# granbench "));
  EXPECT_THAT(text, testing::HasSubstr(
                        ": case pairs_test; reduced units\n"
                        "kind,speed,impact,energy_ratio,eps_n,eps_t,px_before,py_before,px_after,py_after,"
                        "L_before,L_after\n"));
  for (const auto& d : {a, b, o})
    std::filesystem::remove_all(d);
}

TEST(Pairs, RowsFollowTheDrawsAndTheConservationLaws) {
  const auto c = pairs_case(15, 3);
  const auto dir = temp_dir("conservation");
  run_pairs(c, dir);
  const auto rows = read_rows(dir / "pairs.csv");
  const auto draws = draw_pairs(c.pairs);
  ASSERT_EQ(rows.size(), 18u);
  for (std::size_t k = 0; k < rows.size(); ++k) {
    const auto& r = rows[k];
    ASSERT_EQ(r.v.size(), 11u);
    EXPECT_EQ(r.kind, k < 15 ? "random" : "head_on");
    if (k < 15) {
      EXPECT_EQ(r.v[speed], draws[k].speed);  // %.17g round-trips
      EXPECT_EQ(r.v[impact], draws[k].impact);
    }
    const double v = r.v[speed];
    // Before: disk 0 at (-d/2, -b/2) with (v/2, 0), disk 1 at (d/2, b/2) with (-v/2, 0), m = 1:
    // P = 0 and L = sum m (x vy - y vx) = b v / 2 = impact v. Scale: the disks' |p| summed, = v.
    EXPECT_EQ(r.v[px_before], 0.0);
    EXPECT_EQ(r.v[py_before], 0.0);
    EXPECT_NEAR(r.v[L_before], r.v[impact] * v, 1e-14 * v);
    EXPECT_NEAR(r.v[px_after], r.v[px_before], 1e-12 * v) << "row " << k;
    EXPECT_NEAR(r.v[py_after], r.v[py_before], 1e-12 * v) << "row " << k;
    EXPECT_NEAR(r.v[L_after], r.v[L_before], 1e-10 * v) << "row " << k;
    EXPECT_GT(r.v[energy_ratio], 0.0);
    EXPECT_LT(r.v[energy_ratio], 1.0);
  }
  std::filesystem::remove_all(dir);
}

TEST(Pairs, HeadOnRowsAreSimCollideAtTheirSpeedAndLoseEpsNSquared) {
  const auto c = pairs_case(1, 5);
  const auto dir = temp_dir("head_on");
  run_pairs(c, dir);
  const auto rows = read_rows(dir / "pairs.csv");
  ASSERT_EQ(rows.size(), 4u);
  const double lo = 30.0 / 3e5, hi = 80.0 / 3e5;
  const double speeds[] = {lo, 0.5 * (lo + hi), hi};
  for (std::size_t k = 0; k < 3; ++k) {
    const auto& r = rows[k + 1];
    EXPECT_EQ(r.kind, "head_on");
    EXPECT_NEAR(r.v[speed], speeds[k], 1e-15 * hi);
    EXPECT_EQ(r.v[impact], 0.0);
    CollisionSetup s;
    s.v = r.v[speed];
    s.law = contact::make_law(c.model);
    const auto direct = collide(s);
    EXPECT_EQ(r.v[eps_n], direct.eps_n);
    EXPECT_TRUE(std::isnan(r.v[eps_t]));
    // Head-on, zero total momentum: both disks keep opposite velocities along x, so E'/E = eps_n^2 (paper
    // Sec. IV A) up to round-off.
    EXPECT_NEAR(r.v[energy_ratio], r.v[eps_n] * r.v[eps_n], 1e-12);
  }
  std::filesystem::remove_all(dir);
}

TEST(Pairs, TheOnsetKeyReachesEveryCollision) {
  // run.onset = "exact" (sim/contact/onset.hpp) in a [pairs] case: each head-on row is sim::collide with the
  // same onset, and its eps_n lies closer to the finely integrated restitution (LinearDashpot::paper_eps_n)
  // than without the correction.
  auto c = pairs_case(1, 5);
  auto exact = c;
  exact.run.onset = core::Onset::exact;
  const auto plain = collide_pairs(c);
  const auto corrected = collide_pairs(exact);
  ASSERT_EQ(corrected.size(), 4u);
  for (std::size_t k = 1; k < 4; ++k) {
    CollisionSetup s;
    s.v = corrected[k].draw.speed;
    s.law = contact::make_law(c.model);
    s.onset = core::Onset::exact;
    EXPECT_EQ(corrected[k].result.eps_n, collide(s).eps_n);
    const double reference = contact::LinearDashpot::paper_eps_n(10.0, s.v);  // pairs_case's A
    EXPECT_LT(std::abs(corrected[k].result.eps_n - reference), std::abs(plain[k].result.eps_n - reference));
  }
}

TEST(Pairs, ASceneCaseIsRejected) {
  core::Case c;
  c.file = "scene.toml";
  EXPECT_THAT([&] { run_pairs(c, temp_dir("scene")); },
              testing::ThrowsMessage<InputError>(testing::HasSubstr("scene.toml: not a [pairs] case")));
}

}  // namespace
}  // namespace gb::sim
