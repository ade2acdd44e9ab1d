// SPDX-License-Identifier: MIT
// End-to-end: the granbench command as a user calls it, its exit codes and messages.
#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <string>

#include "core/trajectory.hpp"
#include "tests/common/run_cli.hpp"
#include "tests/common/temp_dir.hpp"

namespace {

using testing::HasSubstr;

using gb::test::granbench;
using gb::test::run_command;

class Cli : public gb::test::TempDirTest {
 protected:
  Cli() : TempDirTest("gb_cli_") {}
};

const std::string small_case = R"(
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
t_end = 2000.0
observe_interval = 50.0
frame_interval = 500.0
)";

TEST_F(Cli, RunWritesATrajectoryWithTheResolvedCase) {
  const auto c = write("case.toml", small_case);
  const auto r = granbench("run " + c.string() + " --out " + (dir_ / "out").string());
  ASSERT_EQ(r.status, 0) << r.output;
  EXPECT_THAT(r.output, HasSubstr("24 disks, realised phi0 = 0.7100"));
  const gb::core::TrajectoryReader t(dir_ / "out" / "trajectory.h5");
  EXPECT_EQ(t.n_disks(), 24u);
  EXPECT_EQ(t.n_frames(), 5u);  // t = 0, 500, ..., 2000
  EXPECT_TRUE(t.complete());
  EXPECT_THAT(t.case_toml(), HasSubstr("law = 'hertz_viscoelastic'"));
  const auto e = t.observable("E_T");
  // E_T(0) = 24 * (1/2) v0^2
  EXPECT_NEAR(e.value.front(), 12.0 * 1e-6, 1e-18);
  EXPECT_LT(e.value.back(), e.value.front());  // they collided and dissipated
  // observables.csv: two comment lines, the header, one row per observation
  std::ifstream csv(dir_ / "out" / "observables.csv");
  std::string line;
  std::vector<std::string> lines;
  while (std::getline(csv, line))
    lines.push_back(line);
  ASSERT_EQ(lines.size(), 3 + e.value.size());
  EXPECT_EQ(lines[2], "step,time,E_T,E_R,momentum_x,momentum_y,angular_momentum,contacts,max_overlap");
  EXPECT_THAT(lines[3], testing::StartsWith("0,0,1.2e-05,"));
}

TEST_F(Cli, AnInterruptedRunKeepsWhatWasDone) {
  std::string text = small_case;
  text.replace(text.find("t_end = 2000.0"), 14, "t_end = 1e9");  // hours of simulated time
  const auto c = write("long.toml", text);
  // SIGINT after 3 s (time to start and write a first frame on a loaded machine); --preserve-status passes
  // granbench's own exit status through.
  const auto r = run_command("timeout --preserve-status -s INT 3 " + std::string(GB_EXE) + " run " +
                             c.string() + " --quiet --out " + (dir_ / "out").string());
  EXPECT_EQ(r.status, 130) << r.output;
  EXPECT_THAT(r.output, HasSubstr("interrupted: what was done is kept"));
  const gb::core::TrajectoryReader t(dir_ / "out" / "trajectory.h5");
  EXPECT_FALSE(t.complete());
  EXPECT_GE(t.n_frames(), 1u);
  EXPECT_GT(t.observable("E_T").value.size(), 1u);
}

TEST_F(Cli, BadCaseExitsTwoNamingFileAndKey) {
  std::string text = small_case;
  text.replace(text.find("width = 60.0"), 12, "width = -60.0");
  const auto c = write("bad.toml", text);
  const auto r = granbench("run " + c.string() + " --out " + (dir_ / "out").string());
  EXPECT_EQ(r.status, 2);
  EXPECT_THAT(r.output, HasSubstr("bad.toml:4: box.width = -60.0: must be > 0"));
  EXPECT_FALSE(std::filesystem::exists(dir_ / "out" / "trajectory.h5"));
}

TEST_F(Cli, BoxTooSmallForTheClustersExitsTwo) {
  std::string text = small_case;
  text.replace(text.find("width = 60.0"), 12, "width = 10.0");
  const auto r = granbench("run " + write("small_box.toml", text).string() + " --out " + dir_.string());
  EXPECT_EQ(r.status, 2);
  EXPECT_THAT(r.output, HasSubstr("lies outside the box"));
}

TEST_F(Cli, OverlappingCsvDisksAndUnreadableCsvExitTwo) {
  const auto csv = write("ic.csv",
                         "# units: length=sigma velocity=sigma/tau angular_velocity=rad/tau\n"
                         "id,x,y,vx,vy,omega,radius\n1,10,10,0,0,0,1\n2,11,10,0,0,0,1\n");
  const std::string base = "[box]\nwidth = 50.0\nheight = 50.0\n[initial]\nsource = \"csv\"\nfile = \"";
  const auto c = write("csv.toml", base + csv.string() + "\"\n[run]\nt_end = 10.0\ndt = 0.1\n");
  auto r = granbench("run " + c.string() + " --out " + dir_.string());
  EXPECT_EQ(r.status, 2);
  EXPECT_THAT(r.output, HasSubstr("ic.csv: disks 1 and 2 overlap by 1 sigma"));
  const auto missing = write("missing.toml", base + "nope.csv\"\n[run]\nt_end = 10.0\n");
  r = granbench("run " + missing.string() + " --out " + dir_.string());
  EXPECT_EQ(r.status, 2);
  EXPECT_THAT(r.output, HasSubstr("nope.csv: cannot open initial-conditions CSV"));
}

TEST_F(Cli, CollideJsonHasTheDocumentedKeysAndElasticValues) {
  const auto r = granbench("collide --v 3.2e-4 --A 0 --mu 0 --json");
  ASSERT_EQ(r.status, 0) << r.output;
  const auto j = nlohmann::json::parse(r.output);
  for (const char* key : {"eps_n", "eps_t", "energy_ratio", "contact_time", "max_overlap"}) {
    EXPECT_TRUE(j.contains(key)) << key;
  }
  EXPECT_NEAR(j["eps_n"].get<double>(), 1.0, 1e-4);
  EXPECT_TRUE(j["eps_t"].is_null());  // head-on: no tangential velocity to restitute
  const auto phys = granbench("collide --v 52cm/s --json");
  ASSERT_EQ(phys.status, 0) << phys.output;
  EXPECT_NEAR(nlohmann::json::parse(phys.output)["v"].get<double>(), 52.0 / 3e5, 1e-15);
}

TEST_F(Cli, BadFlagsExitTwo) {
  EXPECT_EQ(granbench("collide --v 1e-4 --b 3").status, 2);
  EXPECT_EQ(granbench("collide --v fast").status, 2);
  EXPECT_EQ(granbench("frobnicate").status, 2);
  EXPECT_EQ(granbench("run /nonexistent/case.toml").status, 2);
}

}  // namespace
