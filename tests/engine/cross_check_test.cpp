// SPDX-License-Identifier: MIT
// The engine cross-check (rms_log_energy with against = "lammps", docs/lammps.md): the pipeline's second run
// in RUN_DIR/engines/lammps, read as the same curve a reference folder gives; skipped with its reason (never
// pass or fail) when LAMMPS is not run, an error when it failed; the baseline ignores skipped targets and
// only them; and a small collision in LAMMPS against the native run (skipped without lmp).
#include <gtest/gtest.h>

#include <atomic>
#include <chrono>
#include <cmath>
#include <cstdlib>
#include <fstream>
#include <string>
#include <thread>
#include <vector>

#include "../common/temp_dir.hpp"
#include "compare/metric.hpp"
#include "compare/run_data.hpp"
#include "compare/scorecard.hpp"
#include "core/case.hpp"
#include "core/error.hpp"
#include "engine/lammps.hpp"
#include "pipeline/pipeline.hpp"
#include "sim/run.hpp"

namespace {

namespace fs = std::filesystem;
using gb::compare::Status;

// Two clusters of 12 disks meeting head-on at 0.02 sigma/tau (reduced units), 1200 tau: impact at ~50 tau, the
// front through both clusters by ~600 tau.
const std::string scene = R"(name = "xc"
[box]
width = 60.0
height = 30.0
walls = "specular"
[initial]
source = "clusters"
[initial.clusters]
shape = "circle"
n = 12
packing = "hex_expanded"
phi0 = 0.71
seed = 3
v0 = 0.01
gap = 1.0
[model]
law = "hertz_viscoelastic"
A = 10.0
beta = 1.0
mu = 0.5
[run]
t_end = 1200.0
observe_interval = 5.0
frame_interval = 600.0
threads = 1
)";

const std::string lammps_target = R"(
[[target]]
metric = "rms_log_energy"
against = "lammps"
expected = 0.0
tolerance = 0.15
)";

class CrossCheck : public gb::test::TempDirTest {
 protected:
  CrossCheck() : TempDirTest("gb_xcheck_") {}
  gb::core::Case load(const std::string& text, const std::vector<std::string>& set = {}) {
    gb::core::CaseOptions o;
    o.set = set;
    return gb::core::load_case(write("case.toml", text), o);
  }
  static const gb::compare::TargetScore& only(const gb::compare::CaseScore& s) {
    EXPECT_EQ(s.targets.size(), 1u);
    return s.targets.front();
  }
  // The pipeline's score with PATH set to `path` (restored after).
  gb::compare::CaseScore pipeline_with_path(const gb::core::Case& c, const std::string& path,
                                            bool native_only) {
    const char* old = std::getenv("PATH");
    const std::string saved = old != nullptr ? old : "";
    ::setenv("PATH", path.c_str(), 1);
    gb::pipeline::PipelineControl control;
    control.native_only = native_only;
    auto r = gb::pipeline::run_pipeline(c, dir_ / "run", control);
    ::setenv("PATH", saved.c_str(), 1);
    return r.score;
  }
};

TEST_F(CrossCheck, AgainstLammpsReadsTheEngineFolderAsAReferenceFolderIsRead) {
  // The "engine" run is the native one with A = 9 (a 10 % change of the damping): the two targets must give
  // the same number to the bit, and a clearly nonzero one.
  const auto other = dir_ / "run" / "engines" / "lammps";
  const auto c = load(scene + lammps_target +
                      fmt::format(R"(
[[target]]
metric = "rms_log_energy"
against = "reference"
reference = "{}"
expected = 0.0
tolerance = 0.15
)",
                                  other.string()));
  gb::sim::run_case(c, dir_ / "run", {});
  gb::sim::run_case(load(scene, {"model.A=9.0"}), other, {});
  const auto s = gb::compare::score_run(gb::compare::load_run(dir_ / "run"));
  ASSERT_EQ(s.targets.size(), 2u);
  const auto& a = s.targets[0].score;
  const auto& b = s.targets[1].score;
  ASSERT_NE(a.status, Status::error) << a.error;
  EXPECT_EQ(a.measured.value, b.measured.value);
  EXPECT_EQ(a.measured.uncertainty, b.measured.uncertainty);
  EXPECT_GT(a.measured.value, 0.01);
  // The same run as its own engine run: ln E_T/E0 identical at every row.
  fs::remove_all(other);
  gb::sim::run_case(load(scene), other, {});
  const auto same = gb::compare::score_run(gb::compare::load_run(dir_ / "run"));
  EXPECT_EQ(same.targets[0].score.measured.value, 0.0);
  EXPECT_EQ(same.targets[0].score.status, Status::pass);
}

TEST_F(CrossCheck, WithoutTheLammpsRunTheTargetIsSkippedWithTheReason) {
  const auto c = load(scene + lammps_target);
  const auto empty = dir_ / "no-programs";
  fs::create_directories(empty);
  const auto absent = pipeline_with_path(c, empty.string(), false);
  const auto& t = only(absent);
  EXPECT_EQ(t.score.status, Status::skipped);
  EXPECT_NE(t.score.error.find("lmp not found: apt-get install lammps"), std::string::npos) << t.score.error;
  EXPECT_FALSE(gb::compare::fails_gate(t.score.status));
  gb::compare::Scorecard card;
  card.cases.push_back(absent);
  const auto tally = gb::compare::tally(card);
  EXPECT_EQ(tally.skipped, 1);
  EXPECT_EQ(tally.pass + tally.fail + tally.error, 0);
  EXPECT_EQ(tally.gate_failures(), 0);
  EXPECT_NE(gb::compare::format_table(card).find("1 skipped"), std::string::npos);

  const auto asked = pipeline_with_path(c, empty.string(), true);
  EXPECT_EQ(only(asked).score.status, Status::skipped);
  EXPECT_NE(only(asked).score.error.find("not run: --native-only"), std::string::npos);

  // A LAMMPS run that failed is an error (it fails the gate), naming what LAMMPS said.
  const auto dir = gb::compare::engine_run_dir(dir_ / "run", "lammps");
  fs::remove(dir / gb::compare::engine_skipped_file);
  std::ofstream(dir / gb::compare::engine_failed_file) << "lmp exited with status 1: ERROR: Lost atoms\n";
  const auto failed = gb::compare::score_run(gb::compare::load_run(dir_ / "run"));
  EXPECT_EQ(only(failed).score.status, Status::error);
  EXPECT_NE(only(failed).score.error.find("Lost atoms"), std::string::npos) << only(failed).score.error;
  // No folder at all (a run made by `granbench run`): an error saying who makes it.
  fs::remove_all(dir);
  const auto none = gb::compare::score_run(gb::compare::load_run(dir_ / "run"));
  EXPECT_EQ(only(none).score.status, Status::error);
  EXPECT_NE(only(none).score.error.find("no LAMMPS run of this case"), std::string::npos);
}

TEST_F(CrossCheck, TheBaselineIgnoresSkippedTargetsAndOnlyThem) {
  const auto card_with = [](Status status, double value) {
    gb::compare::Scorecard card;
    gb::compare::CaseScore c;
    c.name = "xc";
    c.variant = "full";
    gb::compare::TargetScore t;
    t.target.index = 0;
    t.target.metric = "rms_log_energy";
    t.target.tolerance = 0.15;
    t.target.baseline_tolerance = 0.02;
    t.score.status = status;
    t.score.measured.value = value;
    if (status == Status::skipped) t.score.error = "lmp not found: apt-get install lammps";
    c.targets.push_back(t);
    card.cases.push_back(c);
    return card;
  };
  const double nan = std::nan("");
  // Skipped here, a value in the baseline: not compared, listed as skipped.
  const auto skipped =
      gb::compare::check_baseline(card_with(Status::skipped, nan), card_with(Status::pass, 0.1));
  EXPECT_TRUE(skipped.drifts.empty());
  ASSERT_EQ(skipped.skipped.size(), 1u);
  EXPECT_NE(skipped.skipped[0].find("lmp not found"), std::string::npos);
  // A value here, skipped in the baseline: the baseline has no value for it (missing), no drift.
  const auto missing =
      gb::compare::check_baseline(card_with(Status::pass, 0.1), card_with(Status::skipped, nan));
  EXPECT_TRUE(missing.drifts.empty());
  EXPECT_EQ(missing.missing.size(), 1u);
  // Two values: compared as before, 0.03 > 0.02 allowed is a drift.
  const auto moved = gb::compare::check_baseline(card_with(Status::pass, 0.13), card_with(Status::pass, 0.1));
  EXPECT_EQ(moved.drifts.size(), 1u);
  // The status survives the scorecard's file.
  gb::compare::write_scorecard(dir_ / "card.json", card_with(Status::skipped, nan));
  const auto back = gb::compare::read_scorecard(dir_ / "card.json");
  EXPECT_EQ(back.cases[0].targets[0].score.status, Status::skipped);
  EXPECT_EQ(back.cases[0].targets[0].score.error, "lmp not found: apt-get install lammps");
}

TEST_F(CrossCheck, LammpsAgreesWithTheNativeRunOnASmallCollision) {
  const char* path = std::getenv("PATH");
  if (!gb::engine::find_program("lmp", path != nullptr ? path : "")) {
    GTEST_SKIP() << "lmp not found on PATH: install Debian's `lammps` to run this test";
  }
  const auto s = pipeline_with_path(load(scene + lammps_target), path, false);
  const auto& t = only(s);
  ASSERT_NE(t.score.status, Status::error) << t.score.error;
  ASSERT_NE(t.score.status, Status::skipped) << t.score.error;
  RecordProperty("rms_log_energy", fmt::format("{:.4g}", t.score.measured.value));
  // Two engines, two models (docs/lammps.md's differences): not the same curve, but close on 24 disks whose
  // collisions are few (measured 8.8e-4; the bundled 160- and 600-disk scenes, 0.099 and 0.078).
  EXPECT_GT(t.score.measured.value, 1e-6);
  EXPECT_LT(t.score.measured.value, 0.01);
  EXPECT_TRUE(fs::exists(gb::compare::engine_run_dir(dir_ / "run", "lammps") / "trajectory.h5"));
  EXPECT_GT(s.stage_s.at("lammps"), 0.0);
}

TEST_F(CrossCheck, AnInterruptStopsLammpsAndTheCaseIsNotScored) {
  const char* path = std::getenv("PATH");
  if (!gb::engine::find_program("lmp", path != nullptr ? path : "")) {
    GTEST_SKIP() << "lmp not found on PATH: install Debian's `lammps` to run this test";
  }
  const auto c = load(scene + lammps_target);
  std::atomic<bool> stop = false;
  const auto screen = gb::compare::engine_run_dir(dir_ / "run", "lammps") / "lammps" / "screen.lammps";
  // SIGINT's flag, set once LAMMPS has started (its screen file exists): the native run is over by then.
  std::thread interrupt([&stop, &screen] {
    for (int i = 0; i < 2000 && !fs::exists(screen); ++i)
      std::this_thread::sleep_for(std::chrono::milliseconds(5));
    stop = true;
  });
  gb::pipeline::PipelineControl control;
  control.stop = &stop;
  const auto r = gb::pipeline::run_pipeline(c, dir_ / "run", control);
  interrupt.join();
  ASSERT_TRUE(fs::exists(screen)) << "LAMMPS did not start";
  EXPECT_TRUE(r.interrupted);
  EXPECT_TRUE(r.score.targets.empty()) << "an interrupted case is not scored";
  EXPECT_FALSE(fs::exists(gb::compare::engine_run_dir(dir_ / "run", "lammps") / "trajectory.h5"));
  EXPECT_TRUE(fs::exists(dir_ / "run" / "trajectory.h5")) << "the native run stands";
}

TEST_F(CrossCheck, AnExperimentsLammpsSidesWithoutLmpAreExitTwoBeforeAnythingRuns) {
  // PipelineControl::side_engine = "lammps" runs an experiment's model sides in LAMMPS; without lmp (PATH
  // emptied here) it is bad input before the film is made or anything is written, and an unknown engine too.
  write("apparatus.toml", R"(name = "app"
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
n = 5
side = "left"
[[initial.release.cluster]]
n = 5
side = "right"
[run]
t_end = 1.0
frame_interval = 0.01
)");
  const auto c = gb::core::load_case(write("exp.toml", R"(name = "exp"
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
)"));
  const char* old_path = std::getenv("PATH");
  const std::string saved = old_path != nullptr ? old_path : "";
  ::setenv("PATH", (dir_ / "nothing").c_str(), 1);
  for (const auto& [engine, says] : std::vector<std::pair<std::string, std::string>>{
           {"lammps", "apt-get install lammps"}, {"bogus", "not known"}}) {
    gb::pipeline::PipelineControl control;
    control.side_engine = engine;
    try {
      gb::pipeline::run_pipeline(c, dir_ / "run", control);
      ADD_FAILURE() << "no error for " << engine;
    } catch (const gb::InputError& e) {
      EXPECT_NE(std::string(e.what()).find(says), std::string::npos) << e.what();
      EXPECT_NE(std::string(e.what()).find("exp.toml"), std::string::npos) << e.what();
    }
    EXPECT_FALSE(fs::exists(dir_ / "run")) << "nothing runs";
  }
  ::setenv("PATH", saved.c_str(), 1);
}

}  // namespace
