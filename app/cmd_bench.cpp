// SPDX-License-Identifier: MIT
// granbench bench --scene approach|jammed --n N --steps S [--threads T] [--json]: the simulator's speed on
// the two scenes of sim/bench_scenes.hpp (docs/performance.md). Only Simulation::advance is timed: scene
// generation, neighbour list, first forces and the thread team's start (one warm-up step) are excluded.
#include <fmt/core.h>

#include <unistd.h>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <ctime>
#include <filesystem>
#include <limits>
#include <nlohmann/json.hpp>
#include <optional>
#include <string>

#include "app/commands.hpp"
#include "core/error.hpp"
#include "core/trajectory.hpp"
#include "core/units.hpp"
#include "core/version.hpp"
#include "sim/bench_scenes.hpp"
#include "sim/simulation.hpp"

namespace gb::app {

namespace {

// FNV-1a over the bits of x, y, vx, vy, omega in id order: equal hashes = bit-identical final states.
std::string state_hash(const sim::State& s) {
  std::vector<std::size_t> where(s.size());
  for (std::size_t k = 0; k < s.size(); ++k)
    where[static_cast<std::size_t>(s.id[k])] = k;
  std::uint64_t h = 1469598103934665603ull;
  for (const auto* v : {&s.x, &s.y, &s.vx, &s.vy, &s.omega}) {
    for (const auto k : where) {
      std::uint64_t bits = 0;
      std::memcpy(&bits, &(*v)[k], sizeof bits);
      for (int b = 0; b < 8; ++b) {
        h ^= (bits >> (8 * b)) & 0xffu;
        h *= 1099511628211ull;
      }
    }
  }
  return fmt::format("{:016x}", h);
}

// CPU time of the process, all threads: on a shared machine, a check on the wall-clock figure.
double cpu_seconds() {
  timespec ts{};
  clock_gettime(CLOCK_PROCESS_CPUTIME_ID, &ts);
  return static_cast<double>(ts.tv_sec) + 1e-9 * static_cast<double>(ts.tv_nsec);
}

// The scene for LAMMPS: atom_style sphere (id type diameter density x y z), unit radius; in 2d LAMMPS takes
// the density as mass per area, so density 1/pi gives mass 1 (the input also sets the mass explicitly).
void write_lammps_data(const std::string& path, const sim::BenchSetup& b) {
  std::FILE* f = std::fopen(path.c_str(), "w");
  if (f == nullptr) throw IoError(fmt::format("{}: cannot open for writing", path));
  const auto& ic = b.ic;
  fmt::print(f, "granbench bench scene, {} disks (reduced units: sigma = disk radius, m, tau)\n\n",
             ic.size());
  fmt::print(f, "{} atoms\n1 atom types\n\n", ic.size());
  fmt::print(f, "0 {:.17g} xlo xhi\n0 {:.17g} ylo yhi\n-1 1 zlo zhi\n\nAtoms # sphere\n\n", b.box.width,
             b.box.height);
  for (std::size_t i = 0; i < ic.size(); ++i) {
    fmt::print(f, "{} 1 {:.17g} {:.17g} {:.17g} {:.17g} 0\n", ic.id[i] + 1, 2.0 * ic.radius[i], 1.0 / M_PI,
               ic.x[i], ic.y[i]);
  }
  fmt::print(f, "\nVelocities\n\n");
  for (std::size_t i = 0; i < ic.size(); ++i) {
    fmt::print(f, "{} {:.17g} {:.17g} 0 0 0 {:.17g}\n", ic.id[i] + 1, ic.vx[i], ic.vy[i], ic.omega[i]);
  }
  if (std::fclose(f) != 0) throw IoError(fmt::format("{}: write failed", path));
}

struct BenchOptions {
  std::string scene = "approach";
  std::size_t n = 10000;
  std::int64_t steps = 1000;
  int threads = 1;
  bool json = false, no_cell_order = false;
  int record_frames = 0;
  std::string lammps_data;
  std::string skin = "0.3";  // sigma, or "auto"
  std::string onset = "none";
};

// --skin: "auto" (std::nullopt: sim/neighbor/skin.hpp) or a skin > 0 in sigma.
std::optional<double> parse_skin(const std::string& text) {
  if (text == "auto") return std::nullopt;
  double v = 0.0;
  std::size_t used = 0;
  try {
    v = std::stod(text, &used);
  } catch (const std::exception&) {
    used = 0;
  }
  if (used != text.size() || !std::isfinite(v) || !(v > 0.0)) {
    throw InputError(fmt::format("--skin {}: expected \"auto\" or a skin > 0 (sigma)", text));
  }
  return v;
}

// --- stage 1: the options ------------------------------------------------------------------------------
void check_options(const BenchOptions& o) {
  if (o.steps < 1) throw InputError(fmt::format("--steps {}: need at least 1", o.steps));
  if (o.threads < 1) throw InputError(fmt::format("--threads {}: need at least 1", o.threads));
  parse_skin(o.skin);
}

// --- stage 2: the time loop, timed ---------------------------------------------------------------------
struct LoopTiming {
  double seconds = 0.0;  // wall
  double cpu = 0.0;      // CPU, all threads
};

LoopTiming time_steps(sim::Simulation& simulation, std::int64_t steps) {
  using clock = std::chrono::steady_clock;
  const double c0 = cpu_seconds();
  const auto t0 = clock::now();
  simulation.advance(steps);
  LoopTiming t;
  t.seconds = std::chrono::duration<double>(clock::now() - t0).count();
  t.cpu = cpu_seconds() - c0;
  return t;
}

// The cost of `frames` frames + observables written to a temporary trajectory.h5 (removed after), as a
// fraction of a run at 100 frames per simulated second in paper units: written into `j`.
void time_recording(const sim::Simulation& simulation, const sim::BenchSetup& setup, int frames,
                    const LoopTiming& loop, std::int64_t steps, nlohmann::json& j) {
  using clock = std::chrono::steady_clock;
  const std::size_t n = setup.ic.size();
  const core::Units units;  // paper sigma and sound speed: tau = sigma / c
  const double frame_interval_tau = 0.01 / units.tau_s();
  const auto steps_per_frame = std::max<std::int64_t>(1, std::llround(frame_interval_tau / setup.dt));
  core::TrajectoryHeader header;
  header.n_disks = n;
  header.box_width = setup.box.width;
  header.box_height = setup.box.height;
  header.radius = setup.ic.radius;
  header.law = std::string(sim::contact::law_name(setup.law));
  header.code_version = gb::version;
  header.dt = setup.dt;
  for (std::size_t k = 0; k < sim::Observables::names.size(); ++k) {
    header.observable_names.emplace_back(sim::Observables::names[k]);
    header.observable_units.emplace_back(sim::Observables::units[k]);
  }
  const auto file = std::filesystem::temp_directory_path() / fmt::format("granbench-bench-{}.h5", ::getpid());
  double record_seconds = 0.0;
  {
    core::TrajectoryWriter writer(file, std::move(header));
    core::InputOrderFrames in_order(setup.ic.id);
    const auto r0 = clock::now();
    for (int f = 0; f < frames; ++f) {
      const auto& s = simulation.state();
      const auto values = simulation.observe().values();
      writer.write_observables(simulation.step(), simulation.time(), values);
      in_order.write(writer, simulation.step(), simulation.time(), s.id,
                     {s.x, s.y, s.vx, s.vy, s.angle, s.omega});
    }
    record_seconds = std::chrono::duration<double>(clock::now() - r0).count();
    writer.finish(true);
  }
  std::filesystem::remove(file);
  const double per_frame = record_seconds / frames;
  const double steps_seconds =
      static_cast<double>(steps_per_frame) * loop.seconds / static_cast<double>(steps);
  j["record_seconds_per_frame"] = per_frame;
  j["steps_per_frame_at_100_fps"] = steps_per_frame;
  j["record_fraction_at_100_fps"] = per_frame / (per_frame + steps_seconds);
}

// --- stage 3: the output --------------------------------------------------------------------------------
void print_text(const nlohmann::json& j, const BenchOptions& o) {
  fmt::print("scene {}  n = {}  steps = {}  threads = {}  dt = {:.6g} tau\n", o.scene,
             j["n"].get<std::size_t>(), o.steps, o.threads, j["dt"].get<double>());
  fmt::print("  particle-steps/s   {:.4g}\n", j["particle_steps_per_s"].get<double>());
  fmt::print("  contacts per disk  {:.4g}\n", j["contacts_per_disk"].get<double>());
  fmt::print("  time loop          {:.4g} s wall, {:.4g} s CPU ({} neighbour-list builds in all)\n",
             j["seconds"].get<double>(), j["cpu_seconds"].get<double>(),
             j["neighbor_builds"].get<std::size_t>());
  fmt::print("  neighbour list     skin {:.4g} sigma{}, {:.4g} pairs per disk\n", j["skin"].get<double>(),
             j["skin_auto"].get<bool>() ? " (auto)" : "", j["list_pairs_per_disk"].get<double>());
  fmt::print("  memory             {:.1f} bytes per disk\n", j["bytes_per_disk"].get<double>());
  fmt::print("  final state hash   {}\n", j["state_hash"].get<std::string>());
  if (j.contains("record_fraction_at_100_fps")) {
    fmt::print(
        "  recording          {:.4g} s per frame; at 100 frames/s (every {} steps): {:.3g} % of the "
        "run\n",
        j["record_seconds_per_frame"].get<double>(), j["steps_per_frame_at_100_fps"].get<std::int64_t>(),
        100.0 * j["record_fraction_at_100_fps"].get<double>());
  }
}

}  // namespace

void add_bench_command(CLI::App& app, int& status) {
  auto* cmd = app.add_subcommand("bench", "Particle-steps per second of the time loop on a benchmark scene");
  auto o = std::make_shared<BenchOptions>();
  cmd->add_option("--scene", o->scene, core::quoted_list(core::keyword_names(sim::bench_scenes)))
      ->capture_default_str();
  cmd->add_option("--n", o->n, "number of disks (>= 2)")
      ->check(CLI::Range(std::size_t{2}, std::numeric_limits<std::size_t>::max()))
      ->capture_default_str();
  cmd->add_option("--steps", o->steps, "time steps timed")->capture_default_str();
  cmd->add_option("--threads", o->threads, "OpenMP threads")->capture_default_str();
  cmd->add_flag("--json", o->json, "one JSON object");
  cmd->add_option(
         "--skin", o->skin,
         "neighbour-list skin in sigma, or \"auto\": chosen from the scene's gaps, speeds, dt and the "
         "rebuild cost (sim/neighbor/skin.hpp)")
      ->capture_default_str();
  cmd->add_flag("--no-cell-order", o->no_cell_order, "keep the generation order (no renumbering by cell)");
  cmd->add_option("--onset", o->onset, "the contact's onset: none or exact (run.onset)")
      ->check(CLI::IsMember({"none", "exact"}))
      ->capture_default_str();
  cmd->add_option(
      "--record-frames", o->record_frames,
      "also time this many frames + observables written to a temporary HDF5 file, and report their "
      "cost as a fraction of the run at 100 frames per simulated second (paper units)");
  cmd->add_option(
      "--write-lammps", o->lammps_data,
      "write the scene as a LAMMPS data file (atom_style sphere) for bench/lammps/in.bench, print dt and "
      "exit without timing");
  cmd->callback([o, &status] {
    check_options(*o);
    const auto scene = sim::parse_bench_scene(o->scene);
    auto setup = sim::make_bench_scene(scene, o->n);
    const std::size_t n = setup.ic.size();
    if (!o->lammps_data.empty()) {
      write_lammps_data(o->lammps_data, setup);
      fmt::print("{{\"n\": {}, \"dt\": {:.17g}, \"box_width\": {:.17g}, \"box_height\": {:.17g}}}\n", n,
                 setup.dt, setup.box.width, setup.box.height);
      status = 0;
      return;
    }
    sim::Simulation simulation(sim::State::from_initial(setup.ic), setup.box, setup.law, setup.dt,
                               parse_skin(o->skin));
    simulation.set_threads(o->threads);
    simulation.set_cell_order(!o->no_cell_order);
    simulation.set_onset(o->onset == "exact" ? core::Onset::exact : core::Onset::none);
    simulation.advance(1);  // warm-up: the thread team, first touch of the foreign buffers
    const LoopTiming loop = time_steps(simulation, o->steps);

    nlohmann::json j{
        {"scene", o->scene},
        {"particle_steps_per_s", static_cast<double>(o->steps) * static_cast<double>(n) / loop.seconds},
        {"n", n},
        {"steps", o->steps},
        {"threads", o->threads},
        {"dt", setup.dt},
        {"contacts_per_disk", simulation.observe().contacts / static_cast<double>(n)},
        {"seconds", loop.seconds},
        {"cpu_seconds", loop.cpu},
        {"bytes_per_disk", static_cast<double>(simulation.bytes()) / static_cast<double>(n)},
        {"neighbor_builds", simulation.neighbors().builds()},
        {"skin", simulation.skin()},
        {"skin_auto", simulation.auto_skin()},
        {"list_pairs_per_disk",
         static_cast<double>(simulation.neighbors().pair_count()) / static_cast<double>(n)},
        {"cell_order", !o->no_cell_order},
        {"state_hash", state_hash(simulation.state())}};
    if (o->onset != "none") j["onset"] = o->onset;
    if (o->record_frames > 0) time_recording(simulation, setup, o->record_frames, loop, o->steps, j);
    if (o->json) {
      fmt::print("{}\n", j.dump());
    } else {
      print_text(j, *o);
    }
    status = 0;
  });
}

}  // namespace gb::app
