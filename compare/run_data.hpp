// SPDX-License-Identifier: MIT
// What a run wrote, loaded into memory: the inputs of every metric. load_run() reads a run folder
// (case.toml or the case echoed in trajectory.h5, trajectory.h5, piv.h5, pairs.csv: docs/formats.md); tests
// fill the structs in code. compare/ reads files only; it never runs the simulator.
#pragma once

#include <array>
#include <cstdint>
#include <filesystem>
#include <optional>
#include <vector>

#include "core/case.hpp"

namespace gb::compare {

// trajectory.h5 /observables, reduced units (tau, m sigma^2/tau^2, m sigma/tau, m sigma^2/tau), one row per
// observation, sorted by time.
struct SimSeries {
  std::vector<double> t, E_T, E_R, momentum_x, momentum_y, angular_momentum, contacts;
};

// One frame of trajectory.h5, disks in input order, reduced units.
struct SimFrame {
  double t = 0.0;
  std::vector<double> x, y, vx, vy, omega;
};

struct SimData {
  SimSeries obs;
  std::vector<SimFrame> frames;  // may be empty (no frames recorded)
  std::vector<double> radius;    // sigma, per disk
  double box_width = 0.0, box_height = 0.0;
  bool walls = true;
  double dt = 0.0;  // tau
};

// One PIV frame pair of piv.h5: every window with mass and a valid vector. Physical units of the camera.
struct PivField {
  double t = 0.0;                     // s, the midpoint of the pair
  std::vector<double> u, v, mass;     // cm/s (x right, y up), white pixels of the window
  std::vector<double> x, y;           // cm, the window's centre (/grid/x, /grid/y); empty without a grid
  std::vector<std::size_t> col, row;  // the window's column and row in the grid; empty without a grid
};

struct PivData {
  std::vector<double> t;         // s, midpoints of the frame pairs
  std::vector<double> energy;    // E_T, m_disk cm^2/s^2 (piv.h5 /series/energy)
  double frame_interval = 0.0;   // s
  double grid_step = 0.0;        // cm, the spacing of the windows (0 without a grid)
  std::vector<PivField> fields;  // one per pair, same order as t
};

// piv.h5's series and valid windows (mass > 0, finite u and v, flag 0 where flags exist). /series/energy and
// /grid are read when present (`energy`, the fields' x, y empty otherwise); `single_pair_interval_s` is the
// frame interval when the file holds one pair. Throws InputError naming the file and the dataset.
PivData read_piv(const std::filesystem::path& file, double single_pair_interval_s);

// One isolated two-disk collision of a [pairs] case (pairs.csv), reduced units; momenta and angular momentum
// (about the pair's centre of mass, spin included) before and after the contact.
struct PairRecord {
  bool head_on = false;       // b = 0: one of the head-on calibration collisions
  double speed = 0.0;         // relative speed, sigma/tau
  double impact = 0.0;        // b / (2 sigma)
  double energy_ratio = 0.0;  // (E_T + E_R) after / before
  double eps_n = 0.0;
  double px_before = 0.0, py_before = 0.0, px_after = 0.0, py_after = 0.0;
  double L_before = 0.0, L_after = 0.0;
};

struct RunData {
  core::Case resolved;  // the case as run (reduced units, variant applied, its targets)
  std::filesystem::path dir;
  std::optional<SimData> sim;
  std::optional<PivData> piv;
  std::vector<PairRecord> pairs;  // [pairs] cases only
  // An experiment case ([experiment]): one run per side (core::Case::sides(), in that order), each loaded
  // from DIR/<side> with its own case as run; the model side also holds its ensemble (DIR/model/ensemble/<k>,
  // runs from perturbed measured states). Empty for other cases.
  std::string side;
  std::vector<RunData> sides;
  std::vector<RunData> ensemble;
  // The experiment side of an experiment case: the flat plate's lower-left corner in its film (the case's
  // plate_origin, sigma); the plate has the case's box size.
  std::optional<std::array<double, 2>> film_plate;
  // A group of cases (core::Group): one run per member case, in the group's order. Empty for a case.
  std::vector<RunData> members;

  const RunData* find_side(const std::string& name) const;
};

// A [pairs] case's pairs.csv (sim/pairs.hpp's columns); IoError / InputError name the file and line.
std::vector<PairRecord> read_pairs(const std::filesystem::path& file);

// Reads a run folder. An experiment case's folder holds its sides' folders (docs/formats.md). The case is
// `case_file` when given (its variant `variant`), else DIR/case.toml, else the case echoed in
// DIR/trajectory.h5. Throws InputError naming the folder and what is missing (no trajectory.h5 nor pairs.csv:
// "not a run folder").
RunData load_run(const std::filesystem::path& dir, const std::optional<std::filesystem::path>& case_file = {},
                 const core::CaseOptions& case_options = {});

}  // namespace gb::compare
