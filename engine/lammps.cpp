// SPDX-License-Identifier: MIT
#include "engine/lammps.hpp"

#include <fcntl.h>
#include <fmt/core.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <atomic>
#include <chrono>
#include <cmath>
#include <csignal>
#include <cstdlib>
#include <fstream>
#include <limits>
#include <map>
#include <nlohmann/json.hpp>
#include <numbers>
#include <span>
#include <sstream>
#include <stdexcept>
#include <thread>

#include "core/atomic_file.hpp"
#include "core/error.hpp"
#include "core/strings.hpp"
#include "core/trajectory.hpp"
#include "core/version.hpp"
#include "sim/contact/law_list.hpp"
#include "sim/field.hpp"
#include "sim/run.hpp"
#include "sim/simulation.hpp"

extern char** environ;

namespace gb::engine {

namespace {

// The observables LAMMPS prints (fix print), one row per observation: the native observables (sim/simulation.hpp)
// before the centre-of-mass correction, which the importer applies.
constexpr std::string_view lammps_obs_columns =
    "step E_T E_R momentum_x momentum_y L_origin sum_mx sum_my contact_ends min_pair_distance";
constexpr std::size_t lammps_obs_count = 10;
// With a [field], one more column: E_P (sim/field.hpp's sum_i m_i U(x_i, y_i)).
constexpr std::string_view lammps_field_column = " E_P";

std::int64_t steps_of(double interval, double dt) {  // as sim/run.cpp
  return interval > 0.0 ? std::max<std::int64_t>(1, std::llround(std::min(interval / dt, 1e15)))
                        : std::int64_t{0};
}

// Is `step` a row of the native run's observables (sim/run.cpp: every observe_every steps, every frame and
// the last step)?
bool native_row(std::int64_t step, std::int64_t observe_every, std::int64_t frame_every, std::int64_t total) {
  return step % observe_every == 0 || (frame_every > 0 && step % frame_every == 0) || step == total;
}

// The touching pairs of a `dump local` (lammps_contacts_name: "ITEM: ENTRIES id1 id2 dist" per step) as
// (contacts, max_overlap) per step with the native test: overlap R_i + R_j - d, a contact when positive.
std::map<std::int64_t, std::pair<double, double>> read_touching(const std::filesystem::path& path,
                                                                const std::vector<double>& radius) {
  std::ifstream in(path);
  if (!in)
    throw IoError(
        fmt::format("{}: cannot read the file (LAMMPS's dump local of the touching pairs)", path.string()));
  std::map<std::int64_t, std::pair<double, double>> out;
  std::size_t line_no = 0;
  std::string s;
  const auto next = [&](const char* expecting) {
    if (!std::getline(in, s))
      throw IoError(fmt::format("{}:{}: the file ends; expected {}", path.string(), line_no + 1, expecting));
    ++line_no;
    return std::string(core::trim(s));
  };
  while (std::getline(in, s)) {
    ++line_no;
    if (core::trim(s).empty()) continue;
    if (core::trim(s) != "ITEM: TIMESTEP")
      throw IoError(fmt::format("{}:{}: '{}': expected 'ITEM: TIMESTEP'", path.string(), line_no, s));
    const std::string step_text = next("the step");
    if (next("ITEM: NUMBER OF ENTRIES") != "ITEM: NUMBER OF ENTRIES")
      throw IoError(fmt::format("{}:{}: expected 'ITEM: NUMBER OF ENTRIES'", path.string(), line_no));
    const std::string count_text = next("the number of entries");
    for (int k = 0; k < 5; ++k)  // ITEM: BOX BOUNDS, its 3 lines, ITEM: ENTRIES
      next("the box bounds and 'ITEM: ENTRIES'");
    char* end = nullptr;
    const long long step = std::strtoll(step_text.c_str(), &end, 10);
    const long long count = std::strtoll(count_text.c_str(), nullptr, 10);
    if (end == step_text.c_str() || step < 0 || count < 0)
      throw IoError(
          fmt::format("{}:{}: bad step '{}' or count '{}'", path.string(), line_no, step_text, count_text));
    double contacts = 0.0, overlap = 0.0;
    for (long long k = 0; k < count; ++k) {
      const std::string row = next("a pair's row");
      std::istringstream ls(row);
      double id1 = 0.0, id2 = 0.0, d = 0.0;
      if (!(ls >> id1 >> id2 >> d) || id1 < 1.0 || id2 < 1.0 || id1 > static_cast<double>(radius.size()) ||
          id2 > static_cast<double>(radius.size())) {
        throw IoError(fmt::format("{}:{}: '{}': expected 'id1 id2 distance' with ids 1..{}", path.string(),
                                  line_no, row, radius.size()));
      }
      const double xi =
          radius[static_cast<std::size_t>(id1) - 1] + radius[static_cast<std::size_t>(id2) - 1] - d;
      if (xi > 0.0) {
        contacts += 1.0;
        overlap = std::max(overlap, xi);
      }
    }
    out.emplace(static_cast<std::int64_t>(step), std::make_pair(contacts, overlap));
  }
  return out;
}

double remainder_2pi(double a) {
  return a - 2.0 * std::numbers::pi * std::round(a / (2.0 * std::numbers::pi));
}

}  // namespace

LammpsLaw lammps_law(double A, double beta, double mu, double radius, double v_ref) {
  // masses R^2 (sim/state.hpp): m_eff = R^2/2, R_eff = R/2
  return lammps_pair_law(A, beta, mu, 0.5 * radius * radius, 0.5 * radius, v_ref);
}

LammpsLaw lammps_pair_law(double A, double beta, double mu, double m_eff, double r_eff, double v_ref) {
  // sim/contact/laws/hertz_viscoelastic.hpp: k = 2^{-5/2}, k* = k sqrt(2 R_eff), F_v = (3/2) k* A sqrt(xi) dxi/dt
  constexpr double k = sim::contact::HertzViscoelastic::hertz_k;
  LammpsLaw l;
  l.k_n = std::sqrt(2.0) * k;
  l.eta_n0 = 1.5 * l.k_n * A / m_eff;
  l.mu = mu;
  l.v_ref = v_ref;
  // xi_max of an elastic head-on contact (the law's max_overlap): (5 m_eff v^2 / (4 k*))^{2/5}
  l.xi_ref =
      v_ref > 0.0 ? std::pow(5.0 * m_eff * v_ref * v_ref / (4.0 * l.k_n * std::sqrt(r_eff)), 0.4) : 1e-3;
  // <sqrt(xi)>/sqrt(xi_max) over that contact: B(3/5, 1/2) / B(2/5, 1/2)
  const double c = std::tgamma(0.6) * std::tgamma(0.9) / (std::tgamma(1.1) * std::tgamma(0.4));
  l.sqrt_xi_mean = v_ref > 0.0 ? c * std::sqrt(l.xi_ref) : std::sqrt(l.xi_ref);
  const double eta_t_per_x = l.eta_n0 * m_eff * std::sqrt(r_eff) * l.sqrt_xi_mean;
  l.x_gt = eta_t_per_x > 0.0 ? beta / eta_t_per_x : 0.0;
  return l;
}

RadiusTypes radius_types(const std::vector<double>& radii, std::size_t max_types,
                         std::size_t max_wall_groups) {
  RadiusTypes t;
  if (radii.empty()) return t;
  max_types = std::max<std::size_t>(1, max_types);
  max_wall_groups = std::max<std::size_t>(1, max_wall_groups);
  std::vector<double> distinct = radii;
  std::sort(distinct.begin(), distinct.end());
  distinct.erase(std::unique(distinct.begin(), distinct.end()), distinct.end());
  // each type's members' smallest and largest radius
  std::vector<double> lo, hi;
  t.type_of.resize(radii.size());
  if (distinct.size() <= max_types) {
    t.radius = distinct;
    lo = hi = distinct;
    for (std::size_t i = 0; i < radii.size(); ++i) {
      t.type_of[i] =
          static_cast<int>(std::lower_bound(distinct.begin(), distinct.end(), radii[i]) - distinct.begin()) +
          1;
    }
  } else {
    t.exact = false;
    const double r_lo = distinct.front(), width = (distinct.back() - r_lo) / static_cast<double>(max_types);
    const auto bin_of = [&](double r) {
      return std::min(max_types - 1, static_cast<std::size_t>(std::floor((r - r_lo) / width)));
    };
    std::vector<double> bin_lo(max_types, std::numeric_limits<double>::infinity()),
        bin_hi(max_types, -std::numeric_limits<double>::infinity());
    for (const double r : distinct) {
      const std::size_t b = bin_of(r);
      bin_lo[b] = std::min(bin_lo[b], r);
      bin_hi[b] = std::max(bin_hi[b], r);
    }
    std::vector<int> type_of_bin(max_types, 0);
    for (std::size_t b = 0; b < max_types; ++b) {
      if (!(bin_lo[b] <= bin_hi[b])) continue;  // an empty bin has no type
      lo.push_back(bin_lo[b]);
      hi.push_back(bin_hi[b]);
      t.radius.push_back(0.5 * (bin_lo[b] + bin_hi[b]));
      type_of_bin[b] = static_cast<int>(t.radius.size());
    }
    for (std::size_t i = 0; i < radii.size(); ++i) {
      t.type_of[i] = type_of_bin[bin_of(radii[i])];
      const double rt = t.radius[static_cast<std::size_t>(t.type_of[i] - 1)];
      t.mass_residual = std::max(t.mass_residual, std::abs(radii[i] * radii[i] - rt * rt) / (rt * rt));
    }
  }
  // wall groups: one per type, or contiguous runs of types
  const std::size_t k = t.types(), g = std::min(k, max_wall_groups);
  t.wall_group_of.resize(k);
  std::vector<double> g_lo(g, std::numeric_limits<double>::infinity()),
      g_hi(g, -std::numeric_limits<double>::infinity());
  for (std::size_t ty = 0; ty < k; ++ty) {
    const std::size_t grp = ty * g / k;
    t.wall_group_of[ty] = static_cast<int>(grp) + 1;
    g_lo[grp] = std::min(g_lo[grp], lo[ty]);
    g_hi[grp] = std::max(g_hi[grp], hi[ty]);
  }
  for (std::size_t grp = 0; grp < g; ++grp)
    t.wall_radius.push_back(g_lo[grp] == g_hi[grp] ? g_lo[grp] : 0.5 * (g_lo[grp] + g_hi[grp]));
  for (std::size_t i = 0; i < radii.size(); ++i) {
    const auto grp =
        static_cast<std::size_t>(t.wall_group_of[static_cast<std::size_t>(t.type_of[i] - 1)] - 1);
    t.wall_residual = std::max(t.wall_residual, std::abs(radii[i] - t.wall_radius[grp]));
  }
  return t;
}

void check_lammps_run(const core::Case& c) {
  const std::string where = c.file.string();
  if (c.run.adaptive) {
    // LAMMPS's fix dt/reset bounds how far an atom moves in one step (Xmax = |v| dt + |f|/(2m) dt^2, every N
    // steps); the native rule takes the contact time of the pairs' approach speeds (sim/adaptive_step.hpp), so
    // no Xmax gives the same steps, and fix print and dump write at steps, not at the case's times.
    throw InputError(fmt::format(
        "{}: run.dt = \"adaptive\": LAMMPS has no such step (its fix dt/reset bounds a step's displacement, "
        "not the contact time of sim/adaptive_step.hpp, and its outputs fall on steps, not on the case's "
        "times); with --engine lammps use a fixed step: run.dt = \"auto\" (e.g. --set 'run.dt=\"auto\"') "
        "or a number of tau",
        where));
  }
  if (c.run.integrator != core::Integrator::verlet) {
    throw InputError(fmt::format(
        "{}: run.integrator = \"{}\": LAMMPS integrates with velocity Verlet only (fix nve/sphere); with "
        "--engine lammps use run.integrator = \"verlet\"",
        where, core::to_string(c.run.integrator)));
  }
  if (c.run.onset != core::Onset::none) {
    throw InputError(
        fmt::format("{}: run.onset = \"{}\": LAMMPS has no onset correction (sim/contact/onset.hpp); with "
                    "--engine lammps "
                    "use run.onset = \"none\"",
                    where, core::to_string(c.run.onset)));
  }
  if (c.model.law != "hertz_viscoelastic") {
    throw InputError(
        fmt::format("{}: model.law = \"{}\": the LAMMPS mapping exists for \"hertz_viscoelastic\" "
                    "only (docs/lammps.md)",
                    where, c.model.law));
  }
}

LammpsExport export_lammps(const core::Case& c, const std::filesystem::path& dir) {
  const std::string where = c.file.string();
  if (c.is_pairs()) {
    throw InputError(fmt::format(
        "{}: a [pairs] case has no scene: its collisions go through export_lammps_pairs (`granbench run "
        "CASE --engine lammps` does)",
        where));
  }
  if (c.is_experiment()) {
    throw InputError(fmt::format(
        "{}: an experiment case runs through `granbench pipeline` (its film, detection and PIV); its model "
        "sides are plain cases that --engine lammps runs: `granbench run RUN_DIR/<side>/case.toml --engine "
        "lammps`",
        where));
  }
  check_lammps_run(c);
  sim::SceneReport scene;
  const auto ic = sim::initial_conditions(c, &scene);
  if (ic.size() == 0) throw InputError(fmt::format("{}: no disks to export", where));
  const double radius = ic.radius[0];
  const RadiusTypes types = radius_types(ic.radius);
  const bool unequal = types.types() > 1;
  // dt exactly as sim/run.cpp chooses it
  const auto law_params = sim::contact::make_law(c.model);
  const sim::State state = sim::State::from_initial(ic);
  const sim::Field field = sim::Field::from_case(c.field, c.box);
  double dt = c.run.dt ? *c.run.dt
                       : sim::auto_time_step(law_params, state, c.run.steps_per_contact,
                                             c.run.friction_dt_fraction, field);
  if (!c.run.dt && c.run.frame_interval > 0.0)
    dt = c.run.frame_interval / std::ceil(c.run.frame_interval / dt);
  const double steps = std::ceil(c.run.t_end / dt - 1e-9);
  if (!(steps <= 1e15)) {
    throw InputError(
        fmt::format("{}: run.t_end = {:.6g} tau is {:.3g} steps of dt = {:.6g} tau: more than 1e15", where,
                    c.run.t_end, steps, dt));
  }
  LammpsExport e;
  e.dir = dir;
  e.n = ic.size();
  e.dt = dt;
  e.steps = static_cast<std::int64_t>(steps);
  e.observe_every = std::max<std::int64_t>(1, steps_of(c.run.observe_interval, dt));
  e.frame_every = steps_of(c.run.frame_interval, dt);
  double v_max = 0.0;
  for (std::size_t i = 0; i < ic.size(); ++i)
    v_max = std::max(v_max, std::hypot(ic.vx[i], ic.vy[i]));
  const auto& p = std::get<sim::contact::HertzViscoelastic::Params>(law_params);
  e.law = lammps_law(p.A(), p.beta(), p.mu(), radius, 2.0 * v_max);
  e.types = types;
  // Unequal radii: per type pair, the law of the types' radii (masses R^2). Exact types carry their members'
  // radius; binned ones the bin's midpoint, a relative error of at most types.mass_residual in m_eff.
  std::string pair_coeffs;
  const auto coeff_line = [](const std::string& pair, const LammpsLaw& l) {
    return fmt::format(
        "pair_coeff      {} hertz {:.17g} {:.17g} damping viscoelastic tangential linear_nohistory {:.17g} "
        "{:.17g} limit_damping\n",
        pair, l.k_n, l.eta_n0, l.x_gt, l.mu);
  };
  if (!unequal) {
    pair_coeffs = coeff_line("* *", e.law);
  } else {
    for (std::size_t a = 0; a < types.types(); ++a) {
      for (std::size_t b = a; b < types.types(); ++b) {
        const double ra = types.radius[a], rb = types.radius[b];
        const double ma = ra * ra, mb = rb * rb;
        const auto l =
            lammps_pair_law(p.A(), p.beta(), p.mu(), ma * mb / (ma + mb), ra * rb / (ra + rb), 2.0 * v_max);
        if (a == 0 && b == 0) e.law = l;
        pair_coeffs += coeff_line(fmt::format("{} {}", a + 1, b + 1), l);
      }
    }
  }

  std::filesystem::create_directories(dir);
  e.input = dir / lammps_input_name;
  e.data = dir / lammps_data_name;
  e.command = fmt::format("lmp -in {} -log {}", lammps_input_name, lammps_log_name);

  // The data file: atom_style hybrid sphere dipole, "id type x y z diameter density q mux muy muz"; the dipole
  // (cos angle, sin angle) is turned by fix nve/sphere's `update dipole` with the half-step omega, as the native
  // angle. Velocities "id vx vy vz wx wy wz". LAMMPS id k+1 is disk k of the input.
  {
    std::string d = fmt::format(
        "granbench {}: case {} (reduced units: sigma, m, tau; LAMMPS id k+1 = disk k of the input)\n\n"
        "{} atoms\n{} atom types\n\n0 {:.17g} xlo xhi\n0 {:.17g} ylo yhi\n-0.5 0.5 zlo zhi\n\n"
        "Atoms # hybrid\n\n",
        gb::version, c.name, ic.size(), types.types(), c.box.width, c.box.height);
    // With unequal radii the charge q (unused: no Coulomb pair style) carries R^2, which sets the mass and
    // the moment of inertia exactly (LAMMPS's atom-style variables have no radius).
    for (std::size_t i = 0; i < ic.size(); ++i)
      d += fmt::format("{} {} {:.17g} {:.17g} 0 {:.17g} {:.17g} {:.17g} 1 0 0\n", i + 1, types.type_of[i],
                       ic.x[i], ic.y[i], 2.0 * ic.radius[i], 1.0 / std::numbers::pi,
                       unequal ? ic.radius[i] * ic.radius[i] : 0.0);
    d += "\nVelocities\n\n";
    for (std::size_t i = 0; i < ic.size(); ++i)
      d += fmt::format("{} {:.17g} {:.17g} 0 0 0 {:.17g}\n", i + 1, ic.vx[i], ic.vy[i], ic.omega[i]);
    core::write_text_atomically(e.data, d);
  }

  const bool walls = c.box.walls == core::Walls::specular;
  const bool last_recorded =
      e.steps % e.observe_every == 0 || (e.frame_every > 0 && e.steps % e.frame_every == 0);
  const double r2 = radius * radius;
  const std::string print_line = fmt::format(
      "\"$(step) $(c_gbET:%.17g) $(c_gbER:%.17g) $(c_gbPx:%.17g) $(c_gbPy:%.17g) $(c_gbL:%.17g) "
      "$(c_gbMx:%.17g) $(c_gbMy:%.17g) $(c_gbNc) $(c_gbDmin:%.17g){}\"",
      field.on ? " $(c_gbEP:%.17g)" : "");
  const std::string obs_columns =
      std::string(lammps_obs_columns) + std::string(field.on ? lammps_field_column : "");
  const std::string dump_columns = "id x y vx vy omegaz radius mux muy";
  // The mass: R^2 for one radius; with unequal radii each disk's q = R_i^2 (the data file).
  const std::string mass_line =
      unequal ? std::string("variable        gbMass atom q\nset             group all mass v_gbMass\n")
              : fmt::format("set             group all mass {:.17g}\n", r2);
  std::string law_block;
  if (!unequal) {
    law_block = fmt::format(
        R"(# The paper's law (sim/contact/laws/hertz_viscoelastic.hpp), equal radii R = {radius:.17g}:
#   hertz k_n = sqrt(2) k = {k_n:.17g}         (F_e = k_n sqrt(R_eff) xi^3/2 = k sqrt(2 R_eff) xi^3/2)
#   viscoelastic eta_n0 = 1.5 k_n A / m_eff = {eta:.17g}   (A = {A:.17g}, m_eff = R^2/2)
#   limit_damping: F_n >= 0, the native clamp
#   linear_nohistory x_gt = {xgt:.17g}, mu = {mu:.17g}: beta = {beta:.17g} on time average over an elastic head-on
#     contact at v_ref = {vref:.6g} (xi_max = {xiref:.6g}); the tangential damping grows as sqrt(xi) here
)",
        fmt::arg("radius", radius), fmt::arg("k_n", e.law.k_n), fmt::arg("eta", e.law.eta_n0),
        fmt::arg("A", p.A()), fmt::arg("xgt", e.law.x_gt), fmt::arg("mu", e.law.mu),
        fmt::arg("beta", p.beta()), fmt::arg("vref", e.law.v_ref), fmt::arg("xiref", e.law.xi_ref));
  } else {
    law_block = fmt::format(
        R"(# The paper's law (sim/contact/laws/hertz_viscoelastic.hpp), unequal radii: {types} atom types ({how}),
# masses R^2, per type pair I J with m_eff = m_I m_J/(m_I + m_J), R_eff = R_I R_J/(R_I + R_J):
#   hertz k_n = sqrt(2) k = {k_n:.17g} for every pair (F_e = k_n sqrt(R_eff) xi^3/2 = k sqrt(2 R_eff) xi^3/2)
#   viscoelastic eta_n0 = 1.5 k_n A / m_eff (A = {A:.17g}): LAMMPS multiplies it by the pair's m_eff
#   limit_damping: F_n >= 0, the native clamp
#   linear_nohistory x_gt, mu = {mu:.17g}: beta = {beta:.17g} on time average over the pair's elastic head-on
#     contact at v_ref = {vref:.6g}; the tangential damping grows as sqrt(xi) here
)",
        fmt::arg("types", types.types()),
        fmt::arg("how", types.exact ? std::string("one per distinct radius: exact")
                                    : fmt::format("bins of radius; m_eff within {:.3g} of the disks'",
                                                  types.mass_residual)),
        fmt::arg("k_n", e.law.k_n), fmt::arg("A", p.A()), fmt::arg("mu", e.law.mu),
        fmt::arg("beta", p.beta()), fmt::arg("vref", e.law.v_ref));
  }
  std::string in = fmt::format(
      R"(# granbench {version}: case {name} for LAMMPS (docs/lammps.md). Run in this folder:
#   {command}            (or: mpirun -np N {command})
# then `granbench import-lammps .` writes trajectory.h5 and observables.csv as a native run.
# Reduced units (units lj): length sigma = disk radius, mass m, time tau = sigma sqrt(m/V0).
units           lj
dimension       2
atom_style      hybrid sphere dipole
boundary        {boundary} p
comm_modify     vel yes
read_data       {data}
{mass_line}
{law_block}pair_style      granular
{pair_coeffs}
neighbor        0.3 bin
neigh_modify    delay 0 every 1 check yes

# velocity Verlet, I = m R^2/2 (disc); the dipole carries the angle
fix             gbIntegrate all nve/sphere update dipole disc
fix             gbPlane all enforce2d
)",
      fmt::arg("version", gb::version), fmt::arg("name", c.name), fmt::arg("command", e.command),
      fmt::arg("boundary", walls ? "f f" : "m m"), fmt::arg("data", lammps_data_name),
      fmt::arg("mass_line", mass_line), fmt::arg("law_block", law_block),
      fmt::arg("pair_coeffs", pair_coeffs));
  if (walls && !unequal) {
    in += fmt::format(
        "# specular walls: a disk's edge at the wall is its centre at R from it; wall/reflect mirrors the\n"
        "# position and reverses the normal velocity after the drift, as the native wall\n"
        "fix             gbWalls all wall/reflect xlo {0:.17g} xhi {1:.17g} ylo {0:.17g} yhi {2:.17g}\n",
        radius, c.box.width - radius, c.box.height - radius);
  } else if (walls) {
    // One wall/reflect per group of types, its planes at the group's radius (exact while every group has
    // one radius; else within types.wall_residual sigma of each disk's).
    in += fmt::format(
        "# specular walls: a disk's edge at the wall is its centre at R from it; wall/reflect mirrors the\n"
        "# position and reverses the normal velocity after the drift, as the native wall. One per group of\n"
        "# types, the planes at the group's radius ({})\n",
        types.wall_residual == 0.0 ? std::string("each group has one radius: exact")
                                   : fmt::format("within {:.3g} sigma of each disk's", types.wall_residual));
    for (std::size_t g = 0; g < types.wall_groups(); ++g) {
      std::string members;
      for (std::size_t ty = 0; ty < types.types(); ++ty)
        if (types.wall_group_of[ty] == static_cast<int>(g) + 1) members += fmt::format(" {}", ty + 1);
      const double rg = types.wall_radius[g];
      in += fmt::format(
          "group           gbWall{0} type{1}\n"
          "fix             gbWalls{0} gbWall{0} wall/reflect xlo {2:.17g} xhi {3:.17g} ylo {2:.17g} yhi "
          "{4:.17g}\n",
          g + 1, members, rg, c.box.width - rg, c.box.height - rg);
    }
  }
  if (field.on) {
    // sim/field.hpp, reduced units (sigma/tau^2; x, y from the box's corner, which is LAMMPS's origin):
    //   F_x = m (g t_x + g sin(theta) ([x < x_lo] - [x > x_hi])), F_y alike,
    //   E_P = m (g sin(theta) ((x_lo - x)[x < x_lo] + (x - x_hi)[x > x_hi] + (y_lo - y)[y < y_lo]
    //            + (y - y_hi)[y > y_hi]) - g (t_x x + t_y y)),
    // the force evaluated at the drifted positions, after wall/reflect, as the native step does. E_P is a
    // compute reduce of its per-atom variable, evaluated at the printed steps only: given to addforce's
    // `energy` keyword it would be evaluated at every step, which made an apparatus run 2.6 times slower.
    in += fmt::format(
        R"(
# The external field [field] (sim/field.hpp): ramps g sin(theta) = {ar:.17g} outside the plate
# [{xlo:.17g}, {xhi:.17g}] x [{ylo:.17g}, {yhi:.17g}], tilt g (t_x, t_y) = ({ax:.17g}, {ay:.17g}); sigma/tau^2
variable        gbFx atom mass*({ax:.17g}+{ar:.17g}*((x<{xlo:.17g})-(x>{xhi:.17g})))
variable        gbFy atom mass*({ay:.17g}+{ar:.17g}*((y<{ylo:.17g})-(y>{yhi:.17g})))
variable        gbEp atom mass*({ar:.17g}*(({xlo:.17g}-x)*(x<{xlo:.17g})+(x-{xhi:.17g})*(x>{xhi:.17g})+({ylo:.17g}-y)*(y<{ylo:.17g})+(y-{yhi:.17g})*(y>{yhi:.17g}))-({ax:.17g}*x+{ay:.17g}*y))
fix             gbField all addforce v_gbFx v_gbFy 0.0
compute         gbEP all reduce sum v_gbEp
)",
        fmt::arg("ar", field.a_ramp), fmt::arg("xlo", field.x_lo), fmt::arg("xhi", field.x_hi),
        fmt::arg("ylo", field.y_lo), fmt::arg("yhi", field.y_hi), fmt::arg("ax", field.ax),
        fmt::arg("ay", field.ay));
  }
  in += fmt::format(
      R"(
# The observables (sim/simulation.hpp), before the centre-of-mass correction the importer applies
compute         gbW all property/atom omegaz
variable        gbEt atom 0.5*mass*(vx*vx+vy*vy)
variable        gbEr atom 0.25*mass*{r2}*c_gbW*c_gbW
variable        gbPxa atom mass*vx
variable        gbPya atom mass*vy
variable        gbLa atom mass*(x*vy-y*vx)+0.5*mass*{r2}*c_gbW
variable        gbMxa atom mass*x
variable        gbMya atom mass*y
compute         gbET all reduce sum v_gbEt
compute         gbER all reduce sum v_gbEr
compute         gbPx all reduce sum v_gbPxa
compute         gbPy all reduce sum v_gbPya
compute         gbL all reduce sum v_gbLa
compute         gbMx all reduce sum v_gbMxa
compute         gbMy all reduce sum v_gbMya
compute         gbContacts all contact/atom
compute         gbNc all reduce sum c_gbContacts
compute         gbPairs all pair/local dist
compute         gbDmin all reduce min c_gbPairs

timestep        {dt:.17g}
# a row at step 0, then at the native run's rows: every {oe} steps, every frame ({fe}), and the last step
fix             gbObs0 all print 1 {line} file {obs} screen no title "# {columns}"
run             0 post no
unfix           gbObs0
variable        gbNextO equal (floor(step/{oe})+1)*{oe}
variable        gbNextF equal (floor(step/{fe_or_oe})+1)*{fe_or_oe}
variable        gbNextOF equal v_gbNextO-(v_gbNextO>v_gbNextF)*(v_gbNextO-v_gbNextF)
variable        gbNext equal v_gbNextOF-(v_gbNextOF>{total})*(step<{total})*(v_gbNextOF-{total})
fix             gbObs all print v_gbNext {line} append {obs} screen no
)",
      fmt::arg("r2", unequal ? std::string("q") : fmt::format("{:.17g}", r2)), fmt::arg("dt", dt),
      fmt::arg("oe", e.observe_every), fmt::arg("fe", e.frame_every),
      fmt::arg("fe_or_oe", e.frame_every > 0 ? e.frame_every : e.observe_every), fmt::arg("total", e.steps),
      fmt::arg("line", print_line), fmt::arg("obs", lammps_observables_name),
      fmt::arg("columns", obs_columns));
  if (e.frame_every > 0) {
    in += fmt::format(
        "dump            gbFrames all custom {} {} {}\n"
        "dump_modify     gbFrames sort id format float %.17g\n",
        e.frame_every, lammps_frames_name, dump_columns);
  }
  if (unequal) {
    // The contacts and the largest overlap need each pair's radii: the pairs within R_i + R_j (ids and centre
    // distance), dumped at the native rows; the importer keeps those with R_i + R_j - d > 0, the native test.
    in += fmt::format(
        "\n# unequal radii: the touching pairs at every row, for contacts and max_overlap (the importer)\n"
        "compute         gbTouchIds all property/local patom1 patom2 cutoff radius\n"
        "compute         gbTouchDist all pair/local dist cutoff radius\n"
        "dump            gbTouch all local 1 {} c_gbTouchIds[1] c_gbTouchIds[2] c_gbTouchDist\n"
        "dump_modify     gbTouch every v_gbNext first yes format float %.17g\n",
        lammps_contacts_name);
  }
  in += fmt::format("thermo_style    custom step ke\nthermo          0\nrun             {}\n", e.steps);
  if (!last_recorded && e.frame_every > 0) {
    // The native run records its last step also off the intervals, with a frame when it has frames (the
    // observables' row is gbObs's).
    in += "\n# the last step's frame, off the frame interval\nundump          gbFrames\n";
    in += fmt::format(
        "dump            gbLastFrame all custom 1 {} {}\n"
        "dump_modify     gbLastFrame sort id format float %.17g append yes\n",
        lammps_frames_name, dump_columns);
    in += "run             0 post no\n";
  }
  core::write_text_atomically(e.input, in);
  core::write_text_atomically(dir / "case.toml", c.resolved_toml());
  nlohmann::json meta = {{"schema", "granbench-lammps/1"},
                         {"code_version", gb::version},
                         {"case", c.name},
                         {"n", e.n},
                         {"radius", radius},
                         {"types", types.types()},
                         {"box_width", c.box.width},
                         {"box_height", c.box.height},
                         {"walls", walls},
                         {"field", field.on},
                         {"dt", dt},
                         {"steps", e.steps},
                         {"observe_every", e.observe_every},
                         {"frame_every", e.frame_every},
                         {"sigma_cm", c.units.sigma_cm},
                         {"sound_speed_cm_s", c.units.sound_speed_cm_s},
                         {"law", c.model.law},
                         {"lammps",
                          {{"k_n", e.law.k_n},
                           {"eta_n0", e.law.eta_n0},
                           {"x_gt", e.law.x_gt},
                           {"mu", e.law.mu},
                           {"v_ref", e.law.v_ref},
                           {"xi_ref", e.law.xi_ref}}}};
  if (unequal) {
    // the importer's radii (trajectory.h5 /parameters/radius) and the mapping's residuals
    meta["radii"] = ic.radius;
    meta["lammps"]["type_radius"] = types.radius;
    meta["lammps"]["types_exact"] = types.exact;
    meta["lammps"]["mass_residual"] = types.mass_residual;
    meta["lammps"]["wall_radius"] = types.wall_radius;
    meta["lammps"]["wall_residual"] = types.wall_residual;
  }
  core::write_text_atomically(dir / lammps_meta_name, meta.dump(2) + "\n");
  core::write_text_atomically(
      dir / "README", fmt::format("Case {} for LAMMPS (granbench {}, docs/lammps.md). In this folder:\n  {}\n"
                                  "  (or: mpirun -np N {})\nthen: granbench import-lammps {}\n",
                                  c.name, gb::version, e.command, e.command, dir.string()));
  return e;
}

// --- the dump reader --------------------------------------------------------------------------------------

DumpReader::DumpReader(std::istream& in, std::string name) : in_(in), name_(std::move(name)) {}

std::string DumpReader::line(const char* expecting) {
  std::string s;
  if (!std::getline(in_, s))
    throw IoError(fmt::format("{}:{}: the file ends; expected {}", name_, line_no_ + 1, expecting));
  ++line_no_;
  return s;
}

std::optional<DumpFrame> DumpReader::next() {
  std::string s;
  do {
    if (!std::getline(in_, s)) return std::nullopt;
    ++line_no_;
  } while (core::trim(s).empty());
  if (core::trim(s) != "ITEM: TIMESTEP")
    throw IoError(fmt::format("{}:{}: '{}': expected 'ITEM: TIMESTEP'", name_, line_no_, s));
  DumpFrame f;
  const auto number = [&](const std::string& text, const char* what) {
    try {
      std::size_t used = 0;
      const long long v = std::stoll(text, &used);
      if (core::trim(std::string_view(text).substr(used)).empty() && v >= 0)
        return static_cast<std::int64_t>(v);
    } catch (const std::exception&) {
    }
    throw IoError(fmt::format("{}:{}: '{}': expected {}", name_, line_no_, text, what));
  };
  f.step = number(line("the step"), "the step (an integer >= 0)");
  if (core::trim(line("ITEM: NUMBER OF ATOMS")) != "ITEM: NUMBER OF ATOMS")
    throw IoError(fmt::format("{}:{}: expected 'ITEM: NUMBER OF ATOMS'", name_, line_no_));
  const auto n = static_cast<std::size_t>(number(line("the number of atoms"), "the number of atoms"));
  const std::string bounds = line("ITEM: BOX BOUNDS");
  if (!bounds.starts_with("ITEM: BOX BOUNDS"))
    throw IoError(fmt::format("{}:{}: '{}': expected 'ITEM: BOX BOUNDS ...'", name_, line_no_, bounds));
  for (int k = 0; k < 3; ++k)
    line("a box bounds line");
  const std::string header = line("ITEM: ATOMS ...");
  if (!header.starts_with("ITEM: ATOMS"))
    throw IoError(fmt::format("{}:{}: '{}': expected 'ITEM: ATOMS id x y ...'", name_, line_no_, header));
  std::vector<std::string> cols;
  {
    std::istringstream h(header.substr(11));
    for (std::string w; h >> w;)
      cols.push_back(w);
  }
  const auto col = [&](std::string_view name, bool required) -> int {
    for (std::size_t k = 0; k < cols.size(); ++k)
      if (cols[k] == name) return static_cast<int>(k);
    if (required) {
      throw IoError(fmt::format("{}:{}: the dump has no column '{}' (expected id x y vx vy omegaz radius)",
                                name_, line_no_, name));
    }
    return -1;
  };
  const int c_id = col("id", true), c_x = col("x", true), c_y = col("y", true), c_vx = col("vx", true),
            c_vy = col("vy", true), c_w = col("omegaz", true), c_r = col("radius", true);
  const int c_mux = col("mux", false), c_muy = col("muy", false);
  std::vector<double>* dest[] = {&f.x, &f.y, &f.vx, &f.vy, &f.omega, &f.radius};
  const int src[] = {c_x, c_y, c_vx, c_vy, c_w, c_r};
  for (auto* d : dest)
    d->resize(n);
  f.angle.assign(n, 0.0);
  std::vector<double> values(cols.size());
  for (std::size_t i = 0; i < n; ++i) {
    const std::string row = line("an atom's row");
    const char* p = row.c_str();
    for (std::size_t k = 0; k < cols.size(); ++k) {
      char* end = nullptr;
      values[k] = std::strtod(p, &end);
      if (end == p || !std::isfinite(values[k])) {
        throw IoError(fmt::format("{}:{}: column '{}' of '{}': expected a finite number", name_, line_no_,
                                  cols[k], row));
      }
      p = end;
    }
    if (values[static_cast<std::size_t>(c_id)] != static_cast<double>(i + 1)) {
      throw IoError(
          fmt::format("{}:{}: atom id {} in row {} of step {}: expected ids 1..{} in order "
                      "(dump_modify sort id)",
                      name_, line_no_, values[static_cast<std::size_t>(c_id)], i + 1, f.step, n));
    }
    for (std::size_t k = 0; k < 6; ++k)
      (*dest[k])[i] = values[static_cast<std::size_t>(src[k])];
    if (c_mux >= 0 && c_muy >= 0)
      f.angle[i] =
          std::atan2(values[static_cast<std::size_t>(c_muy)], values[static_cast<std::size_t>(c_mux)]);
  }
  return f;
}

// --- the importer -----------------------------------------------------------------------------------------

LammpsImport import_lammps(const std::filesystem::path& dir, const std::filesystem::path& out_dir) {
  const auto meta_path = dir / lammps_meta_name;
  if (!std::filesystem::is_regular_file(meta_path)) {
    throw IoError(
        fmt::format("{}: no such file: expected the export folder that `granbench run CASE "
                    "--engine lammps --export DIR` writes",
                    meta_path.string()));
  }
  nlohmann::json meta;
  try {
    meta = nlohmann::json::parse(core::read_text_file(meta_path));
  } catch (const nlohmann::json::exception& e) {
    throw IoError(fmt::format("{}: {} (expected the file `granbench run --engine lammps --export` writes)",
                              meta_path.string(), e.what()));
  }
  if (meta.value("schema", "") == "granbench-lammps-pairs/1") {
    // a [pairs] case's export: pairs.csv, no trajectory
    const auto pr = import_lammps_pairs(dir, out_dir);
    LammpsImport r;
    r.pairs = pr.file;
    r.rows = pr.collisions;
    r.complete = true;
    r.lammps_version = pr.lammps_version;
    return r;
  }
  if (meta.value("schema", "") != "granbench-lammps/1")
    throw IoError(fmt::format("{}: schema: expected \"granbench-lammps/1\"", meta_path.string()));
  std::size_t n = 0;
  double radius = 0.0, dt = 0.0;
  std::int64_t total = 0, observe_every = 1, frame_every = 0;
  bool field = false;
  core::TrajectoryHeader header;
  try {
    n = meta.at("n").get<std::size_t>();
    radius = meta.at("radius").get<double>();
    dt = meta.at("dt").get<double>();
    total = meta.at("steps").get<std::int64_t>();
    observe_every = meta.at("observe_every").get<std::int64_t>();
    frame_every = meta.at("frame_every").get<std::int64_t>();
    header.box_width = meta.at("box_width").get<double>();
    header.box_height = meta.at("box_height").get<double>();
    header.walls = meta.at("walls").get<bool>();
    header.sigma_cm = meta.at("sigma_cm").get<double>();
    header.sound_speed_cm_s = meta.at("sound_speed_cm_s").get<double>();
    header.law = meta.at("law").get<std::string>();
    field = meta.value("field", false);  // exports written before fields were mapped have no key
  } catch (const nlohmann::json::exception& e) {
    throw IoError(fmt::format("{}: {}", meta_path.string(), e.what()));
  }
  if (n == 0 || observe_every < 1 || frame_every < 0 || !(dt > 0.0) || !(radius > 0.0))
    throw IoError(fmt::format("{}: n, dt, radius and the intervals must be positive", meta_path.string()));
  header.n_disks = n;
  header.radius.assign(n, radius);
  const bool unequal = meta.contains("radii");
  if (unequal) {
    try {
      header.radius = meta.at("radii").get<std::vector<double>>();
    } catch (const nlohmann::json::exception& e) {
      throw IoError(fmt::format("{}: radii: {}", meta_path.string(), e.what()));
    }
    if (header.radius.size() != n)
      throw IoError(
          fmt::format("{}: radii: {} values for n = {}", meta_path.string(), header.radius.size(), n));
  }
  // With unequal radii, contacts and max_overlap per row from the touching pairs (step -> (contacts, overlap)).
  const std::map<std::int64_t, std::pair<double, double>> touching =
      unequal ? read_touching(dir / lammps_contacts_name, header.radius)
              : std::map<std::int64_t, std::pair<double, double>>{};
  header.case_toml = core::read_text_file(dir / "case.toml");
  header.code_version = gb::version;
  header.dt = dt;
  header.engine = "lammps";
  {
    // "LAMMPS (29 Sep 2021 - Update 2)": the log's first line
    std::ifstream log(dir / lammps_log_name);
    std::string first;
    if (!log || !std::getline(log, first) || !first.starts_with("LAMMPS (")) {
      throw IoError(fmt::format("{}: no 'LAMMPS (version)' first line: did LAMMPS run in {} with -log {}?",
                                (dir / lammps_log_name).string(), dir.string(), lammps_log_name));
    }
    header.engine_version = std::string(core::trim(first.substr(8, first.find(')') - 8)));
  }
  std::string case_name = meta.value("case", "");
  // E_P only with a field, as a native run's outputs
  const std::size_t n_observables =
      field ? sim::Observables::names.size() : sim::Observables::count_without_field;
  const std::size_t n_columns = lammps_obs_count + (field ? 1 : 0);
  sim::add_observable_columns(header, n_observables);
  const std::string engine_version = header.engine_version;

  // Observations: keep the native run's rows (the print interval may be finer), each step once.
  struct Row {
    std::int64_t step;
    std::array<double, sim::Observables::names.size()> v;
  };
  std::vector<Row> rows;
  {
    const auto obs_path = dir / lammps_observables_name;
    std::ifstream obs(obs_path);
    if (!obs) throw IoError(fmt::format("{}: cannot read the file (LAMMPS's fix print)", obs_path.string()));
    double mass_total = 0.0;
    for (const double r : header.radius)
      mass_total += r * r;
    std::size_t line_no = 0;
    for (std::string s; std::getline(obs, s);) {
      ++line_no;
      const auto t = core::trim(s);
      if (t.empty() || t.front() == '#') continue;
      std::istringstream ls{std::string(t)};
      double v[lammps_obs_count + 1] = {};
      std::size_t got = 0;
      while (got < n_columns && ls >> v[got])
        ++got;
      std::string extra;
      if (got != n_columns || (ls >> extra)) {
        throw IoError(fmt::format("{}:{}: '{}': expected {} numbers ({}{})", obs_path.string(), line_no, t,
                                  n_columns, lammps_obs_columns, field ? lammps_field_column : ""));
      }
      const auto step = static_cast<std::int64_t>(std::llround(v[0]));
      if (!native_row(step, observe_every, frame_every, total)) continue;
      if (!rows.empty() && step <= rows.back().step) continue;
      Row r;
      r.step = step;
      const double px = v[3], py = v[4];
      // L about the centre of mass: L_origin - R_cm x P, R_cm = sum(m x)/M
      const double l_cm = v[5] - (v[6] * py - v[7] * px) / mass_total;
      // contact/atom counts each touching pair at both disks; pair/local's smallest centre distance (1e20
      // when no pair is within 2R) gives the largest overlap 2R - d, and no contact at all
      // when 2R - d is not positive. contact/atom tests r^2 < (2R)^2, the native R_i + R_j - sqrt(r^2) > 0: a
      // pair touching to round-off (clusters generated with gap = 0) counts there only, so without a positive
      // overlap there is no contact, as natively.
      const double overlap = 2.0 * radius - v[9];
      r.v = {v[1], v[2], px, py, l_cm, overlap > 0.0 ? 0.5 * v[8] : 0.0, std::max(0.0, overlap), v[10]};
      if (unequal) {
        const auto it = touching.find(step);
        if (it == touching.end()) {
          throw IoError(fmt::format("{}: no entry for step {} (the observations' step {})",
                                    (dir / lammps_contacts_name).string(), step, step));
        }
        r.v[5] = it->second.first;
        r.v[6] = it->second.second;
      }
      rows.push_back(r);
    }
  }
  LammpsImport result;
  result.lammps_version = engine_version;
  std::filesystem::create_directories(out_dir);
  result.trajectory = out_dir / "trajectory.h5";
  result.observables = out_dir / "observables.csv";
  core::TrajectoryWriter writer(result.trajectory, std::move(header));
  core::AtomicFile csv_file(result.observables);
  std::ofstream csv(csv_file.temp_path());
  sim::write_observables_csv_header(
      csv, fmt::format(" (engine lammps, LAMMPS {})", engine_version), case_name,
      meta.at("sigma_cm").get<double>() / meta.at("sound_speed_cm_s").get<double>(), n_observables);
  for (const auto& r : rows) {
    const double time = static_cast<double>(r.step) * dt;
    const std::span<const double> values(r.v.data(), n_observables);
    writer.write_observables(r.step, time, values);
    sim::write_observables_csv_row(csv, r.step, time, values);
  }
  result.rows = rows.size();

  if (frame_every > 0) {
    const auto frames_path = dir / lammps_frames_name;
    std::ifstream in(frames_path);
    if (!in) throw IoError(fmt::format("{}: cannot read the file (LAMMPS's dump)", frames_path.string()));
    DumpReader reader(in, frames_path.string());
    std::vector<double> angle;  // unwrapped, as the native angle
    std::optional<DumpFrame> prev;
    while (auto f = reader.next()) {
      if (f->size() != n) {
        throw IoError(fmt::format("{}: step {} has {} atoms, the export {}", frames_path.string(), f->step,
                                  f->size(), n));
      }
      if (prev && f->step <= prev->step) continue;
      if (!prev) {
        angle = f->angle;
      } else {
        // The dipole gives the angle modulo 2 pi; the turn between frames is the one nearest to the mean omega
        // times the frames' interval.
        const double h = static_cast<double>(f->step - prev->step) * dt;
        for (std::size_t i = 0; i < n; ++i) {
          const double expected = 0.5 * (prev->omega[i] + f->omega[i]) * h;
          angle[i] += expected + remainder_2pi(f->angle[i] - prev->angle[i] - expected);
        }
      }
      writer.write_frame(f->step, static_cast<double>(f->step) * dt,
                         {f->x, f->y, f->vx, f->vy, angle, f->omega});
      ++result.frames;
      prev = std::move(f);
    }
  }
  result.complete = !rows.empty() && rows.back().step == total;
  writer.finish(result.complete);
  csv.close();
  if (!csv) throw IoError(fmt::format("{}: write failed", csv_file.temp_path().string()));
  csv_file.commit();
  return result;
}

// --- running LAMMPS ---------------------------------------------------------------------------------------

std::optional<std::filesystem::path> find_program(const std::string& name, const std::string& path) {
  std::size_t pos = 0;
  while (pos <= path.size()) {
    const std::size_t end = std::min(path.find(':', pos), path.size());
    const std::string d = path.substr(pos, end - pos);
    if (!d.empty()) {
      const std::filesystem::path p = std::filesystem::path(d) / name;
      if (::access(p.c_str(), X_OK) == 0 && !std::filesystem::is_directory(p)) return p;
    }
    pos = end + 1;
  }
  return std::nullopt;
}

// Runs argv in `dir` with stdout and stderr to `log`; returns the exit status (128 + signal when killed).
// With `stop` set while it runs (SIGINT to a pipeline or suite), the child gets SIGINT (LAMMPS, or mpirun,
// which passes it to its ranks) and the status is 130.
int run_program(const std::vector<std::string>& argv, const std::filesystem::path& dir,
                const std::filesystem::path& log, const std::atomic<bool>* stop) {
  std::vector<char*> args;
  std::vector<std::string> copy = argv;
  for (auto& a : copy)
    args.push_back(a.data());
  args.push_back(nullptr);
  // The environment, prepared before fork (the child only calls async-signal-safe functions): OpenMPI
  // refuses to start as root without the two OMPI_ variables; they are harmless otherwise.
  std::vector<std::string> env;
  for (char** e = environ; *e != nullptr; ++e)
    env.emplace_back(*e);
  for (const char* add :
       {"OMPI_ALLOW_RUN_AS_ROOT=1", "OMPI_ALLOW_RUN_AS_ROOT_CONFIRM=1", "OMP_NUM_THREADS=1"}) {
    const std::string_view key = std::string_view(add).substr(0, std::string_view(add).find('=') + 1);
    bool set = false;
    for (const auto& e : env)
      set |= e.starts_with(key);
    if (!set) env.emplace_back(add);
  }
  std::vector<char*> envp;
  for (auto& e : env)
    envp.push_back(e.data());
  envp.push_back(nullptr);
  const pid_t pid = ::fork();
  if (pid < 0) throw IoError(fmt::format("cannot start {}: fork failed", argv[0]));
  if (pid == 0) {
    const int fd = ::open(log.c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0644);
    const int null = ::open("/dev/null", O_RDONLY);
    if (fd < 0 || null < 0 || ::chdir(dir.c_str()) != 0) ::_exit(127);
    ::dup2(null, 0);
    ::dup2(fd, 1);
    ::dup2(fd, 2);
    ::execve(args[0], args.data(), envp.data());
    ::_exit(127);
  }
  int status = 0;
  bool stopped = false;
  for (;;) {
    const pid_t done = ::waitpid(pid, &status, stop != nullptr ? WNOHANG : 0);
    if (done == pid) break;
    if (done < 0 && errno != EINTR) throw IoError(fmt::format("{}: waitpid failed", argv[0]));
    if (stop != nullptr && done == 0) {
      if (stop->load() && !stopped) {
        ::kill(pid, SIGINT);
        stopped = true;
      }
      std::this_thread::sleep_for(std::chrono::milliseconds(50));
    }
  }
  if (stopped) return 130;
  if (WIFEXITED(status)) return WEXITSTATUS(status);
  return 128 + WTERMSIG(status);
}

std::string lammps_error_lines(const std::filesystem::path& log) {
  std::ifstream in(log);
  std::string out, s;
  while (std::getline(in, s))
    if (s.starts_with("ERROR")) out += (out.empty() ? "" : " | ") + s;
  return out;
}

std::vector<std::string> lammps_argv(int np) {
  if (np < 1) throw InputError(fmt::format("--np {}: expected at least 1 MPI rank", np));
  const char* path_env = std::getenv("PATH");
  const std::string path = path_env != nullptr ? path_env : "";
  auto lmp = find_program("lmp", path);
  if (!lmp && np == 1) lmp = find_program("lmp_serial", path);
  if (!lmp) {
    throw InputError(fmt::format(
        "--engine lammps: no `lmp` on PATH: install LAMMPS (Debian: `apt-get install lammps`, which gives "
        "/usr/bin/lmp), or use --engine lammps --export DIR and run LAMMPS elsewhere"));
  }
  std::vector<std::string> argv;
  if (np > 1) {
    const auto mpirun = find_program("mpirun", path);
    if (!mpirun) {
      throw InputError(fmt::format(
          "--np {}: no `mpirun` on PATH: install OpenMPI (Debian: `apt-get install openmpi-bin`)", np));
    }
    argv = {mpirun->string(), "-np", std::to_string(np)};
  }
  for (const auto& a : {lmp->string(), std::string("-in"), std::string(lammps_input_name),
                        std::string("-log"), std::string(lammps_log_name)})
    argv.push_back(a);
  return argv;
}

LammpsRun run_lammps(const core::Case& c, const std::filesystem::path& out_dir, int np,
                     const std::atomic<bool>* stop) {
  LammpsRun r;
  const std::vector<std::string> argv = lammps_argv(np);
  r.lmp = argv[np > 1 ? 3 : 0];
  const auto dir = out_dir / "lammps";
  for (const auto name : {lammps_frames_name, lammps_observables_name, lammps_log_name, lammps_contacts_name})
    std::filesystem::remove(dir / name);
  r.exported = export_lammps(c, dir);
  const auto seconds = run_exported(argv, dir, stop);
  if (!seconds) {
    r.interrupted = true;  // nothing imported: a cut-short run is no engine's result
    return r;
  }
  r.seconds = *seconds;
  r.imported = import_lammps(dir, out_dir);
  return r;
}

std::optional<double> run_exported(const std::vector<std::string>& argv, const std::filesystem::path& dir,
                                   const std::atomic<bool>* stop) {
  const auto t0 = std::chrono::steady_clock::now();
  const auto screen = dir / lammps_screen_name;
  const int status = run_program(argv, dir, screen, stop);
  const double seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  if (status == 130 && stop != nullptr && stop->load()) return std::nullopt;
  if (status != 0) {
    const std::string errors = lammps_error_lines(screen);
    throw std::runtime_error(fmt::format("{} exited with status {}{}{} (see {} and {})", argv[0], status,
                                         errors.empty() ? "" : ": ", errors, screen.string(),
                                         (dir / lammps_log_name).string()));
  }
  return seconds;
}

}  // namespace gb::engine
