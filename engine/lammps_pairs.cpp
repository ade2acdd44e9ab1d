// SPDX-License-Identifier: MIT
// A [pairs] case's collisions in LAMMPS (engine/lammps.hpp, docs/lammps.md "Pair cases"): each collision set
// up as sim::collide sets it, run until the disks separate, its outcome converted into the native pairs.csv.
#include <fmt/core.h>

#include <cmath>
#include <fstream>
#include <limits>
#include <nlohmann/json.hpp>
#include <numbers>
#include <stdexcept>

#include "core/atomic_file.hpp"
#include "core/error.hpp"
#include "core/strings.hpp"
#include "core/version.hpp"
#include "engine/lammps.hpp"
#include "sim/contact/law_list.hpp"
#include "sim/pairs.hpp"
#include "sim/simulation.hpp"

namespace gb::engine {

namespace {

// One collision as sim::collide starts it (sim::collision_start: two unit disks, mass 1, I = 1/2, the surfaces
// 3 v dt apart, dt the native one: run.dt, or auto for this pair).
struct PairSetup {
  bool head_on = false;
  sim::PairDraw draw;
  double dt = 0.0;
  std::int64_t max_steps = 0;  // per phase (until the touch, then until the separation): sim::collide's bound
  double x[2] = {0.0, 0.0}, y[2] = {0.0, 0.0}, vx[2] = {0.0, 0.0};
};

std::vector<PairSetup> pair_setups(const core::Case& c) {
  const auto law = sim::contact::make_law(c.model);
  std::vector<PairSetup> out;
  const auto add = [&](bool head_on, const sim::PairDraw& d) {
    PairSetup p;
    p.head_on = head_on;
    p.draw = d;
    const sim::CollisionStart start = sim::collision_start(sim::pair_setup(c, law, d.speed, d.impact));
    p.dt = start.dt;
    p.max_steps = start.max_steps;
    for (std::size_t i = 0; i < 2; ++i) {
      p.x[i] = start.state.x[i];
      p.y[i] = start.state.y[i];
      p.vx[i] = start.state.vx[i];
    }
    out.push_back(p);
  };
  for (const auto& d : sim::draw_pairs(c.pairs))
    add(false, d);
  for (const double speed : {c.pairs.speed_lo, 0.5 * (c.pairs.speed_lo + c.pairs.speed_hi), c.pairs.speed_hi})
    add(true, sim::PairDraw{speed, 0.0});
  return out;
}

// sim/collide.cpp's pair frame: n from disk 1 to disk 0, v_n = (v_0 - v_1).n, v_t = (v_0 - v_1).t -
// sigma (omega_0 + omega_1) with t = z x n; the energy with I = 1/2 (unit disks); P; L about the centre of
// mass, spin included.
struct PairState {
  double x[2], y[2], vx[2], vy[2], w[2];
};
struct PairMeasure {
  double vn, vt, energy, px, py, L, overlap;
};
PairMeasure measure(const PairState& s) {
  const double dx = s.x[0] - s.x[1], dy = s.y[0] - s.y[1];
  const double r = std::hypot(dx, dy);
  const double nx = dx / r, ny = dy / r;
  const double dvx = s.vx[0] - s.vx[1], dvy = s.vy[0] - s.vy[1];
  PairMeasure m{};
  m.vn = dvx * nx + dvy * ny;
  m.vt = -dvx * ny + dvy * nx - (s.w[0] + s.w[1]);
  const double xc = 0.5 * (s.x[0] + s.x[1]), yc = 0.5 * (s.y[0] + s.y[1]);
  for (int i = 0; i < 2; ++i) {
    m.energy += 0.5 * (s.vx[i] * s.vx[i] + s.vy[i] * s.vy[i]) + 0.25 * s.w[i] * s.w[i];
    m.px += s.vx[i];
    m.py += s.vy[i];
    m.L += (s.x[i] - xc) * s.vy[i] - (s.y[i] - yc) * s.vx[i] + 0.5 * s.w[i];
  }
  m.overlap = 2.0 - r;
  return m;
}

}  // namespace

LammpsPairsExport export_lammps_pairs(const core::Case& c, const std::filesystem::path& dir) {
  const std::string where = c.file.string();
  if (!c.is_pairs()) throw InputError(fmt::format("{}: not a [pairs] case", where));
  {
    // sim::collide takes run.dt = "adaptive" as the auto step, which the export then writes: the same step.
    core::Case fixed = c;
    fixed.run.adaptive = false;
    check_lammps_run(fixed);
  }
  const auto setups = pair_setups(c);
  const auto law_params = sim::contact::make_law(c.model);
  const auto& p = std::get<sim::contact::HertzViscoelastic::Params>(law_params);
  std::filesystem::create_directories(dir);
  LammpsPairsExport e;
  e.dir = dir;
  e.input = dir / lammps_input_name;
  e.command = fmt::format("lmp -in {} -log {}", lammps_input_name, lammps_log_name);
  e.collisions = setups.size();
  std::string in = fmt::format(
      R"(# granbench {version}: the [pairs] case {name} for LAMMPS (docs/lammps.md, "Pair cases"). Run in this folder:
#   {command}
# then `granbench import-lammps .` writes pairs.csv as sim::run_pairs does.
# Each collision as sim::collide sets it up (two unit disks, the native dt, surfaces 3 v dt apart), run until
# the disks touch and then until they separate (fix halt every step, the native loop's test); the state at
# the separation is appended to {dump}. Reduced units (units lj): sigma, m, tau.
shell           rm -f {dump}
)",
      fmt::arg("version", gb::version), fmt::arg("name", c.name), fmt::arg("command", e.command),
      fmt::arg("dump", lammps_pairs_dump_name));
  nlohmann::json collisions = nlohmann::json::array();
  for (std::size_t k = 0; k < setups.size(); ++k) {
    const auto& s = setups[k];
    const std::string data_name = fmt::format("data.pair{}", k);
    std::string d = fmt::format(
        "granbench {}: case {}, collision {} (reduced units)\n\n2 atoms\n1 atom types\n\n"
        "-20 20 xlo xhi\n-20 20 ylo yhi\n-0.5 0.5 zlo zhi\n\nAtoms # sphere\n\n",
        gb::version, c.name, k);
    for (int i = 0; i < 2; ++i)
      d += fmt::format("{} 1 2 {:.17g} {:.17g} {:.17g} 0\n", i + 1, 1.0 / std::numbers::pi, s.x[i], s.y[i]);
    d += "\nVelocities\n\n";
    for (int i = 0; i < 2; ++i)
      d += fmt::format("{} {:.17g} 0 0 0 0 0\n", i + 1, s.vx[i]);
    core::write_text_atomically(dir / data_name, d);
    // x_gt at v_ref = v, twice the faster disk's speed, as the scene export takes it
    const auto l = lammps_law(p.A(), p.beta(), p.mu(), 1.0, s.draw.speed);
    in += fmt::format(
        R"(
# collision {k}: {kind}, v = {v:.17g} sigma/tau, b/(2 sigma) = {b:.17g}, dt = {dt:.17g} tau
clear
units           lj
dimension       2
atom_style      sphere
atom_modify     map array
boundary        m m p
comm_modify     vel yes
read_data       {data}
set             group all mass 1.0
pair_style      granular
pair_coeff      * * hertz {k_n:.17g} {eta:.17g} damping viscoelastic tangential linear_nohistory {xgt:.17g} {mu:.17g} limit_damping
neighbor        0.3 bin
neigh_modify    delay 0 every 1 check yes
fix             gbIntegrate all nve/sphere disc
fix             gbPlane all enforce2d
timestep        {dt:.17g}
thermo          0
variable        gbOverlap equal 2.0-sqrt((x[1]-x[2])^2+(y[1]-y[2])^2)
fix             gbTouch all halt 1 v_gbOverlap > 0.0 error continue
run             {max} post no
unfix           gbTouch
fix             gbApart all halt 1 v_gbOverlap <= 0.0 error continue
run             {max} post no
write_dump      all custom {dump} id x y vx vy omegaz radius modify sort id format float %.17g append yes
)",
        fmt::arg("k", k), fmt::arg("kind", s.head_on ? "head-on calibration" : "random"),
        fmt::arg("v", s.draw.speed), fmt::arg("b", s.draw.impact), fmt::arg("dt", s.dt),
        fmt::arg("data", data_name), fmt::arg("k_n", l.k_n), fmt::arg("eta", l.eta_n0),
        fmt::arg("xgt", l.x_gt), fmt::arg("mu", l.mu), fmt::arg("max", s.max_steps),
        fmt::arg("dump", lammps_pairs_dump_name));
    collisions.push_back({{"kind", s.head_on ? "head_on" : "random"},
                          {"speed", s.draw.speed},
                          {"impact", s.draw.impact},
                          {"dt", s.dt},
                          {"max_steps", s.max_steps},
                          {"x", {s.x[0], s.x[1]}},
                          {"y", {s.y[0], s.y[1]}},
                          {"vx", {s.vx[0], s.vx[1]}}});
  }
  core::write_text_atomically(e.input, in);
  core::write_text_atomically(dir / "case.toml", c.resolved_toml());
  const nlohmann::json meta = {{"schema", "granbench-lammps-pairs/1"},
                               {"code_version", gb::version},
                               {"case", c.name},
                               {"collisions", collisions}};
  core::write_text_atomically(dir / lammps_meta_name, meta.dump(2) + "\n");
  core::write_text_atomically(
      dir / "README",
      fmt::format("The [pairs] case {} for LAMMPS (granbench {}, docs/lammps.md). In this folder:\n"
                  "  {}\nthen: granbench import-lammps {}\n",
                  c.name, gb::version, e.command, dir.string()));
  return e;
}

LammpsPairsImport import_lammps_pairs(const std::filesystem::path& dir,
                                      const std::filesystem::path& out_dir) {
  const auto meta_path = dir / lammps_meta_name;
  nlohmann::json meta;
  try {
    meta = nlohmann::json::parse(core::read_text_file(meta_path));
  } catch (const nlohmann::json::exception& e) {
    throw IoError(fmt::format("{}: {}", meta_path.string(), e.what()));
  }
  if (meta.value("schema", "") != "granbench-lammps-pairs/1")
    throw IoError(fmt::format("{}: schema: expected \"granbench-lammps-pairs/1\"", meta_path.string()));
  LammpsPairsImport r;
  {
    std::ifstream log(dir / lammps_log_name);
    std::string first;
    if (!log || !std::getline(log, first) || !first.starts_with("LAMMPS (")) {
      throw IoError(fmt::format("{}: no 'LAMMPS (version)' first line: did LAMMPS run in {}?",
                                (dir / lammps_log_name).string(), dir.string()));
    }
    r.lammps_version = std::string(core::trim(first.substr(8, first.find(')') - 8)));
  }
  const auto dump_path = dir / lammps_pairs_dump_name;
  std::ifstream dump(dump_path);
  if (!dump) throw IoError(fmt::format("{}: cannot read the file (LAMMPS's write_dump)", dump_path.string()));
  DumpReader reader(dump, dump_path.string());
  std::string text = fmt::format("# granbench {}: case {}; reduced units (engine lammps, LAMMPS {})\n",
                                 gb::version, meta.value("case", ""), r.lammps_version);
  text +=
      "kind,speed,impact,energy_ratio,eps_n,eps_t,px_before,py_before,px_after,py_after,L_before,L_after\n";
  try {
    const auto& list = meta.at("collisions");
    for (std::size_t k = 0; k < list.size(); ++k) {
      const auto& m = list[k];
      const auto f = reader.next();
      if (!f || f->size() != 2) {
        throw IoError(fmt::format("{}: collision {} of {}: expected its state at the separation (2 atoms)",
                                  dump_path.string(), k, list.size()));
      }
      const PairState before{{m.at("x")[0].get<double>(), m.at("x")[1].get<double>()},
                             {m.at("y")[0].get<double>(), m.at("y")[1].get<double>()},
                             {m.at("vx")[0].get<double>(), m.at("vx")[1].get<double>()},
                             {0.0, 0.0},
                             {0.0, 0.0}};
      const PairState after{{f->x[0], f->x[1]},
                            {f->y[0], f->y[1]},
                            {f->vx[0], f->vx[1]},
                            {f->vy[0], f->vy[1]},
                            {f->omega[0], f->omega[1]}};
      const PairMeasure b = measure(before), a = measure(after);
      if (!(a.overlap <= 0.0)) {
        throw NumericalError(fmt::format(
            "{}: collision {} (speed {} sigma/tau, impact {}): the disks did not separate within {} steps",
            dump_path.string(), k, m.at("speed").get<double>(), m.at("impact").get<double>(),
            m.at("max_steps").get<std::int64_t>()));
      }
      const double eps_n = -a.vn / b.vn;
      const double eps_t = std::abs(b.vt) > 0.0 ? -a.vt / b.vt : std::numeric_limits<double>::quiet_NaN();
      text += fmt::format(
          "{},{:.17g},{:.17g},{:.17g},{:.17g},{:.17g},{:.17g},{:.17g},{:.17g},{:.17g},{:.17g},{:.17g}\n",
          m.at("kind").get<std::string>(), m.at("speed").get<double>(), m.at("impact").get<double>(),
          a.energy / b.energy, eps_n, eps_t, b.px, b.py, a.px, a.py, b.L, a.L);
      ++r.collisions;
    }
  } catch (const nlohmann::json::exception& e) {
    throw IoError(fmt::format("{}: {}", meta_path.string(), e.what()));
  }
  std::filesystem::create_directories(out_dir);
  r.file = out_dir / "pairs.csv";
  core::write_text_atomically(r.file, text);
  return r;
}

LammpsPairsRun run_lammps_pairs(const core::Case& c, const std::filesystem::path& out_dir,
                                const std::atomic<bool>* stop) {
  const std::vector<std::string> argv = lammps_argv(1);
  LammpsPairsRun r;
  const auto dir = out_dir / "lammps";
  for (const auto name : {lammps_pairs_dump_name, lammps_log_name})
    std::filesystem::remove(dir / name);
  r.exported = export_lammps_pairs(c, dir);
  const auto seconds = run_exported(argv, dir, stop);
  if (!seconds) {
    r.interrupted = true;
    return r;
  }
  r.seconds = *seconds;
  r.imported = import_lammps_pairs(dir, out_dir);
  return r;
}

}  // namespace gb::engine
