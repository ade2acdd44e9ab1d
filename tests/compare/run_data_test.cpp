// SPDX-License-Identifier: MIT
// load_run(): what a run folder holds is read back as written (trajectory.h5 through core::TrajectoryWriter,
// piv.h5 through the HDF5 C API, pairs.csv as text), the case is taken in the documented order, and the
// errors name the folder or file and line.
#include <gmock/gmock.h>
#include <gtest/gtest.h>
#include <hdf5.h>
#include <unistd.h>

#include <cmath>
#include <fstream>
#include <limits>
#include <string>
#include <vector>

#include "compare/run_data.hpp"
#include "core/error.hpp"
#include "core/trajectory.hpp"

namespace gb::compare {
namespace {

namespace fs = std::filesystem;
using testing::HasSubstr;
using testing::ThrowsMessage;

std::string scene_case(const std::string& name) {
  return fmt::format(R"(name = "{}"
[box]
width = 50.0
height = 40.0
walls = "specular"
[initial.clusters]
n = 3
v0 = 1e-3
[run]
t_end = 2.0
frame_interval = 0.5
)",
                     name);
}

const std::string pairs_case = R"(name = "rd_pairs"
[pairs]
count = 2
speed = [1e-4, 2e-4]
)";

fs::path fresh_dir(const std::string& name) {
  const auto dir = fs::temp_directory_path() / fmt::format("gb_run_data_{}_{}", ::getpid(), name);
  fs::remove_all(dir);
  fs::create_directories(dir);
  return dir;
}

void write_text(const fs::path& p, const std::string& text) {
  std::ofstream(p, std::ios::binary) << text;
}

// Known values: observable k at row r is 10 k + r / 4 (contacts: r); frame f has x = 1 + f + i, y = 2 i,
// vx = 0.1 (i + 1), vy = -f, omega = 1e-3 f i for disk i.
constexpr int n_rows = 5, n_frames = 3, n_disks = 3;
double observable_value(int k, int r) {
  return k == 5 ? r : 10.0 * k + 0.25 * r;
}

void write_trajectory(const fs::path& dir, bool complete) {
  core::TrajectoryHeader h;
  h.n_disks = n_disks;
  h.box_width = 50.0;
  h.box_height = 40.0;
  h.radius = {1.0, 1.0, 1.25};
  h.case_toml = core::parse_case(scene_case("rd_echo"), "rd.toml").resolved_toml();
  h.law = "hertz_viscoelastic";
  h.code_version = "test";
  h.dt = 0.0125;
  h.observable_names = {"E_T",      "E_R",        "momentum_x", "momentum_y", "angular_momentum",
                        "contacts", "max_overlap"};
  h.observable_units = std::vector<std::string>(7, "x");
  core::TrajectoryWriter w(dir / "trajectory.h5", h);
  for (int f = 0; f < n_frames; ++f) {
    std::vector<double> x, y, vx, vy, a(n_disks, 0.0), om;
    for (int i = 0; i < n_disks; ++i) {
      x.push_back(1.0 + f + i);
      y.push_back(2.0 * i);
      vx.push_back(0.1 * (i + 1));
      vy.push_back(-f);
      om.push_back(1e-3 * f * i);
    }
    w.write_frame(f * 40, f * 0.5, {x, y, vx, vy, a, om});
  }
  for (int r = 0; r < n_rows; ++r) {
    std::vector<double> values;
    for (int k = 0; k < 7; ++k)
      values.push_back(observable_value(k, r));
    w.write_observables(r * 20, r * 0.25, values);
  }
  w.finish(complete);
}

void write_dataset(hid_t loc, const char* name, const std::vector<double>& data, std::vector<hsize_t> dims) {
  const hid_t space = H5Screate_simple(static_cast<int>(dims.size()), dims.data(), nullptr);
  const hid_t ds = H5Dcreate2(loc, name, H5T_NATIVE_DOUBLE, space, H5P_DEFAULT, H5P_DEFAULT, H5P_DEFAULT);
  ASSERT_GE(ds, 0) << name;
  ASSERT_GE(H5Dwrite(ds, H5T_NATIVE_DOUBLE, H5S_ALL, H5S_ALL, H5P_DEFAULT, data.data()), 0);
  H5Dclose(ds);
  H5Sclose(space);
}

// 3 pairs of 2 x 2 windows at 100 frames/s. Pair k, window w: u = k + w, v = -w, mass = 10 + w; window 1 has
// no mass in pair 0, window 2 a NaN vector in pair 1, window 3 the outlier flag (16) in pair 2.
void write_piv(const fs::path& dir) {
  const hid_t f = H5Fcreate((dir / "piv.h5").c_str(), H5F_ACC_TRUNC, H5P_DEFAULT, H5P_DEFAULT);
  ASSERT_GE(f, 0);
  const hid_t series = H5Gcreate2(f, "series", H5P_DEFAULT, H5P_DEFAULT, H5P_DEFAULT);
  const hid_t fields = H5Gcreate2(f, "fields", H5P_DEFAULT, H5P_DEFAULT, H5P_DEFAULT);
  write_dataset(series, "time", {0.005, 0.015, 0.025}, {3});
  write_dataset(series, "energy", {5.0, 4.0, 3.5}, {3});
  std::vector<double> u, v, m, flag;
  for (int k = 0; k < 3; ++k) {
    for (int w = 0; w < 4; ++w) {
      u.push_back(k == 1 && w == 2 ? std::numeric_limits<double>::quiet_NaN() : k + w);
      v.push_back(-w);
      m.push_back(k == 0 && w == 1 ? 0.0 : 10.0 + w);
      flag.push_back(k == 2 && w == 3 ? 16.0 : 0.0);
    }
  }
  write_dataset(fields, "u", u, {3, 2, 2});
  write_dataset(fields, "v", v, {3, 2, 2});
  write_dataset(fields, "mass", m, {3, 2, 2});
  write_dataset(fields, "flag", flag, {3, 2, 2});
  H5Gclose(fields);
  H5Gclose(series);
  H5Fclose(f);
}

const std::string pairs_header =
    "kind,speed,impact,energy_ratio,eps_n,eps_t,px_before,py_before,px_after,py_after,L_before,L_after\n";

TEST(LoadRun, ReadsTheTrajectoryAsWrittenWithTheEchoedCase) {
  const auto dir = fresh_dir("traj");
  write_trajectory(dir, true);
  const RunData run = load_run(dir);
  EXPECT_EQ(run.dir, dir);
  EXPECT_EQ(run.resolved.name, "rd_echo");
  EXPECT_EQ(run.resolved.initial.clusters.n, 3);
  ASSERT_TRUE(run.sim.has_value());
  const SimData& s = *run.sim;
  ASSERT_EQ(s.obs.t.size(), static_cast<std::size_t>(n_rows));
  const std::vector<double>* cols[] = {
      &s.obs.E_T, &s.obs.E_R, &s.obs.momentum_x, &s.obs.momentum_y, &s.obs.angular_momentum, &s.obs.contacts};
  for (int k = 0; k < 6; ++k) {
    ASSERT_EQ(cols[k]->size(), static_cast<std::size_t>(n_rows)) << "observable " << k;
    for (int r = 0; r < n_rows; ++r)
      EXPECT_EQ((*cols[k])[static_cast<std::size_t>(r)], observable_value(k, r)) << k << ", " << r;
  }
  EXPECT_EQ(s.obs.t[3], 0.75);
  ASSERT_EQ(s.frames.size(), static_cast<std::size_t>(n_frames));
  for (int f = 0; f < n_frames; ++f) {
    const auto& fr = s.frames[static_cast<std::size_t>(f)];
    EXPECT_EQ(fr.t, 0.5 * f);
    for (std::size_t i = 0; i < n_disks; ++i) {
      const double di = static_cast<double>(i);
      EXPECT_EQ(fr.x[i], 1.0 + f + di);
      EXPECT_EQ(fr.y[i], 2.0 * di);
      EXPECT_EQ(fr.vx[i], 0.1 * (di + 1));
      EXPECT_EQ(fr.vy[i], -f);
      EXPECT_EQ(fr.omega[i], 1e-3 * f * di);
    }
  }
  EXPECT_EQ(s.radius, (std::vector<double>{1.0, 1.0, 1.25}));
  EXPECT_EQ(s.box_width, 50.0);
  EXPECT_EQ(s.box_height, 40.0);
  EXPECT_TRUE(s.walls);
  EXPECT_EQ(s.dt, 0.0125);
  EXPECT_FALSE(run.piv.has_value());
  EXPECT_TRUE(run.pairs.empty());
  fs::remove_all(dir);
}

TEST(LoadRun, CaseFileBeatsCaseTomlBeatsTheEcho) {
  const auto dir = fresh_dir("order");
  write_trajectory(dir, true);
  write_text(dir / "case.toml", scene_case("rd_folder"));
  const auto other = dir / "other.toml";
  write_text(other, scene_case("rd_given"));
  EXPECT_EQ(load_run(dir).resolved.name, "rd_folder");
  core::CaseOptions o;
  o.set = {"run.t_end=7.5"};
  const RunData given = load_run(dir, other, o);
  EXPECT_EQ(given.resolved.name, "rd_given");
  EXPECT_EQ(given.resolved.run.t_end, 7.5);
  fs::remove_all(dir);
}

TEST(LoadRun, PivKeepsWindowsWithMassAndAValidVector) {
  const auto dir = fresh_dir("piv");
  write_trajectory(dir, true);
  write_piv(dir);
  const RunData run = load_run(dir);
  ASSERT_TRUE(run.piv.has_value());
  const PivData& p = *run.piv;
  EXPECT_EQ(p.t, (std::vector<double>{0.005, 0.015, 0.025}));
  EXPECT_EQ(p.energy, (std::vector<double>{5.0, 4.0, 3.5}));
  EXPECT_NEAR(p.frame_interval, 0.01, 1e-15);
  ASSERT_EQ(p.fields.size(), 3u);
  // Pair 0 drops window 1 (no mass), pair 1 window 2 (NaN), pair 2 window 3 (flagged).
  const std::vector<std::vector<int>> kept = {{0, 2, 3}, {0, 1, 3}, {0, 1, 2}};
  for (std::size_t k = 0; k < 3; ++k) {
    const auto& f = p.fields[k];
    EXPECT_EQ(f.t, p.t[k]);
    ASSERT_EQ(f.u.size(), 3u) << "pair " << k;
    for (std::size_t j = 0; j < 3; ++j) {
      const int w = kept[k][j];
      EXPECT_EQ(f.u[j], static_cast<double>(k) + w);
      EXPECT_EQ(f.v[j], -w);
      EXPECT_EQ(f.mass[j], 10.0 + w);
    }
  }
  fs::remove_all(dir);
}

TEST(LoadRun, ReadsPairsCsv) {
  const auto dir = fresh_dir("pairs");
  write_text(dir / "case.toml", pairs_case);
  write_text(dir / "pairs.csv",
             "# granbench test: case rd_pairs; reduced units\n" + pairs_header +
                 "random,1.5e-4,0.25,0.5,0.3,0.01,0,0,1e-20,-2e-20,3.75e-5,3.7500000001e-5\n"
                 "head_on,1e-4,0,0.0625,0.25,nan,0,0,0,0,0,0\n");
  const RunData run = load_run(dir);
  EXPECT_TRUE(run.resolved.is_pairs());
  EXPECT_FALSE(run.sim.has_value());
  ASSERT_EQ(run.pairs.size(), 2u);
  const auto& a = run.pairs[0];
  EXPECT_FALSE(a.head_on);
  EXPECT_EQ(a.speed, 1.5e-4);
  EXPECT_EQ(a.impact, 0.25);
  EXPECT_EQ(a.energy_ratio, 0.5);
  EXPECT_EQ(a.eps_n, 0.3);
  EXPECT_EQ(a.px_after, 1e-20);
  EXPECT_EQ(a.py_after, -2e-20);
  EXPECT_EQ(a.L_before, 3.75e-5);
  EXPECT_EQ(a.L_after, 3.7500000001e-5);
  EXPECT_TRUE(run.pairs[1].head_on);
  EXPECT_EQ(run.pairs[1].eps_n, 0.25);
  fs::remove_all(dir);
}

TEST(LoadRun, AFolderWithoutRunFilesIsNotARunFolder) {
  const auto dir = fresh_dir("empty");
  write_text(dir / "case.toml", scene_case("x"));
  EXPECT_THAT([&] { load_run(dir); },
              ThrowsMessage<InputError>(
                  HasSubstr(dir.string() + ": not a run folder: no trajectory.h5, pairs.csv or piv.h5 (run "
                                           "`granbench run` first)")));
  fs::remove_all(dir);
}

TEST(LoadRun, AnInterruptedRunIsAnError) {
  const auto dir = fresh_dir("interrupted");
  write_trajectory(dir, false);
  EXPECT_THAT([&] { load_run(dir); },
              ThrowsMessage<InputError>(HasSubstr("trajectory.h5: the run was interrupted")));
  fs::remove_all(dir);
}

TEST(LoadRun, MalformedPairsCsvNamesFileAndLine) {
  const auto dir = fresh_dir("bad_pairs");
  write_text(dir / "case.toml", pairs_case);
  const std::string good = "random,1.5e-4,0.25,0.5,0.3,0.01,0,0,0,0,0,0\n";
  const auto expect_error = [&](const std::string& body, const std::string& message) {
    write_text(dir / "pairs.csv", body);
    EXPECT_THAT([&] { load_run(dir); },
                ThrowsMessage<InputError>(HasSubstr((dir / "pairs.csv").string() + ":" + message)))
        << body;
  };
  expect_error("# c\n" + pairs_header + good + "random,1.5e-4,0.25,0.5,abc,0.01,0,0,0,0,0,0\n",
               "4: column 'eps_n' = 'abc': expected a finite number");
  expect_error("# c\n" + pairs_header + "random,1.5e-4,0.25\n", "3: 3 columns, expected 12");
  expect_error("# c\n" + pairs_header + "glancing,1.5e-4,0.25,0.5,0.3,0.01,0,0,0,0,0,0\n",
               "3: kind = 'glancing': expected random or head_on");
  expect_error("# c\n" + pairs_header + "random,nan,0.25,0.5,0.3,0.01,0,0,0,0,0,0\n",
               "3: column 'speed' = 'nan': expected a finite number");
  expect_error("# c\nkind,speed\n" + good, "2: expected the header kind,speed,impact,");
  expect_error("# c\n" + pairs_header, "2: no collisions after the header");
  fs::remove_all(dir);
}

TEST(LoadRun, APairsFolderNeedsItsCase) {
  const auto dir = fresh_dir("pairs_no_case");
  write_text(dir / "pairs.csv", pairs_header + "head_on,1e-4,0,0.0625,0.25,nan,0,0,0,0,0,0\n");
  EXPECT_THAT([&] { load_run(dir); },
              ThrowsMessage<InputError>(HasSubstr(dir.string() + ": no case to score pairs.csv against")));
  fs::remove_all(dir);
}

}  // namespace
}  // namespace gb::compare
