// SPDX-License-Identifier: MIT
#include "pipeline/experiment.hpp"

#include <fmt/format.h>
#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <limits>
#include <nlohmann/json.hpp>
#include <numbers>
#include <random>

#include "compare/run_data.hpp"
#include "compare/scorecard.hpp"
#include "core/atomic_file.hpp"
#include "core/error.hpp"
#include "core/trajectory.hpp"
#include "core/version.hpp"
#include "engine/lammps.hpp"
#include "pipeline/film.hpp"
#include "pipeline/process.hpp"
#include "piv/detect.hpp"
#include "piv/frames.hpp"
#include "piv/piv_run.hpp"
#include "sim/relax.hpp"
#include "sim/run.hpp"

namespace gb::pipeline {

namespace fs = std::filesystem;

namespace {

using clock = std::chrono::steady_clock;

// Centres closer than this (in radii) belong to one cluster: touching disks are 2 radii apart, and the
// clusters' gaps before the impact are a fraction of a radius.
constexpr double cluster_link = 2.5;

// Union-find over the disks, linking centres within cluster_link mean radii whose velocities differ by less
// than a quarter of the spread of the velocities (just before the impact the clusters touch nearly, but move
// at +v0 and -v0, while a cluster's own disks move together to a few per cent).
std::vector<int> components(const core::InitialConditions& ic) {
  const std::size_t n = ic.size();
  double vx_lo = 0.0, vx_hi = 0.0, vy_lo = 0.0, vy_hi = 0.0;
  if (n > 0) {
    vx_lo = *std::min_element(ic.vx.begin(), ic.vx.end());
    vx_hi = *std::max_element(ic.vx.begin(), ic.vx.end());
    vy_lo = *std::min_element(ic.vy.begin(), ic.vy.end());
    vy_hi = *std::max_element(ic.vy.begin(), ic.vy.end());
  }
  const double dv = 0.25 * std::hypot(vx_hi - vx_lo, vy_hi - vy_lo);
  std::vector<std::size_t> parent(n);
  for (std::size_t i = 0; i < n; ++i)
    parent[i] = i;
  const auto find = [&parent](std::size_t i) {
    while (parent[i] != i)
      i = parent[i] = parent[parent[i]];
    return i;
  };
  for (std::size_t i = 0; i < n; ++i) {
    for (std::size_t j = i + 1; j < n; ++j) {
      const double link = 0.5 * cluster_link * (ic.radius[i] + ic.radius[j]);
      const double dx = ic.x[i] - ic.x[j], dy = ic.y[i] - ic.y[j];
      const double du = ic.vx[i] - ic.vx[j], dw = ic.vy[i] - ic.vy[j];
      if (dx * dx + dy * dy < link * link && du * du + dw * dw <= dv * dv) parent[find(i)] = find(j);
    }
  }
  std::vector<int> label(n);
  for (std::size_t i = 0; i < n; ++i)
    label[i] = static_cast<int>(find(i));
  return label;
}

// Area of the convex hull of points (Andrew's monotone chain) and its perimeter.
std::pair<double, double> hull_area_perimeter(std::vector<std::pair<double, double>> p) {
  std::sort(p.begin(), p.end());
  p.erase(std::unique(p.begin(), p.end()), p.end());
  if (p.size() < 3) return {0.0, 0.0};
  const auto cross = [](const auto& o, const auto& a, const auto& b) {
    return (a.first - o.first) * (b.second - o.second) - (a.second - o.second) * (b.first - o.first);
  };
  std::vector<std::pair<double, double>> h(2 * p.size());
  std::size_t k = 0;
  for (std::size_t i = 0; i < p.size(); ++i) {
    while (k >= 2 && cross(h[k - 2], h[k - 1], p[i]) <= 0.0)
      --k;
    h[k++] = p[i];
  }
  for (std::size_t i = p.size() - 1, t = k + 1; i-- > 0;) {
    while (k >= t && cross(h[k - 2], h[k - 1], p[i]) <= 0.0)
      --k;
    h[k++] = p[i];
  }
  h.resize(k - 1);
  double area = 0.0, perimeter = 0.0;
  for (std::size_t i = 0; i < h.size(); ++i) {
    const auto& a = h[i];
    const auto& b = h[(i + 1) % h.size()];
    area += a.first * b.second - b.first * a.second;
    perimeter += std::hypot(b.first - a.first, b.second - a.second);
  }
  return {0.5 * std::abs(area), perimeter};
}

// The measured state moved into a side's box: film coordinates minus the plate's origin, plus the plate's
// offset in the side's box (the plate is centred in a box with ramps, and is the box without them).
core::InitialConditions to_box(core::InitialConditions ic, const core::Case& experiment,
                               const core::Case& side) {
  double plate_w = side.box.width, plate_h = side.box.height;
  if (side.field.ramps.enabled) {
    plate_w = side.field.ramps.plate_width;
    plate_h = side.field.ramps.plate_height;
  }
  const double dx = -experiment.experiment.plate_origin_x + 0.5 * (side.box.width - plate_w);
  const double dy = -experiment.experiment.plate_origin_y + 0.5 * (side.box.height - plate_h);
  for (std::size_t i = 0; i < ic.size(); ++i) {
    ic.x[i] += dx;
    ic.y[i] += dy;
  }
  return ic;
}

nlohmann::json relax_json(const sim::RelaxResult& r) {
  const auto state = [](const sim::OverlapReport& o) {
    return nlohmann::json{{"overlapping_pairs", o.pairs},
                          {"largest_overlap_sigma", o.max_overlap},
                          {"hertz_energy", o.elastic_energy},
                          {"hertz_energy_over_kinetic", o.energy_fraction}};
  };
  return nlohmann::json{{"before", state(r.before)},
                        {"after", state(r.after)},
                        {"moved_disks", r.moved},
                        {"rms_displacement_sigma", r.rms_displacement},
                        {"largest_displacement_sigma", r.max_displacement},
                        {"iterations", r.iterations},
                        {"converged", r.converged}};
}

// A model side's initial state: nominal radii (the contact law's stiffness is that of equal disks,
// docs/model.md; the measured radii stay in experiment/initial.csv), the overlaps beyond the case's
// max_overlap relaxed away, written with the relaxation's report.
void write_side_state(core::InitialConditions ic, const core::Case& side, const fs::path& dir, bool nominal) {
  if (nominal) std::fill(ic.radius.begin(), ic.radius.end(), 1.0);
  // Relaxed to just below max_overlap: the relaxation stops within 1e-10 sigma of its target.
  const auto r = sim::relax_overlaps(ic, 0.99 * side.initial.max_overlap, side.box);
  if (!r.converged) {
    throw NumericalError(
        fmt::format("{}: the measured state's overlaps could not be relaxed below {} sigma in {} "
                    "sweeps (largest left: {} sigma)",
                    dir.string(), side.initial.max_overlap, r.iterations, r.after.max_overlap));
  }
  core::write_initial_csv(dir / "initial.csv", ic, side.units, false);
  core::write_text_atomically(dir / "relax.json", relax_json(r).dump(2) + "\n");
}

// The side's case as run: a plain case from the CSV (no [experiment], no targets: they are the
// experiment case's), its impact the measured one.
core::Case side_case(core::Case sc, const fs::path& dir, double impact_tau, bool filmed) {
  sc.experiment = core::ExperimentSpec{};
  sc.targets.clear();
  sc.initial.source = core::InitialSource::csv;
  sc.initial.csv_file = fs::absolute(dir / "initial.csv");
  sc.run.impact_time = impact_tau;
  sc.film.enabled = filmed;
  return sc;
}

struct SideRun {
  core::Case c;
  fs::path dir;
  std::string label;
};

}  // namespace

ImpactEstimate estimate_impact(const core::InitialConditions& ic) {
  ImpactEstimate e;
  const auto label = components(ic);
  std::map<int, std::size_t> size;
  for (int l : label)
    ++size[l];
  std::vector<std::pair<std::size_t, int>> by_size;
  for (const auto& [l, s] : size)
    by_size.emplace_back(s, l);
  std::sort(by_size.rbegin(), by_size.rend());
  e.cluster.assign(ic.size(), -1);
  if (by_size.size() < 2) {
    e.time_to_contact = std::numeric_limits<double>::infinity();
    return e;
  }
  // a: the left one (smaller mean x)
  double mean_x[2] = {0.0, 0.0};
  for (std::size_t i = 0; i < ic.size(); ++i)
    for (int k = 0; k < 2; ++k)
      if (label[i] == by_size[static_cast<std::size_t>(k)].second) mean_x[k] += ic.x[i];
  const bool swap =
      mean_x[0] / static_cast<double>(by_size[0].first) > mean_x[1] / static_cast<double>(by_size[1].first);
  const int la = by_size[swap ? 1 : 0].second, lb = by_size[swap ? 0 : 1].second;
  std::vector<std::size_t> a, b;
  for (std::size_t i = 0; i < ic.size(); ++i) {
    if (label[i] == la) {
      e.cluster[i] = 0;
      a.push_back(i);
    } else if (label[i] == lb) {
      e.cluster[i] = 1;
      b.push_back(i);
    }
  }
  const auto describe = [&ic](const std::vector<std::size_t>& idx, double& vx, double& phi) {
    std::vector<std::pair<double, double>> pts;
    double area = 0.0, r_mean = 0.0;
    vx = 0.0;
    for (std::size_t i : idx) {
      pts.emplace_back(ic.x[i], ic.y[i]);
      vx += ic.vx[i];
      area += std::numbers::pi * ic.radius[i] * ic.radius[i];
      r_mean += ic.radius[i];
    }
    vx /= static_cast<double>(idx.size());
    r_mean /= static_cast<double>(idx.size());
    // The hull of the centres grown by a radius (Minkowski sum with a disk): A + P r + pi r^2.
    const auto [hull, perimeter] = hull_area_perimeter(std::move(pts));
    phi = area / (hull + perimeter * r_mean + std::numbers::pi * r_mean * r_mean);
  };
  e.n_a = a.size();
  e.n_b = b.size();
  describe(a, e.vx_a, e.phi_a);
  describe(b, e.vx_b, e.phi_b);
  // First contact on straight lines: |d + w t| = R for the smallest t >= 0 over the pairs (d the centres'
  // separation, w the relative velocity, R the sum of the radii).
  double t_min = std::numeric_limits<double>::infinity();
  for (std::size_t i : a) {
    for (std::size_t j : b) {
      const double dx = ic.x[j] - ic.x[i], dy = ic.y[j] - ic.y[i];
      const double wx = ic.vx[j] - ic.vx[i], wy = ic.vy[j] - ic.vy[i];
      const double R = ic.radius[i] + ic.radius[j];
      const double c = dx * dx + dy * dy - R * R;
      if (c <= 0.0) {
        t_min = 0.0;
        continue;
      }
      const double bq = dx * wx + dy * wy;  // half the linear coefficient
      const double aq = wx * wx + wy * wy;
      if (bq >= 0.0 || aq <= 0.0) continue;  // moving apart
      const double disc = bq * bq - aq * c;
      if (disc < 0.0) continue;  // they pass each other
      t_min = std::min(t_min, (-bq - std::sqrt(disc)) / aq);
    }
  }
  e.time_to_contact = t_min;
  return e;
}

PipelineResult run_experiment(const core::Case& c, const fs::path& out_dir, const PipelineControl& control) {
  const auto log = [&control](const std::string& line) {
    if (control.log) control.log(line);
  };
  const std::string where = c.file.string();
  const auto& e = c.experiment;
  if (control.side_engine != "native") {
    const std::string unavailable = engine_unavailable(control.side_engine);
    if (!unavailable.empty()) {
      throw InputError(
          fmt::format("{}: the model sides' engine \"{}\": {}", where, control.side_engine, unavailable));
    }
  }
  fs::create_directories(out_dir);
  core::write_text_atomically(out_dir / "case.toml", c.resolved_toml());
  PipelineResult result;
  std::map<std::string, double> stage_s;
  const auto start = clock::now();
  auto t = clock::now();

  // 1. The film: as given, or made from the apparatus case (cached).
  fs::path film = e.film;
  fs::path apparatus_dir;
  if (!e.apparatus.empty()) {
    const auto made = apparatus_film(c, out_dir, control);
    if (made.interrupted) {
      result.interrupted = true;
      return result;
    }
    apparatus_dir = made.dir;
    film = made.dir / "frames.h5";
    log(made.cached ? fmt::format("film: {} (cached)", film.string())
                    : fmt::format("film: made from {} in {:.1f} s -> {}", e.apparatus.string(), made.seconds,
                                  film.string()));
    stage_s["film"] = seconds_since(t);
  }
  if (!fs::exists(film)) {
    throw InputError(
        fmt::format("{}: experiment.film = \"{}\": no such file or folder", where, film.string()));
  }
  auto source = piv::open_frames(film);
  const piv::FrameInfo camera = piv::apply_camera_flags(
      source->info(), e.px_per_cm, e.fps, fmt::format("{}: experiment film {}", where, film.string()));
  const std::size_t n_frames = source->size();

  // 2. The experiment side: impact frame, detection before it, PIV of the film.
  t = clock::now();
  const fs::path exp_dir = out_dir / "experiment";
  fs::create_directories(exp_dir);
  std::size_t contact = 0;
  std::optional<piv::ImpactFrame> found;
  if (e.impact_frame) {
    contact = static_cast<std::size_t>(*e.impact_frame);
  } else {
    piv::ImpactOptions io;
    found = piv::find_impact_frame(*source, io);
    if (!found->contact) {
      throw InputError(fmt::format(
          "{}: experiment: the clusters never touch on the film {} ({} frames; two clusters of {} and {} "
          "disks): give experiment.impact_frame",
          where, film.string(), n_frames, found->cluster_disks[0], found->cluster_disks[1]));
    }
    contact = *found->contact;
  }
  const auto detect_frames = static_cast<std::size_t>(e.detect_frames);
  if (contact < detect_frames || contact >= n_frames) {
    throw InputError(fmt::format(
        "{}: experiment.impact_frame = {}: outside the film's frames usable for an impact ([{}, {}): "
        "detection needs {} frames before it)",
        where, contact, detect_frames, n_frames, detect_frames));
  }
  piv::DetectOptions dopt;
  dopt.frames = detect_frames - 1;
  dopt.frame = contact - 1;
  dopt.px_per_cm = e.px_per_cm;
  dopt.fps = e.fps;
  dopt.sigma_cm = c.units.sigma_cm;
  dopt.sound_speed_cm_s = c.units.sound_speed_cm_s;
  dopt.max_overlap_sigma = c.initial.max_overlap;
  const piv::DetectResult measured = piv::detect_initial_conditions(*source, dopt);
  source.reset();
  core::write_initial_csv(exp_dir / "initial.csv", measured.ic, c.units, true);
  piv::write_detect_report(exp_dir / "detect.json", film.string(), measured, found ? &*found : nullptr);
  stage_s["detect"] = seconds_since(t);
  const double tau_s = c.units.tau_s();
  const double frame_tau = 1.0 / (camera.fps.value_or(100.0) * tau_s);
  ImpactEstimate impact = estimate_impact(measured.ic);
  // The impact on the measured state's clock: the straight-line contact, within the frame interval that
  // the film says holds it.
  const double to_contact = std::clamp(impact.time_to_contact, 0.0, frame_tau);
  const double impact_film_tau = measured.time_s / tau_s + to_contact;
  log(fmt::format(
      "detect: {} disks at frame {} (t = {:.3f} s; first contact in frame {}), clusters of {} and "
      "{} disks at {:.1f} and {:.1f} cm/s, phi {:.3f} and {:.3f}; impact {:.2f} ms later",
      measured.ic.size(), measured.frame, measured.time_s, contact, impact.n_a, impact.n_b,
      impact.vx_a * c.units.sound_speed_cm_s, impact.vx_b * c.units.sound_speed_cm_s, impact.phi_a,
      impact.phi_b, to_contact * tau_s * 1e3));
  {
    // The experiment side's case: a plain case of the measured state (so that its folder reads as any run
    // folder: PIV of a film, on the film's clock, with its impact).
    core::Case ec = c;
    ec.experiment = core::ExperimentSpec{};
    ec.targets.clear();
    ec.initial.source = core::InitialSource::csv;
    ec.initial.csv_file = fs::absolute(exp_dir / "initial.csv");
    ec.run.impact_time = impact_film_tau;
    core::write_text_atomically(exp_dir / "case.toml", ec.resolved_toml());
    nlohmann::json m{{"film", film.string()},
                     {"frames", n_frames},
                     {"contact_frame", contact},
                     {"measured_frame", measured.frame},
                     {"measured_time_s", measured.time_s},
                     {"impact_time_s", impact_film_tau * tau_s},
                     {"disks", measured.ic.size()},
                     {"clusters", {impact.n_a, impact.n_b}},
                     {"impact_speed_cm_s",
                      {impact.vx_a * c.units.sound_speed_cm_s, impact.vx_b * c.units.sound_speed_cm_s}},
                     {"area_fraction", {impact.phi_a, impact.phi_b}}};
    core::write_text_atomically(exp_dir / "measured.json", m.dump(2) + "\n");
  }
  t = clock::now();
  piv::PivRunOptions po;
  po.px_per_cm = e.px_per_cm;
  po.fps = e.fps;
  const auto ps = piv::run_piv(film, exp_dir / "piv.h5", po);
  stage_s["piv_experiment"] = seconds_since(t);
  log(fmt::format("piv (experiment): {} pairs, window {} px, valid {:.1f} %", ps.pairs, ps.window,
                  100.0 * ps.valid_fraction));

  // 3. The model sides, from the measured state (and the true one), each a plain case from a CSV.
  t = clock::now();
  const double impact_model = to_contact;  // the model's clock starts at the measured frame
  std::vector<SideRun> runs;
  {
    const fs::path d = out_dir / "model";
    fs::create_directories(d);
    core::Case sc = side_case(c, d, impact_model, c.film.enabled);
    write_side_state(to_box(measured.ic, c, sc), sc, d, true);
    runs.push_back({sc, d, "model"});
  }
  for (const auto& name : e.models) {
    const fs::path d = out_dir / name;
    fs::create_directories(d);
    core::CaseOptions so = control.case_options;
    so.variant = c.variant;
    so.fallback_to_full = true;
    so.model_side = name;
    core::Case sc = side_case(core::load_case(c.file, so), d, impact_model, false);
    write_side_state(to_box(measured.ic, c, sc), sc, d, true);
    runs.push_back({sc, d, name});
  }
  if (e.true_state && !apparatus_dir.empty()) {
    // The apparatus's own state at the measured frame's instant (film frames are trajectory frames from
    // the film's start), in the film's coordinates (the apparatus's box).
    const core::TrajectoryReader traj(apparatus_dir / "trajectory.h5");
    const core::Case app = core::load_case(apparatus_dir / "case.toml");
    const double t_app = app.film.start + measured.time_s / tau_s;
    const auto& times = traj.frame_times();
    const auto it = std::lower_bound(times.begin(), times.end(), t_app - 1e-6 * frame_tau);
    if (it == times.end() || std::abs(*it - t_app) > 1e-3 * frame_tau) {
      throw InputError(
          fmt::format("{}: the apparatus trajectory has no frame at t = {} tau (the film's frame {})",
                      (apparatus_dir / "trajectory.h5").string(), t_app, measured.frame));
    }
    const core::Frame f = traj.frame(static_cast<std::size_t>(it - times.begin()));
    core::InitialConditions truth;
    for (std::size_t i = 0; i < f.x.size(); ++i) {
      truth.push_back(static_cast<std::int64_t>(i), f.x[i], f.y[i], f.vx[i], f.vy[i],
                      f.omega.empty() ? 0.0 : f.omega[i], traj.radius()[i]);
    }
    const fs::path d = out_dir / "true_state";
    fs::create_directories(d);
    core::Case sc = side_case(c, d, impact_model, false);
    write_side_state(to_box(truth, c, sc), sc, d, false);
    runs.push_back({sc, d, "true_state"});
  }
  // The ensemble: centres and velocities perturbed by detection's own error estimates (Gaussian, per disk
  // and component; detect.hpp says how they are estimated), each member relaxed like the nominal state.
  for (int k = 1; k <= e.ensemble; ++k) {
    const fs::path d = out_dir / "model" / "ensemble" / fmt::format("{:03d}", k);
    fs::create_directories(d);
    std::mt19937_64 rng(e.ensemble_seed * 1'000'003ULL + static_cast<std::uint64_t>(k));
    std::normal_distribution<double> normal(0.0, 1.0);
    core::InitialConditions p = measured.ic;
    const double sigma = c.units.sigma_cm, cvel = c.units.sound_speed_cm_s;
    for (std::size_t i = 0; i < p.size(); ++i) {
      p.x[i] += normal(rng) * measured.centre_sigma_cm[i] / sigma;
      p.y[i] += normal(rng) * measured.centre_sigma_cm[i] / sigma;
      p.vx[i] += normal(rng) * measured.velocity_sigma_cm_s[i] / cvel;
      p.vy[i] += normal(rng) * measured.velocity_sigma_cm_s[i] / cvel;
    }
    core::Case sc = side_case(c, d, impact_model, false);
    write_side_state(to_box(p, c, sc), sc, d, true);
    runs.push_back({sc, d, fmt::format("model/ensemble/{:03d}", k)});
  }
  for (auto& r : runs)
    core::write_text_atomically(r.dir / "case.toml", r.c.resolved_toml());
  stage_s["prepare"] = seconds_since(t);

  t = clock::now();
  const bool lammps_sides = control.side_engine == "lammps";
  if (!control.executable.empty()) {
    std::vector<Command> commands;
    for (const auto& r : runs) {
      std::vector<std::string> argv = {control.executable.string(),
                                       "run",
                                       (r.dir / "case.toml").string(),
                                       "--out",
                                       r.dir.string(),
                                       "--quiet"};
      if (lammps_sides) argv.insert(argv.end(), {"--engine", "lammps"});
      commands.push_back({argv, r.dir / "log.txt", r.label});
    }
    const int jobs = control.threads > 0 ? control.threads : 1;
    const auto codes = run_commands(commands, jobs, control.stop, log);
    for (std::size_t i = 0; i < codes.size(); ++i) {
      if (codes[i] == 130) result.interrupted = true;
      if (codes[i] != 0 && codes[i] != 130) {
        throw NumericalError(fmt::format("{}: the model run {} failed (exit status {}): {}", where,
                                         runs[i].label, codes[i], log_tail(runs[i].dir / "log.txt")));
      }
    }
  } else {
    for (const auto& r : runs) {
      if (lammps_sides) {
        const auto lr = engine::run_lammps(r.c, r.dir, 1, control.stop);
        if (lr.interrupted) result.interrupted = true;
        if (!lr.interrupted && !lr.imported.complete) {
          throw NumericalError(
              fmt::format("{}: the model run {} in LAMMPS stopped before its last step (see {})", where,
                          r.label, (r.dir / "lammps").string()));
        }
      } else {
        sim::RunControl rc;
        rc.stop = control.stop;
        const auto rr = sim::run_case(r.c, r.dir, rc);
        if (rr.interrupted) result.interrupted = true;
      }
      if (result.interrupted) break;
    }
  }
  stage_s["run"] = seconds_since(t);
  log(fmt::format("run: {} model runs ({} sides, {} ensemble members{}) in {:.1f} s", runs.size(),
                  runs.size() - static_cast<std::size_t>(e.ensemble), e.ensemble,
                  lammps_sides ? ", LAMMPS" : "", stage_s["run"]));
  if (!result.interrupted && c.film.enabled) {
    const auto fs_ = film_and_piv(runs.front().c, runs.front().dir);
    stage_s["render_model"] = fs_.render_s;
    stage_s["piv_model"] = fs_.piv_s;
    log(fmt::format("model film: {} frames, PIV {} pairs", fs_.frames, fs_.pairs));
  }

  t = clock::now();
  result.score = score_stage(c, out_dir, result.interrupted);
  stage_s["score"] = seconds_since(t);
  result.score.case_file = c.file.string();
  result.score.threads = control.threads > 0 ? control.threads : 1;
  result.score.stage_s = stage_s;
  result.score.wall_time_s = seconds_since(start);
  return result;
}

}  // namespace gb::pipeline
