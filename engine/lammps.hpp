// SPDX-License-Identifier: MIT
// LAMMPS as a second engine for a case (docs/lammps.md): the case written as a LAMMPS input and data file
// (the paper's law as `pair_style granular`, the mapping of docs/performance.md), LAMMPS run on it, and what
// LAMMPS wrote converted back into the trajectory.h5 and observables.csv of a native run (docs/formats.md),
// with /parameters@engine = "lammps" and LAMMPS's version, so that score, render, piv and report read it as
// they read a native run.
//
// An export folder holds:
//   in.granbench          the LAMMPS input (units lj = the reduced units sigma, m, tau)
//   data.granbench        the initial state (atom_style hybrid sphere dipole: the dipole carries the angle)
//   case.toml             the resolved case (the echo in trajectory.h5)
//   granbench-lammps.json what the importer needs: dt, steps, intervals, radius, box, units, mapping
//   README                the command that runs it
// LAMMPS writes frames.lammpstrj (dump custom), observables.lammps (fix print), log.lammps into it.
#pragma once

#include <atomic>
#include <cstdint>
#include <filesystem>
#include <istream>
#include <optional>
#include <string>
#include <vector>

#include "core/case.hpp"

namespace gb::engine {

inline constexpr std::string_view lammps_input_name = "in.granbench";
inline constexpr std::string_view lammps_data_name = "data.granbench";
inline constexpr std::string_view lammps_meta_name = "granbench-lammps.json";
inline constexpr std::string_view lammps_frames_name = "frames.lammpstrj";
inline constexpr std::string_view lammps_observables_name = "observables.lammps";
inline constexpr std::string_view lammps_log_name = "log.lammps";
inline constexpr std::string_view lammps_screen_name = "screen.lammps";
// With unequal radii: the touching pairs (ids and centre distance) at every observation (dump local).
inline constexpr std::string_view lammps_contacts_name = "contacts.lammpstrj";

// The paper's law (sim/contact/laws/hertz_viscoelastic.hpp) in LAMMPS's `pair_style granular` terms, for
// disks of one radius R (mass R^2, reduced units), m_eff = R^2/2, R_eff = R/2:
//   hertz k_n:           F_e = k_n sqrt(R_eff) xi^{3/2} = k sqrt(2 R_eff) xi^{3/2}  ->  k_n = sqrt(2) k = 1/4
//   viscoelastic eta_n0: F_v = eta_n0 m_eff sqrt(R_eff xi) dxi/dt = (3/2) k sqrt(2 R_eff) A sqrt(xi) dxi/dt
//                        -> eta_n0 = (3/2) k_n A / m_eff
//   linear_nohistory x_gt, mu: F_t = -min(mu F_n, x_gt eta_n0 m_eff sqrt(R_eff xi) |v_t|) against the paper's
//                        min(mu F_n, beta |v_t|): x_gt makes the two dampings equal on time average over an
//                        elastic head-on contact at v_ref (twice the fastest initial speed, as auto dt):
//                        <sqrt(xi)> = c sqrt(xi_max), c = Gamma(3/5) Gamma(9/10) / (Gamma(11/10) Gamma(2/5))
//                        -> x_gt = beta / (eta_n0 m_eff sqrt(R_eff) c sqrt(xi_max(v_ref)))
struct LammpsLaw {
  double k_n = 0.0;
  double eta_n0 = 0.0;
  double x_gt = 0.0;
  double mu = 0.0;
  double v_ref = 0.0;         // sigma/tau; 0 when every disk is at rest (then xi_ref = 1e-3, the bench's)
  double xi_ref = 0.0;        // sigma: the overlap at which LAMMPS's tangential damping equals beta
  double sqrt_xi_mean = 0.0;  // <sqrt(xi)> over the reference contact
};
LammpsLaw lammps_law(double A, double beta, double mu, double radius, double v_ref);
// The same for one pair of types of unequal radii: m_eff = m_i m_j/(m_i + m_j) (masses R^2), R_eff = R_i R_j/(R_i
// + R_j). The elastic k_n = sqrt(2) k holds for every pair (LAMMPS's hertz and the native law both scale with
// sqrt(R_eff)); the damping needs eta_n0 = 1.5 k_n A / m_eff per pair (LAMMPS multiplies it by the pair's m_eff,
// the native damping has no mass), and x_gt the pair's own reference contact.
LammpsLaw lammps_pair_law(double A, double beta, double mu, double m_eff, double r_eff, double v_ref);

// Disks of unequal radii as LAMMPS atom types (docs/lammps.md, "Unequal radii"): one type per distinct radius
// while there are at most max_types of them (the mapping is then exact), otherwise max_types bins of equal
// width in radius, each type's radius the midpoint of its members' range (its mass that radius squared).
// Specular walls are a wall/reflect per group of types, its planes at the group's radius (one group per type
// up to max_wall_groups types, contiguous runs of types beyond): the cost of the walls grows with the number
// of groups.
inline constexpr std::size_t lammps_max_types = 256;
inline constexpr std::size_t lammps_max_wall_groups = 8;
struct RadiusTypes {
  std::vector<int> type_of;         // per disk, 1..types()
  std::vector<double> radius;       // per type (index type - 1), sigma
  std::vector<int> wall_group_of;   // per type, 1..wall groups
  std::vector<double> wall_radius;  // per wall group, sigma: its plane's distance from the box's edge
  bool exact = true;                // one radius per type
  double mass_residual = 0.0;       // max over disks |R_i^2 - R_type^2| / R_type^2 (0 when exact)
  double wall_residual = 0.0;       // max over disks |R_i - wall radius of its group|, sigma
  std::size_t types() const { return radius.size(); }
  std::size_t wall_groups() const { return wall_radius.size(); }
};
RadiusTypes radius_types(const std::vector<double>& radii, std::size_t max_types = lammps_max_types,
                         std::size_t max_wall_groups = lammps_max_wall_groups);

struct LammpsExport {
  std::filesystem::path dir, input, data;
  std::string command;  // run in `dir`: lmp -in in.granbench -log log.lammps
  std::size_t n = 0;
  double dt = 0.0;
  std::int64_t steps = 0;
  std::int64_t observe_every = 0;
  std::int64_t frame_every = 0;  // 0: no frames
  LammpsLaw law;                 // of type pair 1-1 (the only one with equal radii)
  RadiusTypes types;             // one type when every disk has one radius
};

// Writes the export folder for `c` (created if needed). A [field] becomes `fix addforce` with atom-style
// variables (sim/field.hpp's force; E_P a compute reduce of the potential's per-atom variable). Throws InputError, naming the key,
// for what this mapping cannot express: another law than hertz_viscoelastic (model.law), a [pairs] or an
// experiment case (their sides are plain cases: pipeline/experiment.hpp runs them). Unequal radii become atom
// types (RadiusTypes), with the contacts and the largest overlap from a local dump of the touching pairs
// (lammps_contacts_name) that the importer measures with each disk's radius.
LammpsExport export_lammps(const core::Case& c, const std::filesystem::path& dir);

// What any case needs for LAMMPS, else InputError naming the case file and key: model.law =
// "hertz_viscoelastic", run.integrator = "verlet" (LAMMPS's fix nve/sphere), and a fixed step (run.dt =
// "adaptive" has no LAMMPS equivalent: fix dt/reset bounds a step's displacement, not the contact time).
void check_lammps_run(const core::Case& c);

// One frame of a LAMMPS text dump (dump custom), its atoms sorted by id and ids 1..n (LAMMPS id k+1 is the
// case's disk k, in input order). angle is atan2(muy, mux) in (-pi, pi] when the dump has the dipole (0
// otherwise).
struct DumpFrame {
  std::int64_t step = 0;
  std::vector<double> x, y, vx, vy, omega, radius, angle;
  std::size_t size() const { return x.size(); }
};

// Reads a dump custom text file frame by frame. Needs the columns id x y vx vy omegaz radius (mux muy
// optional); throws IoError naming the file and line for anything else.
class DumpReader {
 public:
  DumpReader(std::istream& in, std::string name);
  // The next frame, or nullopt at the end of the file.
  std::optional<DumpFrame> next();

 private:
  std::string line(const char* expecting);
  std::istream& in_;
  std::string name_;
  std::size_t line_no_ = 0;
};

struct LammpsImport {
  std::filesystem::path trajectory, observables;
  std::size_t frames = 0;
  std::size_t rows = 0;
  bool complete = false;  // LAMMPS reached the case's last step
  std::string lammps_version;
  std::filesystem::path
      pairs;  // a [pairs] case's export: out_dir/pairs.csv (rows = its collisions; no trajectory)
};

// Converts what LAMMPS wrote in the export folder `dir` into out_dir/trajectory.h5 and observables.csv (the
// formats of a native run; /parameters@engine = "lammps", @engine_version LAMMPS's). A run that stopped early
// gives /parameters@complete = 0. Throws IoError naming the file for missing or malformed output. A [pairs]
// case's export (export_lammps_pairs) is imported by import_lammps_pairs: `pairs` is then set.
LammpsImport import_lammps(const std::filesystem::path& dir, const std::filesystem::path& out_dir);

// `name` on the search path `path` (a PATH value), or nullopt.
std::optional<std::filesystem::path> find_program(const std::string& name, const std::string& path);

// The command that runs in.granbench in its folder: `lmp -in in.granbench -log log.lammps`, under
// `mpirun -np np` when np > 1. A missing lmp (or mpirun) is InputError naming the Debian package to install.
std::vector<std::string> lammps_argv(int np);

// Runs argv in `dir` with stdout and stderr to `log`; the exit status (128 + signal when killed). With `stop`
// set while it runs, the child gets SIGINT and the status is 130.
int run_program(const std::vector<std::string>& argv, const std::filesystem::path& dir,
                const std::filesystem::path& log, const std::atomic<bool>* stop);

// LAMMPS's `ERROR` lines in `log`, joined by " | " ("" when none).
std::string lammps_error_lines(const std::filesystem::path& log);

// Runs the exported input in `dir` (argv from lammps_argv; screen output to dir/screen.txt): the wall time, s,
// or nullopt when `stop` interrupted it (nothing is to be imported). Throws std::runtime_error with LAMMPS's
// ERROR lines when it exits with another status.
std::optional<double> run_exported(const std::vector<std::string>& argv, const std::filesystem::path& dir,
                                   const std::atomic<bool>* stop);

struct LammpsRun {
  LammpsExport exported;
  LammpsImport imported;
  double seconds = 0.0;      // wall time of LAMMPS
  std::string lmp;           // the executable that ran
  bool interrupted = false;  // `stop` was set: LAMMPS got SIGINT, nothing was imported
};

// Exports `c` to out_dir/lammps/, runs lmp there (under `mpirun -np np` when np > 1), imports into out_dir.
// A missing lmp (or mpirun) is InputError naming the Debian package to install; LAMMPS failing is a
// std::runtime_error naming its log.
// `stop` (optional, e.g. set by SIGINT): when set while LAMMPS runs, LAMMPS is sent SIGINT and the result is
// `interrupted`.
LammpsRun run_lammps(const core::Case& c, const std::filesystem::path& out_dir, int np,
                     const std::atomic<bool>* stop = nullptr);

// --- [pairs] cases (sim/pairs.hpp) in LAMMPS ----------------------------------------------------------------
//
// Every collision of the case (sim::draw_pairs, then the 3 head-on calibrations: sim::collide_pairs's order)
// set up exactly as sim::collide sets it (two unit disks, the native dt, the start gap 3 v dt), one after the
// other in one LAMMPS input (`clear` between them; each its own timestep and law, x_gt at v_ref = v), each run
// until the disks touch and then until they separate (fix halt on the centre distance, checked every step:
// the native loop's stop). The state at separation (write_dump) is converted into the native pairs.csv.
// The export folder holds in.granbench, data.pair<k> per collision, case.toml, granbench-lammps.json (the
// collisions' draws, steps and initial states); LAMMPS writes pairs.lammpstrj and log.lammps there.
inline constexpr std::string_view lammps_pairs_dump_name = "pairs.lammpstrj";

struct LammpsPairsExport {
  std::filesystem::path dir, input;
  std::string command;
  std::size_t collisions = 0;
};
// Throws InputError naming the case file and key for what the mapping cannot express (check_lammps_run but
// for run.dt = "adaptive", which sim::collide takes as the auto step).
LammpsPairsExport export_lammps_pairs(const core::Case& c, const std::filesystem::path& dir);

struct LammpsPairsImport {
  std::filesystem::path file;  // out_dir/pairs.csv
  std::size_t collisions = 0;
  std::string lammps_version;
};
// What LAMMPS wrote in the export folder `dir` -> out_dir/pairs.csv (sim::run_pairs's format; the comment
// line names the engine). IoError for missing or malformed output; NumericalError naming the collision when
// a pair did not separate within its steps.
LammpsPairsImport import_lammps_pairs(const std::filesystem::path& dir, const std::filesystem::path& out_dir);

struct LammpsPairsRun {
  LammpsPairsExport exported;
  LammpsPairsImport imported;
  double seconds = 0.0;
  bool interrupted = false;
};
// Exports `c` to out_dir/lammps/, runs lmp there (one rank: each collision is two disks), imports into
// out_dir/pairs.csv.
LammpsPairsRun run_lammps_pairs(const core::Case& c, const std::filesystem::path& out_dir,
                                const std::atomic<bool>* stop = nullptr);

}  // namespace gb::engine
