// SPDX-License-Identifier: MIT
// End-to-end: an experiment case through `granbench pipeline`: a small apparatus filmed with dry ice's
// imperfections, the film measured (impact frame, detection, PIV), the paper's model run from the measured
// state and from the true one; and the bad inputs of an experiment case, each exit 2 naming what is missing.
#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <sstream>
#include <string>
#include <vector>

#include "core/trajectory.hpp"
#include "tests/common/run_cli.hpp"
#include "tests/common/temp_dir.hpp"

namespace {

using testing::HasSubstr;

using gb::test::granbench;

class Experiment : public gb::test::TempDirTest {
 protected:
  Experiment() : TempDirTest("gb_experiment_") {}
};

// Two half-disk clusters of 20 disks released 5 cm up opposite ramps; filmed from 0.6 s (when both are on
// the plate) through 0.25 s after they meet, on a camera that sees the plate only (800 x 800 px).
const std::string apparatus = R"(name = "small-apparatus"
[units]
system = "physical"
[box]
width = 111.0
height = 111.0
[field]
[field.ramps]
plate = [61.0, 61.0]
[initial]
source = "release"
[[initial.release.cluster]]
n = 20
side = "left"
up_slope = 5.0
[[initial.release.cluster]]
n = 20
side = "right"
up_slope = 5.0
[run]
t_end = 1.15
observe_interval = 0.001
frame_interval = 0.01
[film]
size = [800, 800]
start = 0.6
[film.imperfections]
texture = 0.3
noise = 4.0
brightness_spread = 0.7
opacity_min = 0.6
background = 30.0
background_gradient = 40.0
)";

const std::string experiment = R"(name = "small"
[units]
system = "physical"
[experiment]
apparatus = "apparatus.toml"
plate_origin = [25.0, 25.0]
ensemble = 2
[box]
width = 61.0
height = 61.0
[run]
t_end = 0.2
observe_interval = 0.001
frame_interval = 0.01
[[target]]
metric = "rms_log_energy"
against = "reference"
reference_side = "true_state"
window = [-0.05, 0.0]
expected = [0.0, 0.02]
)";

std::string read(const std::filesystem::path& p) {
  std::ifstream in(p);
  std::ostringstream os;
  os << in.rdbuf();
  return os.str();
}

TEST_F(Experiment, TheChainMeasuresTheFilmAndRunsTheModelFromIt) {
  write("apparatus.toml", apparatus);
  const auto c = write("case.toml", experiment);
  const auto out = dir_ / "run" / "small";
  const auto r = granbench("pipeline " + c.string() + " --out " + out.string());
  ASSERT_EQ(r.status, 0) << r.output;
  // Detection found every disk of the frame before the impact, once.
  const auto m = nlohmann::json::parse(read(out / "experiment" / "measured.json"));
  EXPECT_EQ(m.at("disks").get<int>(), 40);
  EXPECT_EQ(m.at("clusters").at(0).get<int>(), 20);
  EXPECT_EQ(m.at("clusters").at(1).get<int>(), 20);
  // The clusters meet at about 52 cm/s (5 cm up the ramps, docs/model.md): each moves at 45-60 cm/s.
  EXPECT_GT(m.at("impact_speed_cm_s").at(0).get<double>(), 45.0);
  EXPECT_LT(m.at("impact_speed_cm_s").at(0).get<double>(), 60.0);
  EXPECT_LT(m.at("impact_speed_cm_s").at(1).get<double>(), -45.0);
  // The model from the measured state against the apparatus itself up to the impact: E_T(t) the same within
  // 2 % (the target, before t = 0), the measured velocities' error (detect: ~1 % of 52 cm/s) squared.
  const auto card = nlohmann::json::parse(read(out / "scorecard.json"));
  const auto& t = card.at("cases").at(0).at("targets").at(0);
  EXPECT_EQ(t.at("status").get<std::string>(), "pass") << t.dump(2);
  // Every side ran, and the ensemble; the film is cached beside the run folder and reused.
  for (const char* side : {"model", "true_state", "model/ensemble/001", "model/ensemble/002"})
    EXPECT_TRUE(gb::core::TrajectoryReader(out / side / "trajectory.h5").complete()) << side;
  const auto again = granbench("pipeline " + c.string() + " --out " + out.string());
  ASSERT_EQ(again.status, 0) << again.output;
  EXPECT_THAT(again.output, HasSubstr("(cached)"));
}

TEST_F(Experiment, BadFilmsAreNamed) {
  const auto with_film = [this](const std::string& film_lines) {
    std::string text = experiment;
    text.replace(text.find("apparatus = \"apparatus.toml\""), 28, film_lines);
    return write("case.toml", text);
  };
  // A film that is not there.
  auto c = with_film("film = \"missing.h5\"");
  auto r = granbench("pipeline " + c.string() + " --out " + (dir_ / "o1").string());
  EXPECT_EQ(r.status, 2);
  EXPECT_THAT(r.output, HasSubstr(c.string() + ": experiment.film = \"" + (dir_ / "missing.h5").string() +
                                  "\": no such file or folder"));
  // A folder of images has no camera: without px_per_cm the case says so.
  std::filesystem::create_directories(dir_ / "frames");
  write("frames/frame_0000.pgm", "P5\n4 4\n255\n" + std::string(16, '\0'));
  write("frames/frame_0001.pgm", "P5\n4 4\n255\n" + std::string(16, '\0'));
  c = with_film("film = \"frames\"");
  r = granbench("pipeline " + c.string() + " --out " + (dir_ / "o2").string());
  EXPECT_EQ(r.status, 2);
  EXPECT_THAT(r.output, HasSubstr(c.string() + ": experiment film"));
  EXPECT_THAT(r.output, HasSubstr("px_per_cm"));
  // An impact frame outside the film.
  c = with_film("film = \"frames\"\npx_per_cm = 12.5\nfps = 100.0\nimpact_frame = 40");
  r = granbench("pipeline " + c.string() + " --out " + (dir_ / "o3").string());
  EXPECT_EQ(r.status, 2);
  EXPECT_THAT(r.output, HasSubstr(c.string() + ": experiment.impact_frame = 40: outside the film's frames"));
}

}  // namespace
