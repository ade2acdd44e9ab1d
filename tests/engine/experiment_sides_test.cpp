// SPDX-License-Identifier: MIT
// An experiment case's model sides run by LAMMPS (PipelineControl::side_engine = "lammps", docs/lammps.md
// "Experiment cases"): a small apparatus filmed, measured, and its sides (model, true_state) run in LAMMPS in
// place of the native engine, then scored as native sides are. Label heavy (a film is made; ~1 min).
#include <gtest/gtest.h>

#include <algorithm>
#include <cstdlib>
#include <fstream>
#include <nlohmann/json.hpp>
#include <sstream>

#include "../common/temp_dir.hpp"
#include "compare/scorecard.hpp"
#include "core/case.hpp"
#include "core/trajectory.hpp"
#include "engine/lammps.hpp"
#include "pipeline/pipeline.hpp"

namespace {

namespace fs = std::filesystem;

class ExperimentSides : public gb::test::TempDirTest {
 protected:
  ExperimentSides() : TempDirTest("gb_lammps_sides_") {}
};

TEST_F(ExperimentSides, LammpsRunsTheModelSidesAndTheyScoreAsNativeOnes) {
  const char* path = std::getenv("PATH");
  if (!gb::engine::find_program("lmp", path != nullptr ? path : "")) {
    GTEST_SKIP() << "lmp not found on PATH: install Debian's `lammps` to run this test";
  }
  // tests/app/experiment_test.cpp's small apparatus (20 + 20 disks released 5 cm up the ramps), with a
  // spread of radii, so that the true state's side has unequal radii.
  write("apparatus.toml", R"(name = "small-apparatus"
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
radius_spread = 0.001
[[initial.release.cluster]]
n = 20
side = "right"
up_slope = 5.0
radius_spread = 0.001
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
)");
  // The model from the measured state against the true state up to the impact (no contacts between the
  // clusters yet): E_T within 2 %, the measured velocities' error squared, as natively.
  const auto c = gb::core::load_case(write("case.toml", R"(name = "small"
[units]
system = "physical"
[experiment]
apparatus = "apparatus.toml"
plate_origin = [25.0, 25.0]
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
)"));
  gb::pipeline::PipelineControl control;
  control.side_engine = "lammps";
  const auto r = gb::pipeline::run_pipeline(c, dir_ / "run", control);
  ASSERT_FALSE(r.interrupted);
  for (const char* side : {"model", "true_state"}) {
    const gb::core::TrajectoryReader t(dir_ / "run" / side / "trajectory.h5");
    EXPECT_EQ(t.engine(), "lammps") << side;
    EXPECT_TRUE(t.complete()) << side;
  }
  // the true state keeps the apparatus's radii, which the LAMMPS types carry
  const gb::core::TrajectoryReader truth(dir_ / "run" / "true_state" / "trajectory.h5");
  const auto& radii = truth.radius();
  EXPECT_NE(*std::min_element(radii.begin(), radii.end()), *std::max_element(radii.begin(), radii.end()));
  ASSERT_EQ(r.score.targets.size(), 1u);
  EXPECT_EQ(r.score.targets[0].score.status, gb::compare::Status::pass)
      << r.score.targets[0].score.measured.value << " " << r.score.targets[0].score.error;
}

}  // namespace
