// SPDX-License-Identifier: MIT
// LAMMPS as an engine (engine/lammps.hpp, docs/lammps.md): the law's mapping, the dump reader and the importer
// on LAMMPS output written here (no LAMMPS needed), the refusals, a head-on collision run in LAMMPS against the
// native integration (skipped when lmp is absent), and a missing lmp as exit 2.
#include <gtest/gtest.h>
#include <sys/wait.h>

#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <fstream>
#include <map>
#include <numbers>
#include <random>
#include <sstream>

#include "../common/temp_dir.hpp"
#include "core/case.hpp"
#include "core/error.hpp"
#include "core/trajectory.hpp"
#include "engine/lammps.hpp"
#include "sim/collide.hpp"
#include "sim/field.hpp"
#include "sim/pairs.hpp"
#include "sim/run.hpp"

namespace {

namespace fs = std::filesystem;
using gb::engine::DumpReader;

class LammpsEngine : public gb::test::TempDirTest {
 protected:
  LammpsEngine() : TempDirTest("gb_lammps_") {}

  // A case of two unit disks from a CSV (reduced units) in a 20 x 20 box with specular walls.
  fs::path two_disk_case(const std::string& csv_rows, const std::string& run, const std::string& extra = "") {
    write("initial.csv",
          "# units: length=sigma velocity=sigma/tau angular_velocity=rad/tau\n"
          "id,x,y,vx,vy,omega,radius\n" +
              csv_rows);
    return write("case.toml", R"(name = "two"
[box]
width = 20.0
height = 20.0
walls = "specular"
[initial]
source = "csv"
file = "initial.csv"
[model]
law = "hertz_viscoelastic"
A = 10.0
beta = 1.0
mu = 0.5
[run]
)" + run + extra);
  }
};

// --- the law's mapping ---------------------------------------------------------------------------------------

TEST(LammpsLaw, UnitDisksGiveTheBenchmarksCoefficients) {
  // docs/performance.md's mapping for two unit disks: k_n = 0.25, eta_n0 = 7.5 at A = 10, and x_gt = 11.93
  // makes the tangential damping beta = 1 at an overlap of 1e-3 (v_ref = 0 falls back to that overlap).
  const auto l = gb::engine::lammps_law(10.0, 1.0, 0.5, 1.0, 0.0);
  EXPECT_DOUBLE_EQ(l.k_n, 0.25);
  EXPECT_DOUBLE_EQ(l.eta_n0, 7.5);
  EXPECT_NEAR(l.x_gt, 11.93, 0.005);
  EXPECT_DOUBLE_EQ(l.mu, 0.5);
  // The damping scales as A, the tangential factor as beta.
  EXPECT_DOUBLE_EQ(gb::engine::lammps_law(2.0, 1.0, 0.5, 1.0, 0.0).eta_n0, 1.5);
  EXPECT_NEAR(gb::engine::lammps_law(10.0, 0.5, 0.5, 1.0, 0.0).x_gt, 11.93 / 2.0, 0.003);
}

TEST(LammpsLaw, MeanRootOverlapIsTheElasticContactsAverage) {
  // <sqrt(xi)> over an elastic head-on Hertz contact of two unit disks at v = 3.2e-4, integrated here with
  // small RK4 steps (m_eff xi'' = -k_n sqrt(R_eff) xi^{3/2}), against the closed form the exporter uses.
  const double v = 3.2e-4, m_eff = 0.5, kr = 0.25 * std::sqrt(0.5);
  const auto l = gb::engine::lammps_law(10.0, 1.0, 0.5, 1.0, v);
  double xi = 0.0, u = v, t = 0.0, sum = 0.0, xi_max = 0.0;
  const double h = 0.01;
  const auto acc = [&](double x) { return x > 0.0 ? -kr * std::pow(x, 1.5) / m_eff : 0.0; };
  do {
    const double k1x = u, k1u = acc(xi);
    const double k2x = u + 0.5 * h * k1u, k2u = acc(xi + 0.5 * h * k1x);
    const double k3x = u + 0.5 * h * k2u, k3u = acc(xi + 0.5 * h * k2x);
    const double k4x = u + h * k3u, k4u = acc(xi + h * k3x);
    xi += h / 6.0 * (k1x + 2.0 * k2x + 2.0 * k3x + k4x);
    u += h / 6.0 * (k1u + 2.0 * k2u + 2.0 * k3u + k4u);
    t += h;
    if (xi > 0.0) sum += std::sqrt(xi) * h;
    xi_max = std::max(xi_max, xi);
  } while (xi > 0.0);
  EXPECT_NEAR(l.xi_ref, xi_max, 1e-6 * xi_max);
  EXPECT_NEAR(l.sqrt_xi_mean, sum / t, 2e-3 * l.sqrt_xi_mean);
}

// --- the dump reader -----------------------------------------------------------------------------------------

constexpr const char* known_dump = R"(ITEM: TIMESTEP
0
ITEM: NUMBER OF ATOMS
3
ITEM: BOX BOUNDS ff ff pp
0.0000000000000000e+00 2.0000000000000000e+01
0.0000000000000000e+00 2.0000000000000000e+01
-5.0000000000000000e-01 5.0000000000000000e-01
ITEM: ATOMS id x y vx vy omegaz radius mux muy
1 10.049999999999972 3.25 0.01 -2.5e-05 0.10000000000000001 1 0.87758256189037276 0.47942553860420301
2 12.1 4.0000000000000009 0 1.25e-17 -3 1 1 0
3 1.0000000000000002 18.999999999999996 -1e-300 7 0 1 -1 -0
ITEM: TIMESTEP
250
ITEM: NUMBER OF ATOMS
3
ITEM: BOX BOUNDS ff ff pp
0 20
0 20
-0.5 0.5
ITEM: ATOMS id x y vx vy omegaz radius mux muy
1 1 2 3 4 5 1 0 1
2 6 7 8 9 10 1 0 -1
3 11 12 13 14 15 1 -1 1e-300
)";

TEST(LammpsDump, AKnownStateReadsBackExactly) {
  std::istringstream in(known_dump);
  DumpReader reader(in, "known.dump");
  const auto f = reader.next();
  ASSERT_TRUE(f);
  EXPECT_EQ(f->step, 0);
  ASSERT_EQ(f->size(), 3u);
  // %.17g text is the double itself: strtod gives back the same bits
  EXPECT_EQ(f->x, (std::vector<double>{10.049999999999972, 12.1, 1.0000000000000002}));
  EXPECT_EQ(f->y, (std::vector<double>{3.25, 4.0000000000000009, 18.999999999999996}));
  EXPECT_EQ(f->vx, (std::vector<double>{0.01, 0.0, -1e-300}));
  EXPECT_EQ(f->vy, (std::vector<double>{-2.5e-05, 1.25e-17, 7.0}));
  EXPECT_EQ(f->omega, (std::vector<double>{0.10000000000000001, -3.0, 0.0}));
  EXPECT_EQ(f->radius, (std::vector<double>{1.0, 1.0, 1.0}));
  // the dipole (cos 0.5, sin 0.5) turned by 0.5 rad; (-1, -0) is pi from below
  EXPECT_NEAR(f->angle[0], 0.5, 1e-15);
  EXPECT_EQ(f->angle[1], 0.0);
  EXPECT_EQ(f->angle[2], -std::numbers::pi);
  const auto g = reader.next();
  ASSERT_TRUE(g);
  EXPECT_EQ(g->step, 250);
  EXPECT_EQ(g->x, (std::vector<double>{1, 6, 11}));
  EXPECT_EQ(g->omega, (std::vector<double>{5, 10, 15}));
  EXPECT_EQ(g->angle[0], std::numbers::pi / 2);
  EXPECT_EQ(g->angle[1], -std::numbers::pi / 2);
  EXPECT_EQ(g->angle[2], std::numbers::pi);
  EXPECT_FALSE(reader.next());
}

TEST(LammpsDump, UnsortedIdsAndBadNumbersAreErrorsWithTheLine) {
  std::string unsorted = known_dump;
  unsorted.replace(unsorted.find("\n2 12.1"), 3, "\n3 ");
  std::istringstream in(unsorted);
  DumpReader reader(in, "u.dump");
  try {
    reader.next();
    FAIL() << "no error";
  } catch (const gb::IoError& e) {
    EXPECT_NE(std::string(e.what()).find("u.dump:11"), std::string::npos) << e.what();
    EXPECT_NE(std::string(e.what()).find("sort id"), std::string::npos) << e.what();
  }
  std::string bad = known_dump;
  bad.replace(bad.find("0.01 -2.5e-05"), 4, "nan!");
  std::istringstream in2(bad);
  DumpReader reader2(in2, "b.dump");
  EXPECT_THROW(reader2.next(), gb::IoError);
}

// --- the importer, on LAMMPS output written here ------------------------------------------------------------

TEST_F(LammpsEngine, ImportGivesTheNativeFormatsWithTheEngine) {
  // Two disks; the export fixes dt, the intervals and the case echo. Frames every 250 steps.
  const auto c =
      gb::core::load_case(two_disk_case("0,9.0,10.0,1.6e-4,0.0,0.0,1.0\n"
                                        "1,11.5,10.0,-1.6e-4,0.0,0.0,1.0\n",
                                        "t_end = 60.0\ndt = 0.12\nobserve_interval = 12.0\n"
                                        "frame_interval = 30.0\n"));
  const auto dir = dir_ / "export";
  const auto e = gb::engine::export_lammps(c, dir);
  ASSERT_EQ(e.steps, 500);
  ASSERT_EQ(e.observe_every, 100);
  ASSERT_EQ(e.frame_every, 250);
  // What LAMMPS would write: three frames, rows every 100 steps (and a stray one the importer drops).
  std::ofstream(dir / "log.lammps") << "LAMMPS (29 Sep 2021 - Update 2)\nmore\n";
  std::string frames;
  for (int step : {0, 250, 500}) {
    // disk 0 turns at omega = 0.1 rad/tau: 3 rad over 250 steps of 0.12, so its dipole wraps past pi
    const double a = 0.1 * 0.12 * step;
    frames += "ITEM: TIMESTEP\n" + std::to_string(step) +
              "\nITEM: NUMBER OF ATOMS\n2\nITEM: BOX BOUNDS ff ff pp\n0 20\n0 20\n-0.5 0.5\n"
              "ITEM: ATOMS id x y vx vy omegaz radius mux muy\n" +
              fmt::format("1 {:.17g} 10.5 1.5e-4 2e-5 0.1 1 {:.17g} {:.17g}\n", 9.0 + 0.01 * step,
                          std::cos(a), std::sin(a)) +
              "2 11.5 9.5 -1.5e-4 -2e-5 0 1 1 0\n";
  }
  std::ofstream(dir / gb::engine::lammps_frames_name) << frames;
  // Raw sums for a state with P = (0.3, -0.1), masses 1 (M = 2), sum m x = 20, sum m y = 21:
  // L_cm = L_origin - (sum_mx P_y - sum_my P_x) / M = 5 - (20 (-0.1) - 21 (0.3)) / 2 = 9.15.
  std::string obs = "# step E_T E_R ...\n";
  for (int step : {0, 100, 150, 200, 250, 300, 400, 500})
    obs += fmt::format("{} 2.5e-8 1e-9 0.3 -0.1 5 20 21 {} {}\n", step, step >= 200 ? 2 : 0,
                       step == 300   ? 2.0
                       : step >= 200 ? 1.99
                                     : 1e20);
  std::ofstream(dir / gb::engine::lammps_observables_name) << obs;

  const auto r = gb::engine::import_lammps(dir, dir_ / "out");
  EXPECT_TRUE(r.complete);
  EXPECT_EQ(r.frames, 3u);
  EXPECT_EQ(r.rows, 7u);  // 150 is neither an observation nor a frame of the native run
  EXPECT_EQ(r.lammps_version, "29 Sep 2021 - Update 2");
  const gb::core::TrajectoryReader t(dir_ / "out" / "trajectory.h5");
  EXPECT_EQ(t.engine(), "lammps");
  EXPECT_EQ(t.engine_version(), "29 Sep 2021 - Update 2");
  EXPECT_TRUE(t.complete());
  EXPECT_EQ(t.n_disks(), 2u);
  EXPECT_EQ(t.radius(), (std::vector<double>{1.0, 1.0}));
  EXPECT_EQ(t.case_toml(), c.resolved_toml());
  EXPECT_DOUBLE_EQ(t.dt(), 0.12);
  const auto f2 = t.frame(2);
  EXPECT_EQ(f2.step, 500);
  EXPECT_DOUBLE_EQ(f2.time, 60.0);
  EXPECT_EQ(f2.x, (std::vector<double>{14.0, 11.5}));
  EXPECT_EQ(f2.vy, (std::vector<double>{2e-5, -2e-5}));
  // unwrapped past the dipole's wrap: 0.1 rad/tau x 60 tau (the dipole says 6 - 2 pi)
  EXPECT_NEAR(t.frame(1).angle[0], 3.0, 1e-12);
  EXPECT_NEAR(f2.angle[0], 6.0, 1e-12);
  EXPECT_EQ(f2.angle[1], 0.0);
  const auto L = t.observable("angular_momentum");
  ASSERT_EQ(L.value.size(), 7u);
  EXPECT_NEAR(L.value[0], 9.15, 1e-12);
  const auto contacts = t.observable("contacts");
  EXPECT_EQ(contacts.value[1], 0.0);
  EXPECT_EQ(contacts.value[2], 1.0);  // contact/atom counts the pair at both disks
  const auto overlap = t.observable("max_overlap");
  EXPECT_EQ(overlap.value[1], 0.0);  // no pair within 2R: 1e20
  EXPECT_NEAR(overlap.value[2], 0.01, 1e-14);
  EXPECT_EQ(overlap.step[2], 200);
  // step 300: contact/atom counts a pair at distance 2R (r^2 < 4 to round-off); natively it does not touch
  EXPECT_EQ(contacts.step[4], 300);
  EXPECT_EQ(contacts.value[4], 0.0);
  EXPECT_EQ(overlap.value[4], 0.0);
  // observables.csv: the native header, the engine in the comment
  std::ifstream csv(dir_ / "out" / "observables.csv");
  std::string l1, l2, l3;
  std::getline(csv, l1);
  std::getline(csv, l2);
  std::getline(csv, l3);
  EXPECT_NE(l1.find("engine lammps"), std::string::npos) << l1;
  EXPECT_EQ(l3, "step,time,E_T,E_R,momentum_x,momentum_y,angular_momentum,contacts,max_overlap");
}

TEST_F(LammpsEngine, ARunThatStoppedEarlyIsIncomplete) {
  const auto c =
      gb::core::load_case(two_disk_case("0,9.0,10.0,1.6e-4,0.0,0.0,1.0\n1,11.5,10.0,-1.6e-4,0.0,0.0,1.0\n",
                                        "t_end = 60.0\ndt = 0.12\nobserve_interval = 12.0\n"));
  const auto dir = dir_ / "export";
  gb::engine::export_lammps(c, dir);
  std::ofstream(dir / "log.lammps") << "LAMMPS (x)\n";
  std::ofstream(dir / gb::engine::lammps_observables_name)
      << "0 1 0 0 0 0 20 20 0 1e20\n100 1 0 0 0 0 20 20 0 1e20\n";
  const auto r = gb::engine::import_lammps(dir, dir);
  EXPECT_FALSE(r.complete);
  EXPECT_FALSE(gb::core::TrajectoryReader(dir / "trajectory.h5").complete());
}

// --- what the mapping refuses --------------------------------------------------------------------------------

// --- unequal radii ------------------------------------------------------------------------------------------

TEST(LammpsTypes, DistinctRadiiAreExactTypesAndManyAreBinsWithinTheirWidth) {
  // Up to max_types distinct radii: one type each, in ascending order, nothing approximated.
  const auto exact = gb::engine::radius_types({1.0, 0.7, 1.0, 0.85}, 64, 8);
  EXPECT_TRUE(exact.exact);
  EXPECT_EQ(exact.radius, (std::vector<double>{0.7, 0.85, 1.0}));
  EXPECT_EQ(exact.type_of, (std::vector<int>{3, 1, 3, 2}));
  EXPECT_EQ(exact.wall_radius, exact.radius);
  EXPECT_EQ(exact.mass_residual, 0.0);
  EXPECT_EQ(exact.wall_residual, 0.0);
  // 1000 radii uniform in [0.999, 1] (the apparatus's radius_spread = 0.001): 64 bins of width w = 1.5625e-5.
  // A disk's radius is within w/2 of its bin's midpoint, so |R^2 - R_t^2| / R_t^2 <= w (2 R + w/2) / (2 R_t^2),
  // about w; the 8 wall groups span 8 bins each, so a wall plane is within 4 w of a disk's radius.
  std::mt19937_64 rng(7);
  std::uniform_real_distribution<double> radius_of(0.999, 1.0);
  std::vector<double> radii(1000);
  for (auto& r : radii)
    r = radius_of(rng);
  const auto binned = gb::engine::radius_types(radii, 64, 8);
  EXPECT_FALSE(binned.exact);
  ASSERT_EQ(binned.types(), 64u);
  ASSERT_EQ(binned.wall_groups(), 8u);
  const double w =
      (*std::max_element(radii.begin(), radii.end()) - *std::min_element(radii.begin(), radii.end())) / 64.0;
  EXPECT_LE(binned.mass_residual, w * 1.0001 / 0.999);
  EXPECT_GT(binned.mass_residual, 0.5 * w);  // the bound is reached, not far above
  EXPECT_LE(binned.wall_residual, 4.0 * w * 1.0001);
  for (std::size_t i = 0; i < radii.size(); ++i)
    ASSERT_LE(std::abs(radii[i] - binned.radius[static_cast<std::size_t>(binned.type_of[i] - 1)]),
              0.5 * w * 1.0001);
}

TEST_F(LammpsEngine, UnequalRadiiGetTheDampingOfTheirPairsReducedMass) {
  // Radii 1 and 0.7 (masses 1 and 0.49): types 1 (0.7) and 2 (1). The native damping
  // (3/2) k sqrt(2 R*) A sqrt(xi) dxi/dt has no mass; LAMMPS's multiplies eta_n0 by the pair's m_eff, so
  // eta_n0(I, J) = 1.5 k_n A / m_eff(I, J): 7.5 for 1-1 (m_eff 1/2, the unit disks' value), 3.75 / 0.245 for
  // 0.7-0.7 and 3.75 / (0.49 / 1.49) for the mixed pair. An export that ignored the radii would write 7.5 for all.
  const auto c = gb::core::load_case(
      two_disk_case("0,9.0,10.0,1.6e-4,0.0,0.0,1.0\n1,10.75,10.0,-1.6e-4,0.0,0.0,0.7\n", "t_end = 60.0\n"));
  const auto e = gb::engine::export_lammps(c, dir_ / "a");
  ASSERT_EQ(e.types.types(), 2u);
  std::ifstream in(e.input);
  std::map<std::string, double> eta;
  for (std::string line; std::getline(in, line);) {
    std::istringstream ls(line);
    std::string word, i, j, hertz;
    double k_n = 0.0, eta_n0 = 0.0;
    if (ls >> word >> i >> j >> hertz >> k_n >> eta_n0 && word == "pair_coeff") {
      EXPECT_DOUBLE_EQ(k_n, 0.25);  // the elastic part scales as sqrt(R_eff) in both codes
      eta[i + " " + j] = eta_n0;
    }
  }
  ASSERT_EQ(eta.size(), 3u);
  EXPECT_DOUBLE_EQ(eta["2 2"], 7.5);
  EXPECT_DOUBLE_EQ(eta["1 1"], 7.5 / 0.49);
  EXPECT_DOUBLE_EQ(eta["1 2"], 3.75 / (0.49 / 1.49));
  // the masses are R^2 per disk (the data file's q), the walls one plane per radius
  std::ifstream data(e.data);
  std::stringstream text;
  text << data.rdbuf();
  EXPECT_NE(
      text.str().find("2 1 10.75 10 0 1.3999999999999999 0.31830988618379069 0.48999999999999994 1 0 0"),
      std::string::npos)
      << text.str();
}

TEST_F(LammpsEngine, AnAdaptiveStepAndOtherIntegratorsAreRefusedNamingTheKey) {
  // LAMMPS has velocity Verlet only, fix dt/reset is no contact-time rule, and it has no onset correction: the
  // export must refuse each rather than run another step or scheme.
  const std::string rows = "0,9.0,10.0,1.6e-4,0.0,0.0,1.0\n1,11.5,10.0,-1.6e-4,0.0,0.0,1.0\n";
  for (const auto& [run, key] : std::vector<std::pair<std::string, std::string>>{
           {"t_end = 60.0\ndt = \"adaptive\"\n", "run.dt = \"adaptive\""},
           {"t_end = 60.0\nintegrator = \"gear5\"\n", "run.integrator = \"gear5\""},
           {"t_end = 60.0\nonset = \"exact\"\n", "run.onset = \"exact\""}}) {
    const auto file = two_disk_case(rows, run);
    const auto c = gb::core::load_case(file);
    try {
      gb::engine::export_lammps(c, dir_ / "a");
      FAIL() << "no error for " << key;
    } catch (const gb::InputError& e) {
      EXPECT_NE(std::string(e.what()).find(file.string() + ": " + key), std::string::npos) << e.what();
    }
    EXPECT_FALSE(fs::exists(dir_ / "a" / gb::engine::lammps_input_name));
  }
}

TEST_F(LammpsEngine, AFieldCaseExportsWithExitZeroAndTheNativeStep) {
  // A [field] was exit 2 before it was mapped. Exported through the command (no LAMMPS needed), with the
  // auto step: the export's dt must be the native one, which counts the field's largest drop in the impact
  // speed (sim/simulation.cpp auto_time_step).
  const auto case_file = two_disk_case("0,9.0,10.0,1.6e-4,0.0,0.0,1.0\n", "t_end = 60.0\n",
                                       "[field]\ng = 1e-4\ntilt = [0.01, 0.002]\n"
                                       "[field.ramps]\nplate = [12.0, 12.0]\nangle_deg = 8.0\n");
  const auto out = dir_ / "out.txt";
  const std::string cmd = fmt::format("'{}' run '{}' --engine lammps --export '{}' > '{}' 2>&1", GB_EXE,
                                      case_file.string(), (dir_ / "export").string(), out.string());
  const int rc = std::system(cmd.c_str());
  ASSERT_TRUE(WIFEXITED(rc));
  std::ifstream log(out);
  std::stringstream text;
  text << log.rdbuf();
  ASSERT_EQ(WEXITSTATUS(rc), 0) << text.str();
  std::ifstream in(dir_ / "export" / gb::engine::lammps_input_name);
  std::stringstream input;
  input << in.rdbuf();
  EXPECT_NE(input.str().find("fix             gbField all addforce v_gbFx v_gbFy 0.0\n"), std::string::npos);
  const auto c = gb::core::load_case(case_file);
  const auto e = gb::engine::export_lammps(c, dir_ / "again");
  const auto native = gb::sim::run_case(c, dir_ / "native");
  EXPECT_EQ(e.dt, native.dt);
  EXPECT_EQ(e.steps, native.steps);
}

// --- LAMMPS itself -------------------------------------------------------------------------------------------

TEST_F(LammpsEngine, AHeadOnCollisionInLammpsGivesTheNativeRestitution) {
  const char* path = std::getenv("PATH");
  if (!gb::engine::find_program("lmp", path != nullptr ? path : "")) {
    GTEST_SKIP() << "lmp not found on PATH: install Debian's `lammps` to run this test";
  }
  // docs/performance.md: eps_n at v = 3.2e-4 and the auto dt, 0.21408 (granbench) against 0.21314 (LAMMPS):
  // LAMMPS's first-order damping is 0.44 % off. The exported case must give the same agreement.
  gb::sim::CollisionSetup setup;
  setup.v = 3.2e-4;
  const auto native = gb::sim::collide(setup);
  const auto c = gb::core::load_case(two_disk_case(
      "0,8.995,10.0,1.6e-4,0.0,0.0,1.0\n1,11.005,10.0,-1.6e-4,0.0,0.0,1.0\n",
      fmt::format("t_end = {:.17g}\ndt = {:.17g}\nobserve_interval = 0.0\nframe_interval = {:.17g}\n",
                  800 * native.dt, native.dt, 800 * native.dt)));
  const auto r = gb::engine::run_lammps(c, dir_ / "run", 1);
  ASSERT_TRUE(r.imported.complete);
  const gb::core::TrajectoryReader t(dir_ / "run" / "trajectory.h5");
  ASSERT_EQ(t.n_frames(), 2u);
  const auto before = t.frame(0), after = t.frame(1);
  const double eps_n = -(after.vx[0] - after.vx[1]) / (before.vx[0] - before.vx[1]);
  EXPECT_NEAR(eps_n, native.eps_n, 0.005 * native.eps_n) << "native " << native.eps_n;
  RecordProperty("eps_n_lammps", fmt::format("{:.6f}", eps_n));
  RecordProperty("eps_n_native", fmt::format("{:.6f}", native.eps_n));
  EXPECT_GT(std::abs(eps_n - native.eps_n), 1e-5)
      << "the two integrators are not the same: expected a difference";
  // The disks separated and momentum is conserved (observables read back through the importer).
  EXPECT_EQ(t.observable("contacts").value.back(), 0.0);
  EXPECT_NEAR(t.observable("momentum_x").value.back(), 0.0, 1e-18);
}

TEST_F(LammpsEngine, AHeadOnCollisionOfUnequalDisksGivesTheNativeRestitution) {
  const char* path = std::getenv("PATH");
  if (!gb::engine::find_program("lmp", path != nullptr ? path : "")) {
    GTEST_SKIP() << "lmp not found on PATH: install Debian's `lammps` to run this test";
  }
  // Radii 1 and 0.7 at v = 3.2e-4, the auto dt: eps_n of the native run against LAMMPS's, to the agreement of
  // two unit disks (0.40 %, LAMMPS's first-order damping; docs/performance.md), with a tolerance of 0.5 %.
  const auto c =
      gb::core::load_case(two_disk_case("0,9.0,10.0,1.6e-4,0.0,0.0,1.0\n1,10.705,10.0,-1.6e-4,0.0,0.0,0.7\n",
                                        "t_end = 96.0\nobserve_interval = 0.5\nframe_interval = 96.0\n"));
  gb::sim::run_case(c, dir_ / "native");
  const auto r = gb::engine::run_lammps(c, dir_ / "run", 1);
  ASSERT_TRUE(r.imported.complete);
  const auto eps_of = [](const fs::path& file) {
    const gb::core::TrajectoryReader t(file);
    EXPECT_EQ(t.n_frames(), 2u);
    const auto before = t.frame(0), after = t.frame(t.n_frames() - 1);
    return -(after.vx[0] - after.vx[1]) / (before.vx[0] - before.vx[1]);
  };
  const double eps_native = eps_of(dir_ / "native" / "trajectory.h5");
  const double eps_lammps = eps_of(dir_ / "run" / "trajectory.h5");
  RecordProperty("eps_n_lammps", fmt::format("{:.6f}", eps_lammps));
  RecordProperty("eps_n_native", fmt::format("{:.6f}", eps_native));
  EXPECT_NEAR(eps_lammps, eps_native, 0.005 * eps_native);
  // Unequal disks are not unit disks: the native eps_n differs from two unit disks' at the same speed
  // (the contact's time scale goes as (m_eff / k*)^{2/5}), so the agreement says the radii were mapped.
  gb::sim::CollisionSetup unit;
  unit.v = 3.2e-4;
  EXPECT_GT(std::abs(eps_native - gb::sim::collide(unit).eps_n), 0.02 * eps_native);
  // The observables with each disk's radius: the largest overlap of the contact agrees with the native one
  // (the overlap 1.7 - d, where 2 - d would be 0.3 sigma off), one contact at most, none at the end; the
  // momentum m_0 v_0 + m_1 v_1 = 1.6e-4 (1 - 0.49) is conserved.
  const gb::core::TrajectoryReader tn(dir_ / "native" / "trajectory.h5"), tl(dir_ / "run" / "trajectory.h5");
  EXPECT_EQ(tl.radius(), (std::vector<double>{1.0, 0.7}));
  const auto on = tn.observable("max_overlap").value, ol = tl.observable("max_overlap").value;
  const double max_n = *std::max_element(on.begin(), on.end()),
               max_l = *std::max_element(ol.begin(), ol.end());
  RecordProperty("max_overlap_native", fmt::format("{:.6e}", max_n));
  RecordProperty("max_overlap_lammps", fmt::format("{:.6e}", max_l));
  EXPECT_GT(max_n, 1e-3);
  EXPECT_NEAR(max_l, max_n, 0.01 * max_n);
  const auto kl = tl.observable("contacts").value;
  EXPECT_EQ(*std::max_element(kl.begin(), kl.end()), 1.0);
  EXPECT_EQ(kl.back(), 0.0);
  EXPECT_EQ(tn.observable("contacts").value.size(), kl.size());
  EXPECT_NEAR(tl.observable("momentum_x").value.back(), 1.6e-4 * 0.51, 1e-18);

  // The same LAMMPS input with the mixed pair's damping of two unit disks (eta_n0 = 7.5: the radii
  // ignored) misses the native eps_n by far more than the tolerance.
  const auto dir = dir_ / "run" / "lammps";
  std::ifstream in(dir / gb::engine::lammps_input_name);
  std::stringstream text;
  text << in.rdbuf();
  std::string input = text.str();
  const auto at = input.find("pair_coeff      1 2 hertz 0.25 ");
  ASSERT_NE(at, std::string::npos);
  const auto eta_at = at + std::string("pair_coeff      1 2 hertz 0.25 ").size();
  input.replace(eta_at, input.find(' ', eta_at) - eta_at, "7.5");
  std::ofstream(dir / gb::engine::lammps_input_name) << input;
  const std::string cmd = fmt::format("cd '{}' && lmp -in {} -log {} > screen.lammps 2>&1", dir.string(),
                                      gb::engine::lammps_input_name, gb::engine::lammps_log_name);
  ASSERT_EQ(std::system(cmd.c_str()), 0);
  gb::engine::import_lammps(dir, dir_ / "ignored");
  const double eps_ignored = eps_of(dir_ / "ignored" / "trajectory.h5");
  RecordProperty("eps_n_radii_ignored", fmt::format("{:.6f}", eps_ignored));
  EXPECT_GT(std::abs(eps_ignored - eps_native), 0.05 * eps_native);
}

TEST_F(LammpsEngine, APairsCaseRunsEachCollisionInLammpsAsTheNativeOne) {
  const char* path = std::getenv("PATH");
  if (!gb::engine::find_program("lmp", path != nullptr ? path : "")) {
    GTEST_SKIP() << "lmp not found on PATH: install Debian's `lammps` to run this test";
  }
  // cases/experiments/pairs with 3 random collisions (and the 3 head-on calibrations): each collision in
  // LAMMPS against sim::collide_pairs, which pairs.csv natively holds. eps_n to the head-on agreement of
  // docs/performance.md (0.4 %: LAMMPS's first-order damping), tolerance 0.5 %; momentum and angular
  // momentum conserved to round-off in both.
  const auto c = gb::core::load_case(write("pairs.toml", R"(name = "pairs"
[units]
system = "physical"
sigma_cm = 0.8
sound_speed_cm_s = 3.0e5
[pairs]
count = 3
speed = [30.0, 80.0]
impact_parameter = [0.0, 1.0]
seed = 1
[model]
law = "hertz_viscoelastic"
A = 10.0
beta = 1.0
mu = 0.5
)"));
  const auto native = gb::sim::collide_pairs(c);
  const auto r = gb::engine::run_lammps_pairs(c, dir_ / "run");
  ASSERT_EQ(r.imported.collisions, native.size());
  std::ifstream csv(r.imported.file);
  std::string line;
  std::getline(csv, line);
  EXPECT_NE(line.find("engine lammps"), std::string::npos) << line;
  std::getline(csv, line);
  EXPECT_EQ(
      line,
      "kind,speed,impact,energy_ratio,eps_n,eps_t,px_before,py_before,px_after,py_after,L_before,L_after");
  double eps_t_diff = 0.0, energy_diff = 0.0;
  for (std::size_t k = 0; k < native.size(); ++k) {
    ASSERT_TRUE(std::getline(csv, line));
    std::replace(line.begin(), line.end(), ',', ' ');
    std::istringstream ls(line);
    std::string kind, eps_t_text;
    double speed = 0.0, impact = 0.0, energy = 0.0, eps_n = 0.0, pxb = 0.0, pyb = 0.0, pxa = 0.0, pya = 0.0,
           lb = 0.0, la = 0.0;
    ASSERT_TRUE(ls >> kind >> speed >> impact >> energy >> eps_n >> eps_t_text >> pxb >> pyb >> pxa >> pya >>
                lb >> la)
        << line;
    const auto& n = native[k];
    EXPECT_EQ(kind, n.head_on ? "head_on" : "random");
    EXPECT_EQ(speed, n.draw.speed);
    EXPECT_EQ(impact, n.draw.impact);
    EXPECT_NEAR(eps_n, n.result.eps_n, 0.005 * n.result.eps_n) << "collision " << k;
    EXPECT_NEAR(pxa, pxb, 1e-18);
    EXPECT_NEAR(pya, pyb, 1e-18);
    EXPECT_NEAR(la, lb, 1e-15 + 1e-12 * std::abs(lb));
    EXPECT_NEAR(lb, n.result.L_before, 1e-18 + 1e-12 * std::abs(lb));
    if (n.head_on) {
      EXPECT_EQ(eps_t_text, "nan");
    } else {
      const double eps_t = std::stod(eps_t_text);
      eps_t_diff = std::max(eps_t_diff, std::abs(eps_t - n.result.eps_t));
    }
    energy_diff = std::max(energy_diff, std::abs(energy - n.result.energy_ratio) / n.result.energy_ratio);
  }
  RecordProperty("eps_t_max_difference", fmt::format("{:.2e}", eps_t_diff));
  RecordProperty("energy_ratio_max_relative_difference", fmt::format("{:.2e}", energy_diff));
  // E_f/E_i ~ eps_n^2 in the normal part: twice eps_n's 0.5 %. The tangential outcome: these collisions slide
  // (mu F_n < beta |v_t|), where both codes apply the same Coulomb bound and eps_t moves only with the normal
  // impulse (measured 3.6e-4); 0.01 is far below what a friction left out gives (eps_t = -1, smooth disks).
  EXPECT_LE(energy_diff, 0.01);
  EXPECT_LE(eps_t_diff, 0.01);
}

TEST_F(LammpsEngine, DisksOnRampsWithATiltFollowTheNativeRun) {
  const char* path = std::getenv("PATH");
  if (!gb::engine::find_program("lmp", path != nullptr ? path : "")) {
    GTEST_SKIP() << "lmp not found on PATH: install Debian's `lammps` to run this test";
  }
  // Four unit disks on a 20 x 20 plate with 10-sigma ramps at 8 deg, g = 0.01 sigma/tau^2 (g sin(theta) =
  // 1.39e-3) and a tilt (0.02, 0.001). Disks 1-3 run along x in lanes, climb the side ramps and come back
  // (disk 1 up to the left wall: v^2 / (2 (g sin(theta) + g t_x)) = 12.6 > 10 sigma); disk 0 starts on the
  // bottom ramp, crosses the plate in y between the lanes' disks and comes back over the top ramp. Their
  // smallest distance is 3.9 sigma (no contacts: checked below on both runs).
  write("initial.csv",
        "# units: length=sigma velocity=sigma/tau angular_velocity=rad/tau\n"
        "id,x,y,vx,vy,omega,radius\n"
        "0,26.1,7.1,-0.036,-0.045,0.0,1.0\n"
        "1,15.0,13.0,-0.2,0.0,0.0,1.0\n"
        "2,25.0,20.0,0.03,0.0,0.0,1.0\n"
        "3,12.0,27.0,0.05,0.0,0.0,1.0\n");
  const auto c = gb::core::load_case(write("case.toml", R"(name = "ramps"
[box]
width = 40.0
height = 40.0
walls = "specular"
[initial]
source = "csv"
file = "initial.csv"
[field]
g = 0.01
tilt = [0.02, 0.001]
[field.ramps]
plate = [20.0, 20.0]
angle_deg = 8.0
[model]
law = "hertz_viscoelastic"
A = 10.0
beta = 1.0
mu = 0.5
[run]
t_end = 600.0
dt = 0.1
observe_interval = 1.0
frame_interval = 1.0
)"));
  const auto native = gb::sim::run_case(c, dir_ / "native");
  const auto r = gb::engine::run_lammps(c, dir_ / "lammps", 1);
  ASSERT_TRUE(r.imported.complete);
  const gb::core::TrajectoryReader tn(dir_ / "native" / "trajectory.h5"),
      tl(dir_ / "lammps" / "trajectory.h5");
  ASSERT_EQ(tl.n_frames(), tn.n_frames());
  ASSERT_EQ(tn.n_frames(), 601u);
  // No contacts in either run: the disks move in the field alone.
  for (const auto* t : {&tn, &tl})
    for (const double k : t->observable("contacts").value)
      ASSERT_EQ(k, 0.0);

  // The tolerance. Under a piecewise-constant force velocity Verlet is exact between the steps at which a
  // disk crosses a plate edge or bounces off a wall: in such a step the kick applies the force of the step's
  // position for the whole step (the leapfrog's impulse m a h centred on the step), where the exact force
  // switches at the crossing (the wall mirrors the drift). The velocity is then off by at most a h, with
  // a = g sin(theta) + g |t| the largest jump of the acceleration, and the position by that times the time
  // left, <= a h T; the energy by m |v| a h (|v| <= v_max). Both engines make such an error at each of the
  // N_e events (crossings and bounces, counted on the native frames: every 10 steps, while a ramp excursion
  // lasts > 2 v / a >= 14 tau here), so they differ by at most 2 N_e a h T in x and y and 2 m v_max N_e a h in
  // E_T. E_T + E_P is conserved by each to m v_max N_e a h (the field is conservative), so E_P differs by at
  // most the E_T bound plus twice that.
  const auto field = gb::sim::Field::from_case(c.field, c.box);
  const double a = field.a_ramp + std::hypot(field.ax, field.ay), h = native.dt, T = c.run.t_end;
  std::size_t events = 0;
  double v_max = 0.0;
  for (std::size_t k = 1; k < tn.n_frames(); ++k) {
    const auto f0 = tn.frame(k - 1), f1 = tn.frame(k);
    for (std::size_t i = 0; i < 4; ++i) {
      for (const double edge : {field.x_lo, field.x_hi})
        events += static_cast<std::size_t>((f0.x[i] < edge) != (f1.x[i] < edge));
      for (const double edge : {field.y_lo, field.y_hi})
        events += static_cast<std::size_t>((f0.y[i] < edge) != (f1.y[i] < edge));
      // a bounce reverses a velocity component within the frame; the field changes it by <= a tau
      events += static_cast<std::size_t>(std::abs(f1.vx[i] - f0.vx[i]) > 10.0 * a);
      events += static_cast<std::size_t>(std::abs(f1.vy[i] - f0.vy[i]) > 10.0 * a);
      v_max = std::max(v_max, std::hypot(f1.vx[i], f1.vy[i]));
    }
  }
  ASSERT_GE(events, 8u) << "the scene is meant to cross the plate's edges";
  const double n_e = static_cast<double>(events);
  const double position_tolerance = 2.0 * n_e * a * h * T;
  const double conservation_tolerance = v_max * n_e * a * h;  // mass 1
  const double energy_tolerance = 2.0 * conservation_tolerance;
  const auto end_n = tn.frame(tn.n_frames() - 1), end_l = tl.frame(tl.n_frames() - 1);
  ASSERT_EQ(end_n.step, end_l.step);
  double dx_max = 0.0;
  for (std::size_t i = 0; i < 4; ++i)
    dx_max = std::max({dx_max, std::abs(end_n.x[i] - end_l.x[i]), std::abs(end_n.y[i] - end_l.y[i])});
  const auto et_n = tn.observable("E_T").value, et_l = tl.observable("E_T").value;
  const auto ep_n = tn.observable("E_P").value, ep_l = tl.observable("E_P").value;
  ASSERT_EQ(et_l.size(), et_n.size());
  ASSERT_EQ(ep_l.size(), ep_n.size());
  // Every row, not only the last: the bound at t <= T is below the one at T.
  double de_t = 0.0, de_p = 0.0;
  for (std::size_t k = 0; k < et_n.size(); ++k) {
    de_t = std::max(de_t, std::abs(et_n[k] - et_l[k]));
    de_p = std::max(de_p, std::abs(ep_n[k] - ep_l[k]));
  }
  RecordProperty("events", std::to_string(events));
  RecordProperty("position_difference", fmt::format("{:.3e}", dx_max));
  RecordProperty("position_tolerance", fmt::format("{:.3e}", position_tolerance));
  RecordProperty("E_T_difference", fmt::format("{:.3e}", de_t));
  RecordProperty("E_T_tolerance", fmt::format("{:.3e}", energy_tolerance));
  RecordProperty("E_P_difference", fmt::format("{:.3e}", de_p));
  EXPECT_LE(dx_max, position_tolerance);
  EXPECT_LE(de_t, energy_tolerance) << "E_T " << et_n.back() << " native, " << et_l.back() << " LAMMPS";
  // E_P is the field's potential (compute reduce of per-atom m U in LAMMPS, sim/field.hpp natively).
  EXPECT_LE(de_p, energy_tolerance + 2.0 * conservation_tolerance)
      << "E_P " << ep_n.back() << " native, " << ep_l.back() << " LAMMPS";
  // The bound is what any kick-drift-kick integrator guarantees. These two are the same one (the force of the
  // drifted positions, after the walls' mirror; the field needs no velocity, so the native v* plays no part)
  // and evaluate the same expressions on the same doubles (%.17g constants): they agree to round-off, which
  // only a crossing decided differently (a disk within round-off of an edge) could lift to the bound.
  EXPECT_LE(dx_max, 1e-9);
  EXPECT_LE(de_t, 1e-12 * et_n.front());
  // The field's work is seen (E_T swings by much more than the tolerance), and E_T + E_P is the initial
  // total to the events' error, in each engine.
  const auto [lo, hi] = std::minmax_element(et_n.begin(), et_n.end());
  EXPECT_GT(*hi - *lo, 10.0 * energy_tolerance);
  EXPECT_GT(std::abs(ep_n.back() - ep_n.front()), energy_tolerance + 2.0 * conservation_tolerance);
  EXPECT_NEAR(et_n.back() + ep_n.back(), et_n.front() + ep_n.front(), conservation_tolerance);
  EXPECT_NEAR(et_l.back() + ep_l.back(), et_l.front() + ep_l.front(), conservation_tolerance);
}

TEST_F(LammpsEngine, AMissingLmpIsExitTwoNamingThePackage) {
  EXPECT_FALSE(gb::engine::find_program("lmp", (dir_ / "nothing").string() + ":"));
  const auto case_file = two_disk_case("0,9.0,10.0,1.6e-4,0.0,0.0,1.0\n", "t_end = 60.0\n");
  const auto out = dir_ / "out.txt";
  const std::string cmd = fmt::format("PATH= '{}' run '{}' --engine lammps --out '{}' > '{}' 2>&1", GB_EXE,
                                      case_file.string(), (dir_ / "run").string(), out.string());
  const int rc = std::system(cmd.c_str());
  ASSERT_TRUE(WIFEXITED(rc));
  EXPECT_EQ(WEXITSTATUS(rc), 2);
  std::ifstream in(out);
  std::stringstream text;
  text << in.rdbuf();
  EXPECT_NE(text.str().find("apt-get install lammps"), std::string::npos) << text.str();
}

}  // namespace
