// SPDX-License-Identifier: MIT
#include "sim/run.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <fstream>
#include <limits>
#include <optional>
#include <span>
#include <unordered_map>
#include <vector>

#include "core/atomic_file.hpp"
#include "core/error.hpp"
#include "core/h5.hpp"
#include "core/trajectory.hpp"
#include "core/version.hpp"
#include "sim/apparatus.hpp"
#include "sim/checkpoint.hpp"
#include "sim/health.hpp"
#include "sim/simulation.hpp"

namespace gb::sim {

core::InitialConditions initial_conditions(const core::Case& c, SceneReport* report) {
  core::InitialConditions ic;
  std::string where = c.file.string();
  if (c.initial.source == core::InitialSource::csv) {
    ic = core::read_initial_csv(c.initial.csv_file, c.units);
    where = c.initial.csv_file.string();
    if (report != nullptr) report->n = ic.size();
  } else if (c.initial.source == core::InitialSource::film) {
    throw InputError(
        fmt::format("{}: an experiment case: its initial state is measured on its film, so it runs "
                    "through `granbench pipeline` (docs/cases.md, [experiment])",
                    where));
  } else if (c.initial.source == core::InitialSource::release) {
    ic = generate_release(c.initial.release, c.box, c.field, c.file.string(), report);
  } else {
    ic = generate_clusters(c.initial.clusters, c.box, report);
  }
  check_initial(ic, c.box, c.initial.max_overlap, where);
  if (c.initial.source == core::InitialSource::csv && report != nullptr)
    report->smallest_gap = smallest_gap(ic);
  return ic;
}

void add_observable_columns(core::TrajectoryHeader& header, std::size_t n_observables) {
  for (std::size_t k = 0; k < n_observables; ++k) {
    header.observable_names.emplace_back(Observables::names[k]);
    header.observable_units.emplace_back(Observables::units[k]);
  }
}

void write_observables_csv_header(std::ostream& csv, std::string_view origin, std::string_view case_name,
                                  double tau_s, std::size_t n_observables) {
  csv << fmt::format("# granbench {}{}: case {}; reduced units, tau = {:.10g} s\n# units:", gb::version,
                     origin, case_name, tau_s);
  for (std::size_t k = 0; k < n_observables; ++k)
    csv << fmt::format(" {}={}", Observables::names[k], Observables::units[k]);
  csv << "\nstep,time";
  for (std::size_t k = 0; k < n_observables; ++k)
    csv << ',' << Observables::names[k];
  csv << '\n';
}

void write_observables_csv_row(std::ostream& csv, std::int64_t step, double time,
                               std::span<const double> values) {
  csv << step << ',' << fmt::format("{:.10g}", time);
  for (const double v : values)
    csv << ',' << fmt::format("{:.10g}", v);
  csv << '\n';
}

namespace {
// The reason of a failed run, as /parameters@failure of its (finished, complete = 0) trajectory.
void mark_failed(const std::filesystem::path& trajectory, const std::string& reason) {
  core::h5::quiet_errors();
  const hid_t id = H5Fopen(trajectory.c_str(), H5F_ACC_RDWR, H5P_DEFAULT);
  if (id < 0) throw IoError(fmt::format("{}: cannot reopen to mark it failed", trajectory.string()));
  core::h5::Handle file(id, H5Fclose);
  const auto params = core::h5::open_group(file.get(), "parameters");
  core::h5::write_attribute(params.get(), "failure", reason);
}
// Stage: where a resumed run starts, its last checkpoint, checked against the code and the case.
struct Resume {
  std::filesystem::path folder;
  Checkpoint cp;
};
Resume resume_point(const core::Case& c, const std::filesystem::path& out_dir, const std::string& resolved) {
  const auto folder = latest_checkpoint(out_dir);
  if (!folder) {
    throw InputError(
        fmt::format("{}: no checkpoint to resume from (checkpoint-<step>/ folders, written by "
                    "`granbench run` every run.checkpoint_wall_interval s)",
                    out_dir.string()));
  }
  Resume r{*folder, read_checkpoint(*folder)};
  if (r.cp.code_version != gb::version) {
    throw InputError(
        fmt::format("{}: written by granbench {}, this is {}: a run resumes bit for bit only "
                    "with the code that started it",
                    folder->string(), r.cp.code_version, gb::version));
  }
  if (r.cp.case_toml != resolved) {
    throw InputError(
        fmt::format("{}: not the case checkpointed in {} (resume with the same case file, "
                    "variant and --set; compare its /case_toml)",
                    c.file.string(), folder->string()));
  }
  return r;
}

// Stage: the step. Given, or the auto step (sim/simulation.hpp) shortened so that frames fall exactly on the
// frame interval; for adaptive runs the nominal step until the rule gives one.
double initial_step(const core::Case& c, const contact::AnyLawParams& law, const State& state,
                    const Field& field) {
  const bool adaptive = c.run.adaptive;
  double dt = 0.0;
  if (c.run.dt) {
    dt = *c.run.dt;
  } else if (adaptive && !field.on) {
    // The simulation's nominal step until the rule gives one (disks at rest have no auto step).
    bool moving = false;
    for (std::size_t i = 0; i < state.size(); ++i)
      moving = moving || state.vx[i] != 0.0 || state.vy[i] != 0.0;
    dt =
        moving ? auto_time_step(law, state, c.run.steps_per_contact, c.run.friction_dt_fraction, field) : 1.0;
  } else {
    dt = auto_time_step(law, state, c.run.steps_per_contact, c.run.friction_dt_fraction, field);
  }
  if (!c.run.dt && !adaptive && c.run.frame_interval > 0.0) {
    // An automatic step is shortened so that frames fall exactly on the frame interval (the camera's 100
    // fps).
    dt = c.run.frame_interval / std::ceil(c.run.frame_interval / dt);
  }
  return dt;
}

// Stage: the trajectory's header (docs/formats.md): the box, the radii, the resolved case, the units, the step
// and the observables' names.
core::TrajectoryHeader trajectory_header(const core::Case& c, const core::InitialConditions& ic,
                                         const std::string& resolved, std::string law, double dt,
                                         std::size_t n_observables) {
  core::TrajectoryHeader header;
  header.n_disks = ic.size();
  header.box_width = c.box.width;
  header.box_height = c.box.height;
  header.walls = c.box.walls == core::Walls::specular;
  header.radius = ic.radius;
  header.case_toml = resolved;
  header.law = std::move(law);
  header.code_version = gb::version;
  header.sigma_cm = c.units.sigma_cm;
  header.sound_speed_cm_s = c.units.sound_speed_cm_s;
  header.dt = dt;
  add_observable_columns(header, n_observables);
  return header;
}

// Stage (a resumed run): the outputs up to the checkpoint, as they were: frames and observables copied value
// for value, the CSV byte for byte.
void copy_checkpointed_outputs(const std::filesystem::path& cp_folder, const Checkpoint& cp_state,
                               std::size_t n_disks, std::size_t n_observables, core::TrajectoryWriter& writer,
                               std::ofstream& csv, const std::filesystem::path& csv_temp) {
  const auto part_path = cp_folder / checkpoint_trajectory;
  const core::TrajectoryReader part(part_path);
  if (part.n_frames() < cp_state.frames || part.n_disks() != n_disks) {
    throw IoError(fmt::format("{}: {} frames of {} disks, the checkpoint says {} of {}", part_path.string(),
                              part.n_frames(), part.n_disks(), cp_state.frames, n_disks));
  }
  for (std::size_t k = 0; k < cp_state.frames; ++k) {
    const auto f = part.frame(k);
    writer.write_frame(f.step, f.time, {f.x, f.y, f.vx, f.vy, f.angle, f.omega});
  }
  std::vector<core::Series> series;
  for (std::size_t k = 0; k < n_observables; ++k) {
    series.push_back(part.observable(std::string(Observables::names[k])));
    if (series.back().value.size() < cp_state.observable_rows ||
        series.back().step.size() < cp_state.observable_rows) {
      throw IoError(fmt::format("{}: observable {} has {} rows, the checkpoint says {}", part_path.string(),
                                Observables::names[k], series.back().value.size(), cp_state.observable_rows));
    }
  }
  std::vector<double> row(n_observables);
  for (std::size_t r = 0; r < cp_state.observable_rows; ++r) {
    for (std::size_t k = 0; k < n_observables; ++k)
      row[k] = series[k].value[r];
    writer.write_observables(series[0].step[r], series[0].time[r], row);
  }
  std::ifstream csv_part(cp_folder / checkpoint_observables, std::ios::binary);
  if (!csv_part || !(csv << csv_part.rdbuf())) {
    throw IoError(fmt::format("{}: cannot copy into {}", (cp_folder / checkpoint_observables).string(),
                              csv_temp.string()));
  }
}

// Stage (checkpoints): everything the next step depends on, and how much of the outputs it covers
// (sim/checkpoint.hpp).
Checkpoint checkpoint_of(const Simulation& sim, double dt, const std::string& resolved,
                         const core::TrajectoryWriter& writer, bool last_recorded, double E_T_initial) {
  Checkpoint k;
  k.step = sim.step();
  k.dt = dt;
  k.threads = sim.threads();
  k.case_toml = resolved;
  k.code_version = gb::version;
  k.state = sim.state();
  const std::size_t n = sim.state().size();
  k.reference_x.assign(sim.neighbors().reference_x(), sim.neighbors().reference_x() + n);
  k.reference_y.assign(sim.neighbors().reference_y(), sim.neighbors().reference_y() + n);
  k.frames = writer.frames_written();
  k.observable_rows = writer.observable_rows();
  k.last_recorded = last_recorded;
  k.E_T_initial = E_T_initial;
  return k;
}

}  // namespace

RunReport run_case(const core::Case& c, const std::filesystem::path& out_dir, const RunControl& control) {
  if (c.is_pairs()) {
    throw InputError(fmt::format(
        "{}: a [pairs] case has no scene to run: it runs through `granbench pipeline`", c.file.string()));
  }
  RunReport report;
  const std::string resolved = c.resolved_toml();
  core::remove_stale_temporaries(out_dir);
  std::optional<Resume> resume;
  if (control.resume) resume = resume_point(c, out_dir, resolved);
  if (resume) {
    report.resumed_from = resume->cp.step;
  } else {
    remove_checkpoints(out_dir);
  }
  const std::optional<std::filesystem::path> cp_folder =
      resume ? std::optional{resume->folder} : std::nullopt;
  std::optional<Checkpoint> cp = resume ? std::optional{std::move(resume->cp)} : std::nullopt;
  const auto ic = initial_conditions(c, &report.scene);
  const auto law = contact::make_law(c.model);
  State state = State::from_initial(ic);
  const Field field = Field::from_case(c.field, c.box);
  const bool adaptive = c.run.adaptive;
  // Adaptive steps and the Gear integrator's derivatives are not part of a checkpoint: such runs write none.
  const bool can_checkpoint = !adaptive && c.run.integrator != core::Integrator::gear5;
  if (control.resume && !can_checkpoint) {
    throw InputError(
        fmt::format("{}: run.dt = \"adaptive\" and run.integrator = \"gear5\" runs write no "
                    "checkpoints, so they cannot resume",
                    c.file.string()));
  }
  const AdaptiveRule rule{c.run.steps_per_contact, c.run.friction_dt_fraction,
                          c.run.dt_max > 0.0 ? c.run.dt_max : std::numeric_limits<double>::infinity()};
  double dt = initial_step(c, law, state, field);
  Simulation sim(std::move(state), Box{c.box.width, c.box.height, c.box.walls == core::Walls::specular}, law,
                 dt, c.run.skin);
  sim.set_field(field);
  sim.set_threads(std::max(1, c.run.threads));
  sim.set_cell_order(true);  // disks renumbered by cell at each rebuild: frames go out through state().id
  sim.set_integrator(c.run.integrator);
  sim.set_onset(c.run.onset);
  if (adaptive)
    dt = std::min(sim.adaptive_dt(rule), std::max(c.run.t_end, 1e-300));  // the header's: the first
  if (cp) {
    if (cp->dt != dt || cp->state.size() != ic.size()) {
      throw InputError(
          fmt::format("{}: dt = {} tau and {} disks, but the case gives dt = {} tau and {} disks",
                      cp_folder->string(), cp->dt, cp->state.size(), dt, ic.size()));
    }
    sim.restore(std::move(cp->state), cp->step, cp->reference_x, cp->reference_y);
  }

  // E_P only with a field: the outputs of the other runs keep their columns.
  const std::size_t n_observables = field.on ? Observables::names.size() : Observables::count_without_field;
  report.trajectory = out_dir / "trajectory.h5";
  core::TrajectoryWriter writer(
      report.trajectory,
      trajectory_header(c, ic, resolved, std::string(contact::law_name(law)), dt, n_observables));
  // The observables again as CSV, for a spreadsheet (docs/formats.md).
  core::AtomicFile csv_file(out_dir / "observables.csv");
  std::ofstream csv(csv_file.temp_path());
  if (cp) {
    copy_checkpointed_outputs(*cp_folder, *cp, ic.size(), n_observables, writer, csv, csv_file.temp_path());
  } else {
    write_observables_csv_header(csv, "", c.name, c.units.tau_s(), n_observables);
  }

  const auto steps_of = [dt](double interval) {
    return interval > 0.0 ? std::max<std::int64_t>(1, std::llround(std::min(interval / dt, 1e15)))
                          : std::int64_t{0};
  };
  const double steps = std::ceil(c.run.t_end / dt - 1e-9);
  if (!(steps <= 1e15)) {  // also keeps the step count and the intervals below far from int64 overflow
    throw InputError(
        fmt::format("{}: run.t_end = {:.6g} tau is {:.3g} steps of dt = {:.6g} tau: more than 1e15",
                    c.file.string(), c.run.t_end, steps, dt));
  }
  const auto total = static_cast<std::int64_t>(steps);
  const std::int64_t observe_every = std::max<std::int64_t>(1, steps_of(c.run.observe_interval));
  const std::int64_t frame_every = steps_of(c.run.frame_interval);
  const std::int64_t checkpoint_every = steps_of(c.run.checkpoint_interval);
  const auto n = static_cast<std::int64_t>(ic.size());
  const std::int64_t chunk = std::max<std::int64_t>(1, 2'000'000 / std::max<std::int64_t>(n, 1));

  // Frames back in input order: the simulation renumbers its disks (cell order); state().id says who is where.
  core::InputOrderFrames in_input_order(ic.id);
  // Where the method fails (sim/health.hpp): checked at every observation. The energy check applies to scenes
  // without dissipation only.
  HealthLimits limits;
  limits.max_overlap_fraction = c.run.max_overlap_fraction;
  if (conservative(law)) limits.energy_limit = (1.0 + 1e-3) * total_energy(sim);
  const auto fail = [&](const std::string& what) {
    // A step that would work: the auto step from the current speeds, and at most a quarter of this one.
    double better = 0.25 * sim.dt();
    try {
      better = std::min(better, auto_time_step(law, sim.state(), c.run.steps_per_contact,
                                               c.run.friction_dt_fraction, field));
    } catch (const Error&) {
    }
    throw NumericalError(fmt::format(
        "{}: step {} (t = {:.6g} tau, dt = {:.6g} tau): {}; run.dt = {:.3g} would "
        "resolve the contacts (t_c/{:g} at the current speeds)",
        c.file.string(), sim.step(), sim.time(), sim.dt(), what, better, c.run.steps_per_contact));
  };
  const auto record = [&](bool frame) {
    const auto obs = sim.observe();
    if (const auto what = check_health(sim, limits, obs); !what.empty()) fail(what);
    if (sim.step() == 0) report.E_T_initial = obs.E_T;
    report.E_T_final = obs.E_T;
    report.E_R_final = obs.E_R;
    const auto all_values = obs.values();
    const std::span<const double> values(all_values.data(), n_observables);
    writer.write_observables(sim.step(), sim.time(), values);
    write_observables_csv_row(csv, sim.step(), sim.time(), values);
    if (frame) {
      const auto& s = sim.state();
      in_input_order.write(writer, sim.step(), sim.time(), s.id, {s.x, s.y, s.vx, s.vy, s.angle, s.omega});
    }
  };

  using clock = std::chrono::steady_clock;
  const auto t0 = clock::now();
  auto last_progress = t0;
  bool last_recorded = true;
  const std::int64_t first_step = sim.step();
  // The progress line: the rate and the ETA from what this run has done (simulated time for adaptive steps,
  // steps otherwise) and what remains, in the same measure.
  const auto show_progress = [&](double done, double remaining) {
    const auto now = clock::now();
    if (!control.progress ||
        std::chrono::duration<double>(now - last_progress).count() < control.progress_interval_s)
      return;
    last_progress = now;
    const double elapsed = std::chrono::duration<double>(now - t0).count();
    RunProgress p;
    p.time = sim.time();
    p.t_end = c.run.t_end;
    p.particle_steps_per_s = static_cast<double>(sim.step() - first_step) * static_cast<double>(n) / elapsed;
    p.eta_s = elapsed / done * remaining;
    control.progress(p);
  };
  // A numerical failure keeps what was written, marked failed: complete = 0 and a reason (sim/health.hpp).
  try {
    if (cp) {
      report.E_T_initial = cp->E_T_initial;
      last_recorded = cp->last_recorded;
    } else {
      record(frame_every > 0);
    }
    const bool checkpoints_on =
        can_checkpoint && (checkpoint_every > 0 || c.run.checkpoint_wall_interval > 0.0);
    auto last_checkpoint = t0;
    // Everything the next step depends on, and the outputs so far (sim/checkpoint.hpp).
    const auto checkpoint = [&] {
      const auto start = clock::now();
      writer.flush();
      csv.flush();
      if (!csv) throw IoError(fmt::format("{}: write failed", csv_file.temp_path().string()));
      write_checkpoint(out_dir, checkpoint_of(sim, dt, resolved, writer, last_recorded, report.E_T_initial),
                       writer.temp_path(), csv_file.temp_path());
      last_checkpoint = clock::now();
      ++report.checkpoints;
      report.checkpoint_seconds += std::chrono::duration<double>(last_checkpoint - start).count();
    };
    // Adaptive steps: observations and frames at exact multiples of their intervals (each step sequence is cut
    // to land on them), every step when observe_interval = 0.
    std::int64_t observations_done = 0, frames_done = 0;
    while (adaptive && sim.time() < c.run.t_end) {
      if (control.stop != nullptr && control.stop->load()) {
        report.interrupted = true;
        break;
      }
      const double t_obs = c.run.observe_interval > 0.0
                               ? static_cast<double>(observations_done + 1) * c.run.observe_interval
                               : std::numeric_limits<double>::infinity();
      const double t_frame = c.run.frame_interval > 0.0
                                 ? static_cast<double>(frames_done + 1) * c.run.frame_interval
                                 : std::numeric_limits<double>::infinity();
      const double t_next = std::min({c.run.t_end, t_obs, t_frame});
      sim.advance_to(t_next, rule, c.run.observe_interval > 0.0 ? chunk : 1);
      const bool reached = sim.time() >= t_next;
      const bool at_observe = c.run.observe_interval > 0.0 ? reached && t_next == t_obs : true;
      const bool at_frame = reached && t_next == t_frame;
      if (at_observe && c.run.observe_interval > 0.0) ++observations_done;
      if (at_frame) ++frames_done;
      last_recorded = at_observe || at_frame;
      if (last_recorded) record(at_frame);
      show_progress(sim.time(), c.run.t_end - sim.time());
    }
    while (!adaptive && sim.step() < total) {
      if (control.stop != nullptr && control.stop->load()) {
        report.interrupted = true;
        if (checkpoints_on)
          checkpoint();  // before the closing observation below, which a resumed run has not
        break;
      }
      const std::int64_t k = sim.step();
      std::int64_t next = std::min(total, k + chunk);
      next = std::min(next, (k / observe_every + 1) * observe_every);
      if (frame_every > 0) next = std::min(next, (k / frame_every + 1) * frame_every);
      if (checkpoint_every > 0) next = std::min(next, (k / checkpoint_every + 1) * checkpoint_every);
      sim.advance(next - k);
      const bool at_observe = sim.step() % observe_every == 0;
      const bool at_frame = frame_every > 0 && sim.step() % frame_every == 0;
      last_recorded = at_observe || at_frame;
      if (last_recorded) record(at_frame);
      show_progress(static_cast<double>(sim.step() - first_step), static_cast<double>(total - sim.step()));
      const auto now = clock::now();
      if (sim.step() < total && ((checkpoint_every > 0 && sim.step() % checkpoint_every == 0) ||
                                 (c.run.checkpoint_wall_interval > 0.0 &&
                                  std::chrono::duration<double>(now - last_checkpoint).count() >=
                                      c.run.checkpoint_wall_interval))) {
        checkpoint();
      }
    }
    if (!last_recorded) record(frame_every > 0);
  } catch (const NumericalError& e) {
    writer.finish(false);
    csv.close();
    csv_file.commit();
    mark_failed(report.trajectory, e.what());
    throw NumericalError(
        fmt::format("{} (what was done is kept in {}, marked failed: /parameters@complete = 0, "
                    "@failure)",
                    e.what(), report.trajectory.string()));
  }
  report.seconds = std::chrono::duration<double>(clock::now() - t0).count();
  writer.finish(!report.interrupted);
  csv.close();
  if (!csv) throw IoError(fmt::format("{}: write failed", csv_file.temp_path().string()));
  csv_file.commit();
  if (!report.interrupted) remove_checkpoints(out_dir);

  report.n = ic.size();
  // Adaptive runs: the mean step.
  report.dt = adaptive && sim.step() > 0 ? sim.time() / static_cast<double>(sim.step()) : dt;
  report.steps = sim.step();
  report.frames = writer.frames_written();
  report.particle_steps_per_s = report.seconds > 0.0 ? static_cast<double>(report.steps - first_step) *
                                                           static_cast<double>(n) / report.seconds
                                                     : 0.0;
  return report;
}

}  // namespace gb::sim
