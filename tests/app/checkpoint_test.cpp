// SPDX-License-Identifier: MIT
// Checkpoints and resume, end to end: a run killed with SIGKILL at a random moment and resumed with
// `granbench run --resume` writes the same bytes, dataset by dataset, as the uninterrupted run (the
// expectation: the uninterrupted run itself, made without checkpoints); and a run killed at random times
// never leaves a trajectory.h5 or observables.csv that reads as complete when it is not.
#include <fmt/core.h>
#include <gtest/gtest.h>

#include <chrono>
#include <fstream>
#include <random>
#include <sstream>
#include <thread>

#include "core/trajectory.hpp"
#include "sim/checkpoint.hpp"
#include "tests/app/h5_compare.hpp"
#include "tests/app/spawn.hpp"
#include "tests/common/run_cli.hpp"
#include "tests/common/temp_dir.hpp"

namespace gb::test {
namespace {

namespace fs = std::filesystem;

// Two clusters of 40 disks each colliding head-on (the paper's geometry, reduced units): ~1 s of running.
std::string ckpt_case(double t_end) {
  return fmt::format(R"(name = "ckpt"
[box]
width = 120.0
height = 60.0
walls = "specular"
[initial]
source = "clusters"
[initial.clusters]
shape = "circle"
n = 40
packing = "hex_expanded"
phi0 = 0.71
seed = 3
v0 = 1e-3
gap = 0.5
[model]
law = "hertz_viscoelastic"
A = 10.0
beta = 1.0
mu = 0.5
[run]
t_end = {}
dt = "auto"
observe_interval = 20.0
frame_interval = 200.0
)",
                     t_end);
}

std::string slurp(const fs::path& p) {
  std::ifstream in(p, std::ios::binary);
  std::ostringstream s;
  s << in.rdbuf();
  return s.str();
}

void spit_case(const fs::path& p, const std::string& text) {
  fs::create_directories(p.parent_path());
  std::ofstream(p) << text;
}

bool has_checkpoint(const fs::path& dir) {
  return sim::latest_checkpoint(dir).has_value();
}

std::vector<std::string> leftovers(const fs::path& dir) {
  std::vector<std::string> out;
  if (!fs::exists(dir)) return out;
  for (const auto& e : fs::directory_iterator(dir)) {
    const auto name = e.path().filename().string();
    if (name.find(".tmp-") != std::string::npos || name.rfind("checkpoint-", 0) == 0) out.push_back(name);
  }
  return out;
}

// Waits (up to 20 s) for out's first complete checkpoint or for the process to end.
void wait_for_checkpoint(pid_t pid, const fs::path& out) {
  const auto deadline = std::chrono::steady_clock::now() + std::chrono::seconds(20);
  while (!has_checkpoint(out) && !has_exited(pid) && std::chrono::steady_clock::now() < deadline)
    std::this_thread::sleep_for(std::chrono::milliseconds(2));
}

class CheckpointTest : public TempDirTest {
 protected:
  CheckpointTest() : TempDirTest("gb_checkpoint_") {}

  // The uninterrupted run, without checkpoints.
  fs::path reference(const fs::path& case_file, const std::string& sets) {
    const auto out = dir_ / "reference";
    const auto r = granbench(quoted("run", case_file.string(), "--out", out.string(), "--quiet") + sets +
                             " --set run.checkpoint_wall_interval=0");
    EXPECT_EQ(r.status, 0) << r.output;
    return out;
  }

  // Starts a checkpointing run, waits for its first checkpoint, then kills it after a random delay (seeded);
  // resumes it and compares every dataset and the CSV with the reference.
  void kill_resume_compare(const fs::path& case_file, const fs::path& ref, const std::string& sets,
                           unsigned seed, const std::string& label) {
    SCOPED_TRACE(label);
    const auto out = dir_ / label;
    std::vector<std::string> args{"run",   case_file.string(),          "--out", out.string(), "--quiet",
                                  "--set", "run.checkpoint_interval=40"};
    std::istringstream extra(sets);
    for (std::string w; extra >> w;) {
      if (w.front() == '\'') w = w.substr(1, w.size() - 2);
      args.push_back(w);
    }
    const pid_t pid = spawn_quiet(GB_EXE, args);
    ASSERT_GT(pid, 0);
    wait_for_checkpoint(pid, out);
    std::mt19937 rng(seed);
    std::this_thread::sleep_for(std::chrono::milliseconds(std::uniform_int_distribution<int>(0, 250)(rng)));
    ASSERT_TRUE(kill_and_reap(pid)) << "the run ended before it was killed: lengthen it";
    EXPECT_FALSE(fs::exists(out / "trajectory.h5"));
    EXPECT_FALSE(fs::exists(out / "observables.csv"));
    const auto cp = sim::latest_checkpoint(out);
    ASSERT_TRUE(cp.has_value());
    const auto step = sim::read_checkpoint(*cp).step;
    EXPECT_GT(step, 0);

    const auto r = granbench(quoted("run", case_file.string(), "--resume", out.string(), "--quiet") + sets);
    ASSERT_EQ(r.status, 0) << r.output;
    EXPECT_NE(r.output.find(fmt::format("resumed from the checkpoint at step {}", step)), std::string::npos)
        << r.output;
    const auto want = h5_datasets(ref / "trajectory.h5");
    const auto got = h5_datasets(out / "trajectory.h5");
    ASSERT_EQ(got.size(), want.size());
    for (const auto& [path, bytes] : want) {
      ASSERT_TRUE(got.contains(path)) << path;
      EXPECT_TRUE(got.at(path) == bytes) << "dataset /" << path << " differs after resuming at step " << step;
    }
    EXPECT_EQ(slurp(out / "observables.csv"), slurp(ref / "observables.csv"));
    EXPECT_TRUE(core::TrajectoryReader(out / "trajectory.h5").complete());
    EXPECT_EQ(leftovers(out), std::vector<std::string>{}) << "checkpoints and temporaries are removed";
  }
};

// Kills a checkpointing run at `kills` random moments (seeded, uniform over its start-up and run), and after
// each kill checks what is on disk: a trajectory.h5 or observables.csv only when complete and equal to the
// uninterrupted run's, and every checkpoint folder readable. Then a last run in the same folder must leave no
// temporary of the killed runs behind.
void kill_at_random_times(const fs::path& dir, int kills, unsigned seed) {
  const auto case_file = dir / "case.toml";
  spit_case(case_file, ckpt_case(800.0));
  const auto ref = dir / "reference";
  auto r = granbench(quoted("run", case_file.string(), "--out", ref.string(), "--quiet"));
  ASSERT_EQ(r.status, 0) << r.output;
  const auto want = h5_datasets(ref / "trajectory.h5");
  const auto want_csv = slurp(ref / "observables.csv");
  // How long a run takes here, start-up included: the kills fall uniformly in [0, 1.2 x that).
  const auto t0 = std::chrono::steady_clock::now();
  r = granbench(quoted("run", case_file.string(), "--out", (dir / "timing").string(), "--quiet", "--set",
                       "run.checkpoint_interval=40"));
  ASSERT_EQ(r.status, 0) << r.output;
  const double run_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  std::mt19937 rng(seed);
  const auto out = dir / "killed";
  int complete = 0, partial = 0;
  for (int k = 0; k < kills; ++k) {
    SCOPED_TRACE(fmt::format("kill {}", k));
    const pid_t pid = spawn_quiet(GB_EXE, {"run", case_file.string(), "--out", out.string(), "--quiet",
                                           "--set", "run.checkpoint_interval=40"});
    ASSERT_GT(pid, 0);
    const double delay = std::uniform_real_distribution<double>(0.0, 1.2 * run_s)(rng);
    std::this_thread::sleep_for(std::chrono::duration<double>(delay));
    kill_and_reap(pid);
    if (fs::exists(out / "trajectory.h5")) {
      const core::TrajectoryReader t(out / "trajectory.h5");
      EXPECT_TRUE(t.complete());
      EXPECT_TRUE(h5_datasets(out / "trajectory.h5") == want) << "a trajectory.h5 that is not the whole run";
      ++complete;
    } else {
      ++partial;
    }
    if (fs::exists(out / "observables.csv")) {
      EXPECT_EQ(slurp(out / "observables.csv"), want_csv);
    }
    if (const auto cp = sim::latest_checkpoint(out)) {
      EXPECT_NO_THROW(sim::read_checkpoint(*cp));
      EXPECT_FALSE(core::TrajectoryReader(*cp / sim::checkpoint_trajectory).complete());
    }
    if (k % 2 == 1) fs::remove_all(out);  // every other run starts in a folder a killed run left
  }
  testing::Test::RecordProperty("complete", complete);
  testing::Test::RecordProperty("killed_before_the_end", partial);
  r = granbench(quoted("run", case_file.string(), "--out", out.string(), "--quiet"));
  ASSERT_EQ(r.status, 0) << r.output;
  EXPECT_EQ(leftovers(out), std::vector<std::string>{});
  EXPECT_GT(partial, 0);
}

#ifndef GB_HEAVY

TEST_F(CheckpointTest, KilledAtRandomTimesNoOutputReadsCompleteWhenItIsNot) {
  kill_at_random_times(dir_, 6, 7);
}

// A full disk, as a file size limit: every writer of `run` fails with exit 2 and a message, and leaves no
// temporary file and no output.
TEST_F(CheckpointTest, AFullDiskFailsTheRunWithExitTwoAndRemovesItsTemporaries) {
  const auto case_file = write("case.toml", ckpt_case(3000.0));
  for (const rlim_t limit : {rlim_t{1000}, rlim_t{60000}}) {
    SCOPED_TRACE(limit);
    const auto out = dir_ / fmt::format("full{}", limit);
    std::string text;
    const int status = run_with_file_limit(
        GB_EXE,
        {"run", case_file.string(), "--out", out.string(), "--quiet", "--set", "run.checkpoint_interval=400"},
        limit, text);
    EXPECT_EQ(status, 2) << text;
    EXPECT_NE(text.find("granbench: error: "), std::string::npos) << text;
    EXPECT_NE(text.find(out.string()), std::string::npos) << "the message names the file: " << text;
    EXPECT_EQ(leftovers(out), std::vector<std::string>{});
    EXPECT_FALSE(fs::exists(out / "trajectory.h5"));
    EXPECT_FALSE(fs::exists(out / "observables.csv"));
  }
  // The other writers, each on inputs made without the limit: render (frames), piv (piv.h5, energy.csv),
  // detect (initial.csv, detect.json), score (scorecard.json).
  const auto run_dir = dir_ / "whole";
  auto r = granbench(quoted("run", case_file.string(), "--out", run_dir.string(), "--quiet"));
  ASSERT_EQ(r.status, 0) << r.output;
  const auto frames = dir_ / "frames";
  r = granbench(quoted("render", (run_dir / "trajectory.h5").string(), "--out", frames.string(), "--size",
                       "400x200", "--px-per-cm", "4", "--max-frames", "8"));
  ASSERT_EQ(r.status, 0) << r.output;
  struct Writer {
    std::vector<std::string> args;
    fs::path out;  // the folder that must hold no file afterwards
    rlim_t limit;
  };
  const auto o = [&](const char* name) { return dir_ / "limited" / name; };
  const Writer writers[] = {
      {{"render", (run_dir / "trajectory.h5").string(), "--out", o("render").string(), "--size", "400x200",
        "--px-per-cm", "4", "--max-frames", "8"},
       o("render"),
       60},
      {{"render", (run_dir / "trajectory.h5").string(), "--out", (o("render_h5") / "frames.h5").string(),
        "--size", "400x200", "--px-per-cm", "4", "--max-frames", "8"},
       o("render_h5"),
       20000},
      {{"piv", frames.string(), "--out", (o("piv") / "piv.h5").string()}, o("piv"), 3000},
      {{"detect", frames.string(), "--out", (o("detect") / "initial.csv").string(), "--report",
        (o("detect") / "detect.json").string()},
       o("detect"),
       100},
      {{"score", run_dir.string()}, {}, 100},
  };
  for (const auto& w : writers) {
    SCOPED_TRACE(w.args[0] + " " + w.out.string());
    std::string text;
    const int status = run_with_file_limit(GB_EXE, w.args, w.limit, text);
    EXPECT_EQ(status, 2) << text;
    EXPECT_NE(text.find("granbench: error: "), std::string::npos) << text;
    const auto folder = w.out.empty() ? run_dir : w.out;
    if (fs::exists(folder)) {
      for (const auto& e : fs::recursive_directory_iterator(folder)) {
        const auto name = e.path().filename().string();
        EXPECT_EQ(name.find(".tmp-"), std::string::npos) << e.path();
        if (!w.out.empty()) {
          EXPECT_TRUE(e.is_directory()) << "left " << e.path();
        }
      }
    }
    EXPECT_FALSE(fs::exists(run_dir / "scorecard.json"));
  }
}

TEST_F(CheckpointTest, SigkillThenResumeIsBitIdentical) {
  const auto case_file = write("case.toml", ckpt_case(3000.0));
  const auto ref = reference(case_file, "");
  kill_resume_compare(case_file, ref, "", 11, "seed11");
}

TEST_F(CheckpointTest, ResumeRefusesAFolderWithoutCheckpointAndAnotherCase) {
  const auto case_file = write("case.toml", ckpt_case(3000.0));
  const auto out = dir_ / "out";
  auto r = granbench(quoted("run", case_file.string(), "--resume", out.string(), "--quiet"));
  EXPECT_EQ(r.status, 2) << r.output;
  EXPECT_NE(r.output.find("not a folder"), std::string::npos) << r.output;
  fs::create_directories(out);
  r = granbench(quoted("run", case_file.string(), "--resume", out.string(), "--quiet"));
  EXPECT_EQ(r.status, 2) << r.output;
  EXPECT_NE(r.output.find("no checkpoint to resume from"), std::string::npos) << r.output;
  // SIGINT: the run stops, keeps its (incomplete) trajectory and a checkpoint at the step it stopped.
  const pid_t pid = spawn_quiet(GB_EXE, {"run", case_file.string(), "--out", out.string(), "--quiet", "--set",
                                         "run.checkpoint_interval=40"});
  ASSERT_GT(pid, 0);
  wait_for_checkpoint(pid, out);
  ::kill(pid, SIGINT);
  int status = 0;
  ::waitpid(pid, &status, 0);
  ASSERT_TRUE(WIFEXITED(status));
  EXPECT_EQ(WEXITSTATUS(status), 130);
  EXPECT_FALSE(core::TrajectoryReader(out / "trajectory.h5").complete());
  ASSERT_TRUE(has_checkpoint(out));
  r = granbench(quoted("run", case_file.string(), "--resume", out.string(), "--quiet", "--set", "model.A=5"));
  EXPECT_EQ(r.status, 2) << r.output;
  EXPECT_NE(r.output.find("not the case checkpointed"), std::string::npos) << r.output;
  r = granbench(quoted("run", case_file.string(), "--resume", out.string(), "--out", (dir_ / "x").string()));
  EXPECT_EQ(r.status, 2) << r.output;
  EXPECT_NE(r.output.find("a resumed run writes into the folder it resumes"), std::string::npos) << r.output;
  r = granbench(quoted("run", case_file.string(), "--resume", out.string(), "--quiet"));
  EXPECT_EQ(r.status, 0) << r.output;
  EXPECT_TRUE(core::TrajectoryReader(out / "trajectory.h5").complete());
  EXPECT_EQ(leftovers(out), std::vector<std::string>{});
}

#else

TEST_F(CheckpointTest, HeavyKilledAtRandomTimes) {
  kill_at_random_times(dir_, 40, 8);
}

TEST_F(CheckpointTest, HeavySigkillThenResumeSeveralSeedsAndThreads) {
  const auto case_file = write("case.toml", ckpt_case(3000.0));
  const auto ref1 = reference(case_file, "");
  for (unsigned seed : {1u, 2u, 3u, 4u})
    kill_resume_compare(case_file, ref1, "", seed, fmt::format("t1_seed{}", seed));
  const auto ref2 = dir_ / "reference2";
  const auto r = granbench(quoted("run", case_file.string(), "--out", ref2.string(), "--quiet", "--set",
                                  "run.threads=2", "--set", "run.checkpoint_wall_interval=0"));
  ASSERT_EQ(r.status, 0) << r.output;
  for (unsigned seed : {5u, 6u})
    kill_resume_compare(case_file, ref2, "--set run.threads=2", seed, fmt::format("t2_seed{}", seed));
}

#endif

}  // namespace
}  // namespace gb::test
