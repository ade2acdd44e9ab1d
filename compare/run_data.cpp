// SPDX-License-Identifier: MIT
// load_run(): a run folder into RunData (the layouts of docs/formats.md and docs/piv.md).
#include "compare/run_data.hpp"

#include <fmt/format.h>
#include <fmt/ranges.h>

#include <algorithm>
#include <array>
#include <charconv>
#include <cmath>
#include <fstream>
#include <string>
#include <string_view>

#include "core/error.hpp"
#include "core/h5.hpp"
#include "core/trajectory.hpp"

namespace gb::compare {

namespace {

namespace fs = std::filesystem;

core::Case read_case(const fs::path& dir, const std::optional<fs::path>& case_file,
                     const core::CaseOptions& options, bool has_trajectory) {
  if (case_file) return core::load_case(*case_file, options);
  if (fs::exists(dir / "case.toml")) return core::load_case(dir / "case.toml", options);
  if (!has_trajectory) {
    throw InputError(
        fmt::format("{}: no case to score pairs.csv against: give the case file, or put it in "
                    "the folder as case.toml",
                    dir.string()));
  }
  const auto file = dir / "trajectory.h5";
  const core::TrajectoryReader reader(file);
  if (reader.case_toml().empty()) {
    throw InputError(
        fmt::format("{}: no /parameters/case_toml (the case as run): give the case file", file.string()));
  }
  // The echoed case is already resolved: its variant applied, only that variant's targets. The overrides
  // still apply; a different variant cannot be made from it.
  core::CaseOptions echo_options;
  echo_options.set = options.set;
  core::Case c = core::parse_case(reader.case_toml(), file, echo_options);
  if (options.variant != "full" && options.variant != c.variant && !options.fallback_to_full) {
    throw InputError(
        fmt::format("{}: the run is of variant \"{}\", not \"{}\": give the case file to choose "
                    "another variant",
                    file.string(), c.variant, options.variant));
  }
  return c;
}

// Observables that every metric may read (sim::Observables::names, docs/formats.md).
constexpr std::array<std::string_view, 6> observable_names = {
    "E_T", "E_R", "momentum_x", "momentum_y", "angular_momentum", "contacts"};

SimData read_simulation(const fs::path& file, const core::Case& c) {
  const core::TrajectoryReader r(file);
  if (!r.complete()) {
    throw InputError(
        fmt::format("{}: the run was interrupted (/parameters@complete = 0): its observables stop "
                    "early; run it again to the end (`granbench run`)",
                    file.string()));
  }
  SimData s;
  std::vector<double>* columns[] = {
      &s.obs.E_T, &s.obs.E_R, &s.obs.momentum_x, &s.obs.momentum_y, &s.obs.angular_momentum, &s.obs.contacts};
  const auto present = r.observable_names();
  for (std::size_t k = 0; k < observable_names.size(); ++k) {
    const std::string name(observable_names[k]);
    if (std::find(present.begin(), present.end(), name) == present.end()) {
      throw InputError(fmt::format("{}: no observable /observables/{}", file.string(), name));
    }
    auto series = r.observable(name);
    if (k == 0) {
      s.obs.t = std::move(series.time);
    } else if (series.value.size() != s.obs.t.size()) {
      throw InputError(fmt::format("{}: /observables/{} has {} rows, /observables/E_T {}", file.string(),
                                   name, series.value.size(), s.obs.t.size()));
    }
    *columns[k] = std::move(series.value);
  }
  s.frames.reserve(r.n_frames());
  for (std::size_t k = 0; k < r.n_frames(); ++k) {
    auto f = r.frame(k);
    s.frames.push_back(SimFrame{f.time, std::move(f.x), std::move(f.y), std::move(f.vx), std::move(f.vy),
                                std::move(f.omega)});
  }
  s.radius = r.radius();
  s.box_width = r.box_width();
  s.box_height = r.box_height();
  // trajectory.h5 records no wall type (/particles/all/box@boundary is "none" either way): the case's.
  s.walls = c.box.walls == core::Walls::specular;
  s.dt = r.dt();
  return s;
}

constexpr std::array<std::string_view, 12> pairs_columns = {
    "kind",      "speed",     "impact",   "energy_ratio", "eps_n",    "eps_t",
    "px_before", "py_before", "px_after", "py_after",     "L_before", "L_after"};

std::vector<std::string_view> split(std::string_view line) {
  std::vector<std::string_view> cells;
  std::size_t start = 0;
  while (true) {
    const auto comma = line.find(',', start);
    cells.push_back(
        line.substr(start, comma == std::string_view::npos ? std::string_view::npos : comma - start));
    if (comma == std::string_view::npos) break;
    start = comma + 1;
  }
  for (auto& c : cells) {
    while (!c.empty() && (c.front() == ' ' || c.front() == '\t'))
      c.remove_prefix(1);
    while (!c.empty() && (c.back() == ' ' || c.back() == '\t' || c.back() == '\r'))
      c.remove_suffix(1);
  }
  return cells;
}

}  // namespace

std::vector<PairRecord> read_pairs(const fs::path& file) {
  std::ifstream in(file, std::ios::binary);
  if (!in) throw IoError(fmt::format("{}: cannot open", file.string()));
  std::vector<PairRecord> out;
  std::string line;
  int line_no = 0;
  bool header = false;
  while (std::getline(in, line)) {
    ++line_no;
    if (!line.empty() && line.back() == '\r') line.pop_back();
    if (line.empty() || line.front() == '#') continue;
    const auto cells = split(line);
    if (!header) {
      if (!std::equal(cells.begin(), cells.end(), pairs_columns.begin(), pairs_columns.end())) {
        throw InputError(fmt::format("{}:{}: expected the header {}", file.string(), line_no,
                                     fmt::join(pairs_columns, ",")));
      }
      header = true;
      continue;
    }
    if (cells.size() != pairs_columns.size()) {
      throw InputError(fmt::format("{}:{}: {} columns, expected {} ({})", file.string(), line_no,
                                   cells.size(), pairs_columns.size(), fmt::join(pairs_columns, ",")));
    }
    PairRecord r;
    if (cells[0] == "head_on") {
      r.head_on = true;
    } else if (cells[0] != "random") {
      throw InputError(
          fmt::format("{}:{}: kind = '{}': expected random or head_on", file.string(), line_no, cells[0]));
    }
    double values[12] = {};
    for (std::size_t k = 1; k < cells.size(); ++k) {
      const auto cell = cells[k];
      const auto [end, ec] = std::from_chars(cell.data(), cell.data() + cell.size(), values[k]);
      // eps_t is nan for a head-on collision (no tangential velocity); every other column is a number.
      const bool ok = ec == std::errc() && end == cell.data() + cell.size() && !cell.empty() &&
                      (std::isfinite(values[k]) || (pairs_columns[k] == "eps_t" && std::isnan(values[k])));
      if (!ok) {
        throw InputError(fmt::format("{}:{}: column '{}' = '{}': expected a finite number", file.string(),
                                     line_no, pairs_columns[k], cell));
      }
    }
    r.speed = values[1];
    r.impact = values[2];
    r.energy_ratio = values[3];
    r.eps_n = values[4];
    r.px_before = values[6];
    r.py_before = values[7];
    r.px_after = values[8];
    r.py_after = values[9];
    r.L_before = values[10];
    r.L_after = values[11];
    out.push_back(r);
  }
  if (!header) {
    throw InputError(
        fmt::format("{}:{}: no header; expected {}", file.string(), line_no, fmt::join(pairs_columns, ",")));
  }
  if (out.empty())
    throw InputError(fmt::format("{}:{}: no collisions after the header", file.string(), line_no));
  return out;
}

PivData read_piv(const std::filesystem::path& file, double single_pair_interval_s) {
  core::h5::quiet_errors();
  const auto h = core::h5::open_file(file);
  const hid_t root = h.get();
  for (const char* name : {"series/time", "fields/u", "fields/v", "fields/mass"}) {
    if (!core::h5::exists(root, name)) throw InputError(fmt::format("{}: no /{}", file.string(), name));
  }
  PivData p;
  p.t = core::h5::read_doubles(root, "series/time").data;
  if (core::h5::exists(root, "series/energy")) {
    p.energy = core::h5::read_doubles(root, "series/energy").data;
    if (p.energy.size() != p.t.size()) {
      throw InputError(fmt::format("{}: /series/energy has {} pairs, /series/time {}", file.string(),
                                   p.energy.size(), p.t.size()));
    }
  }
  const auto dims = core::h5::dataset_dims(root, "fields/u");
  for (const char* name : {"fields/v", "fields/mass"}) {
    if (core::h5::dataset_dims(root, name) != dims) {
      throw InputError(fmt::format("{}: /{} and /fields/u differ in shape", file.string(), name));
    }
  }
  if (dims.size() != 3 || dims[0] != p.t.size()) {
    throw InputError(
        fmt::format("{}: /fields/u must be [pair][row][col] with {} pairs", file.string(), p.t.size()));
  }
  std::vector<double> gx, gy;  // the windows' centres, when the file has its grid
  if (core::h5::exists(root, "grid/x") && core::h5::exists(root, "grid/y")) {
    gx = core::h5::read_doubles(root, "grid/x").data;
    gy = core::h5::read_doubles(root, "grid/y").data;
    if (gy.size() != dims[1] || gx.size() != dims[2]) {
      throw InputError(fmt::format("{}: /fields/u is not [pair][row][col] of /series/time, /grid/y, /grid/x",
                                   file.string()));
    }
    p.grid_step = gx.size() > 1 ? std::abs(gx[1] - gx[0]) : (gy.size() > 1 ? std::abs(gy[1] - gy[0]) : 0.0);
  }
  // The frame interval: the spacing of the pairs' midpoints (the median, robust to one dropped frame), or
  // with a single pair the one given.
  if (p.t.size() >= 2) {
    std::vector<double> d(p.t.size() - 1);
    for (std::size_t k = 0; k + 1 < p.t.size(); ++k)
      d[k] = p.t[k + 1] - p.t[k];
    std::nth_element(d.begin(), d.begin() + static_cast<std::ptrdiff_t>(d.size() / 2), d.end());
    p.frame_interval = d[d.size() / 2];
  } else {
    p.frame_interval = single_pair_interval_s;
  }
  // Valid vectors only: flag 0 when /fields/flag is there (outliers keep a vector in /fields but are flagged,
  // docs/piv.md; the PIV's own P(v) uses the same selection), with mass and finite u, v.
  const bool has_flag =
      core::h5::exists(root, "fields/flag") && core::h5::dataset_dims(root, "fields/flag") == dims;
  const auto cols = static_cast<std::size_t>(dims[2]);
  p.fields.reserve(p.t.size());
  for (hsize_t k = 0; k < dims[0]; ++k) {
    const auto u = core::h5::read_row(root, "fields/u", k);
    const auto v = core::h5::read_row(root, "fields/v", k);
    const auto m = core::h5::read_row(root, "fields/mass", k);
    const auto flag = has_flag ? core::h5::read_row(root, "fields/flag", k) : std::vector<double>();
    PivField f;
    f.t = p.t[k];
    for (std::size_t i = 0; i < u.size(); ++i) {
      if (!(m[i] > 0.0) || !std::isfinite(u[i]) || !std::isfinite(v[i])) continue;
      if (has_flag && flag[i] != 0.0) continue;
      f.u.push_back(u[i]);
      f.v.push_back(v[i]);
      f.mass.push_back(m[i]);
      if (gx.empty()) continue;
      f.col.push_back(i % cols);
      f.row.push_back(i / cols);
      f.x.push_back(gx[i % cols]);
      f.y.push_back(gy[i / cols]);
    }
    p.fields.push_back(std::move(f));
  }
  return p;
}

namespace {

// The files of one run folder, read against its case.
RunData load_folder(const fs::path& dir, core::Case resolved) {
  RunData run;
  run.dir = dir;
  run.resolved = std::move(resolved);
  const bool has_trajectory = fs::exists(dir / "trajectory.h5");
  const bool has_pairs = fs::exists(dir / "pairs.csv");
  if (has_trajectory) run.sim = read_simulation(dir / "trajectory.h5", run.resolved);
  if (fs::exists(dir / "piv.h5")) {
    run.piv = read_piv(dir / "piv.h5", run.resolved.run.frame_interval * run.resolved.units.tau_s());
    if (run.piv->energy.empty())
      throw InputError(fmt::format("{}: no /series/energy", (dir / "piv.h5").string()));
  }
  if (has_pairs) run.pairs = read_pairs(dir / "pairs.csv");
  if (run.resolved.is_pairs() && !has_pairs) {
    throw InputError(
        fmt::format("{}: the case is a [pairs] case and the folder has no pairs.csv (run `granbench "
                    "run` first)",
                    dir.string()));
  }
  return run;
}

// A side of an experiment's run folder: DIR/<side> with its case.toml as run.
RunData load_side(const fs::path& dir, const std::string& side) {
  const fs::path sd = dir / side;
  if (!fs::exists(sd / "case.toml")) {
    throw InputError(
        fmt::format("{}: the experiment's side \"{}\" is missing (no {}): run `granbench "
                    "pipeline` on the case first",
                    dir.string(), side, (sd / "case.toml").string()));
  }
  RunData r = load_folder(sd, core::load_case(sd / "case.toml"));
  r.side = side;
  if (!r.sim && !r.piv) {
    throw InputError(
        fmt::format("{}: the side \"{}\" has neither trajectory.h5 nor piv.h5", sd.string(), side));
  }
  if (fs::is_directory(sd / "ensemble")) {
    std::vector<fs::path> members;
    for (const auto& e : fs::directory_iterator(sd / "ensemble"))
      if (e.is_directory() && fs::exists(e.path() / "trajectory.h5")) members.push_back(e.path());
    std::sort(members.begin(), members.end());
    for (const auto& m : members) {
      RunData member = load_folder(m, core::load_case(m / "case.toml"));
      member.side = side;
      r.ensemble.push_back(std::move(member));
    }
  }
  return r;
}

}  // namespace

const RunData* RunData::find_side(const std::string& name) const {
  for (const auto& s : sides)
    if (s.side == name) return &s;
  return nullptr;
}

RunData load_run(const fs::path& dir, const std::optional<fs::path>& case_file,
                 const core::CaseOptions& case_options) {
  const bool has_trajectory = fs::exists(dir / "trajectory.h5");
  const bool has_pairs = fs::exists(dir / "pairs.csv");
  const bool has_case = case_file.has_value() || fs::exists(dir / "case.toml");
  if (!has_trajectory && !has_pairs && !has_case) {
    throw InputError(
        fmt::format("{}: not a run folder: no trajectory.h5, pairs.csv or piv.h5 (run `granbench run` first)",
                    dir.string()));
  }
  core::Case resolved = read_case(dir, case_file, case_options, has_trajectory);
  if (resolved.is_experiment()) {
    RunData run;
    run.dir = dir;
    for (const auto& side : resolved.sides()) {
      run.sides.push_back(load_side(dir, side));
      if (side == "experiment") {
        run.sides.back().film_plate = {resolved.experiment.plate_origin_x,
                                       resolved.experiment.plate_origin_y};
      }
    }
    run.resolved = std::move(resolved);
    return run;
  }
  if (!has_trajectory && !has_pairs && !fs::exists(dir / "piv.h5")) {
    throw InputError(
        fmt::format("{}: not a run folder: no trajectory.h5, pairs.csv or piv.h5 (run `granbench run` first)",
                    dir.string()));
  }
  return load_folder(dir, std::move(resolved));
}

}  // namespace gb::compare
