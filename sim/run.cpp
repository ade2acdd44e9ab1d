// SPDX-License-Identifier: MIT
#include "sim/run.hpp"

#include <chrono>
#include <cmath>
#include <fstream>
#include <span>
#include <unordered_map>
#include <vector>

#include "core/atomic_file.hpp"
#include "core/error.hpp"
#include "core/trajectory.hpp"
#include "core/version.hpp"
#include "sim/apparatus.hpp"
#include "sim/simulation.hpp"

namespace gb::sim {

core::InitialConditions initial_conditions(const core::Case& c, SceneReport* report) {
  core::InitialConditions ic;
  std::string where = c.file.string();
  if (c.initial.source == core::InitialSource::csv) {
    ic = core::read_initial_csv(c.initial.csv_file, c.units);
    where = c.initial.csv_file.string();
    if (report != nullptr) {
      report->n = ic.size();
      report->smallest_gap = smallest_gap(ic);
    }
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
  return ic;
}

RunReport run_case(const core::Case& c, const std::filesystem::path& out_dir, const RunControl& control) {
  RunReport report;
  const auto ic = initial_conditions(c, &report.scene);
  const auto law = contact::make_law(c.model);
  State state = State::from_initial(ic);
  const Field field = Field::from_case(c.field, c.box);
  double dt = c.run.dt
                  ? *c.run.dt
                  : auto_time_step(law, state, c.run.steps_per_contact, c.run.friction_dt_fraction, field);
  if (!c.run.dt && c.run.frame_interval > 0.0) {
    // An automatic step is shortened so that frames fall exactly on the frame interval (the camera's 100
    // fps).
    dt = c.run.frame_interval / std::ceil(c.run.frame_interval / dt);
  }
  Simulation sim(std::move(state), Box{c.box.width, c.box.height, c.box.walls == core::Walls::specular}, law,
                 dt);
  sim.set_field(field);
  sim.set_threads(std::max(1, c.run.threads));
  sim.set_cell_order(true);  // disks renumbered by cell at each rebuild: frames go out through state().id

  core::TrajectoryHeader header;
  header.n_disks = ic.size();
  header.box_width = c.box.width;
  header.box_height = c.box.height;
  header.walls = c.box.walls == core::Walls::specular;
  header.radius = ic.radius;
  header.case_toml = c.resolved_toml();
  header.law = std::string(contact::law_name(law));
  header.code_version = gb::version;
  header.sigma_cm = c.units.sigma_cm;
  header.sound_speed_cm_s = c.units.sound_speed_cm_s;
  header.dt = dt;
  // E_P only with a field: the outputs of the other runs keep their columns.
  const std::size_t n_observables = field.on ? Observables::names.size() : Observables::count_without_field;
  for (std::size_t k = 0; k < n_observables; ++k) {
    header.observable_names.emplace_back(Observables::names[k]);
    header.observable_units.emplace_back(Observables::units[k]);
  }
  report.trajectory = out_dir / "trajectory.h5";
  core::TrajectoryWriter writer(report.trajectory, std::move(header));
  // The observables again as CSV, for a spreadsheet (docs/formats.md).
  core::AtomicFile csv_file(out_dir / "observables.csv");
  std::ofstream csv(csv_file.temp_path());
  csv << fmt::format("# granbench {}: case {}; reduced units, tau = {:.10g} s\n# units:", gb::version, c.name,
                     c.units.tau_s());
  for (std::size_t k = 0; k < n_observables; ++k) {
    csv << fmt::format(" {}={}", Observables::names[k], Observables::units[k]);
  }
  csv << "\nstep,time";
  for (std::size_t k = 0; k < n_observables; ++k)
    csv << ',' << Observables::names[k];
  csv << '\n';

  const auto steps_of = [dt](double interval) {
    return interval > 0.0 ? std::max<std::int64_t>(1, std::llround(interval / dt)) : std::int64_t{0};
  };
  const auto total = static_cast<std::int64_t>(std::ceil(c.run.t_end / dt - 1e-9));
  const std::int64_t observe_every = std::max<std::int64_t>(1, steps_of(c.run.observe_interval));
  const std::int64_t frame_every = steps_of(c.run.frame_interval);
  const auto n = static_cast<std::int64_t>(ic.size());
  const std::int64_t chunk = std::max<std::int64_t>(1, 2'000'000 / std::max<std::int64_t>(n, 1));

  std::unordered_map<std::int64_t, std::size_t> input_position;  // disk id -> its row in the input
  for (std::size_t i = 0; i < ic.size(); ++i)
    input_position.emplace(ic.id[i], i);
  std::vector<std::size_t> frame_slot(ic.size());
  std::vector<double> frame_cols[6];
  for (auto& col : frame_cols)
    col.resize(ic.size());
  const auto record = [&](bool frame) {
    const auto obs = sim.observe();
    if (!std::isfinite(obs.E_T) || !std::isfinite(obs.E_R)) {
      throw NumericalError(
          fmt::format("{}: step {} (t = {:.6g} tau): kinetic energy is not finite; dt = {:.6g} "
                      "may be too large",
                      c.file.string(), sim.step(), sim.time(), dt));
    }
    if (sim.step() == 0) report.E_T_initial = obs.E_T;
    report.E_T_final = obs.E_T;
    report.E_R_final = obs.E_R;
    const auto all_values = obs.values();
    const std::span<const double> values(all_values.data(), n_observables);
    writer.write_observables(sim.step(), sim.time(), values);
    csv << sim.step() << ',' << fmt::format("{:.10g}", sim.time());
    for (const double v : values)
      csv << ',' << fmt::format("{:.10g}", v);
    csv << '\n';
    if (frame) {
      const auto& s = sim.state();
      // Back to input order: the simulation renumbers its disks (cell order); state().id says who is where.
      for (std::size_t k = 0; k < s.size(); ++k)
        frame_slot[k] = input_position.at(s.id[k]);
      const std::vector<double>* src[6] = {&s.x, &s.y, &s.vx, &s.vy, &s.angle, &s.omega};
      for (std::size_t col = 0; col < 6; ++col) {
        for (std::size_t k = 0; k < s.size(); ++k)
          frame_cols[col][frame_slot[k]] = (*src[col])[k];
      }
      writer.write_frame(
          sim.step(), sim.time(),
          {frame_cols[0], frame_cols[1], frame_cols[2], frame_cols[3], frame_cols[4], frame_cols[5]});
    }
  };

  using clock = std::chrono::steady_clock;
  const auto t0 = clock::now();
  auto last_progress = t0;
  record(frame_every > 0);
  bool last_recorded = true;
  while (sim.step() < total) {
    if (control.stop != nullptr && control.stop->load()) {
      report.interrupted = true;
      break;
    }
    const std::int64_t k = sim.step();
    std::int64_t next = std::min(total, k + chunk);
    next = std::min(next, (k / observe_every + 1) * observe_every);
    if (frame_every > 0) next = std::min(next, (k / frame_every + 1) * frame_every);
    sim.advance(next - k);
    const bool at_observe = sim.step() % observe_every == 0;
    const bool at_frame = frame_every > 0 && sim.step() % frame_every == 0;
    last_recorded = at_observe || at_frame;
    if (last_recorded) record(at_frame);
    const auto now = clock::now();
    if (control.progress &&
        std::chrono::duration<double>(now - last_progress).count() >= control.progress_interval_s) {
      last_progress = now;
      const double elapsed = std::chrono::duration<double>(now - t0).count();
      const double done = static_cast<double>(sim.step());
      RunProgress p;
      p.time = sim.time();
      p.t_end = c.run.t_end;
      p.particle_steps_per_s = done * static_cast<double>(n) / elapsed;
      p.eta_s = elapsed / done * static_cast<double>(total - sim.step());
      control.progress(p);
    }
  }
  if (!last_recorded) record(frame_every > 0);
  report.seconds = std::chrono::duration<double>(clock::now() - t0).count();
  writer.finish(!report.interrupted);
  csv.close();
  if (!csv) throw IoError(fmt::format("{}: write failed", csv_file.temp_path().string()));
  csv_file.commit();

  report.n = ic.size();
  report.dt = dt;
  report.steps = sim.step();
  report.frames = writer.frames_written();
  report.particle_steps_per_s =
      report.seconds > 0.0 ? static_cast<double>(report.steps) * static_cast<double>(n) / report.seconds
                           : 0.0;
  return report;
}

}  // namespace gb::sim
