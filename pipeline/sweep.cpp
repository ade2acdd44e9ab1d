// SPDX-License-Identifier: MIT
// The sweep: plan (grid x case -> points, each loaded and checked), run (`granbench pipeline` per point in a
// child process, wait4 for its peak memory), measure (cost, error against the reference, targets), and write
// DIR/sweep.json. docs/sweep.md.
#include "pipeline/sweep.hpp"

#include <fmt/format.h>
#include <toml++/toml.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <fstream>
#include <map>
#include <set>
#include <sstream>
#include <tuple>

#include "compare/inputs.hpp"
#include "compare/metric.hpp"
#include "compare/run_data.hpp"
#include "compare/score.hpp"
#include "compare/scorecard.hpp"
#include "core/atomic_file.hpp"
#include "core/error.hpp"
#include "pipeline/process.hpp"
#include "sim/collide.hpp"
#include "sim/contact/law_list.hpp"
#include "sim/pairs.hpp"

namespace gb::pipeline {

namespace fs = std::filesystem;

namespace {

using sweep_clock = std::chrono::steady_clock;

// A TOML scalar or array as the value of a --set override.
std::string toml_value_text(const toml::node& n) {
  if (const auto* s = n.as_string()) {
    std::string out = "\"";
    for (const char ch : s->get()) {
      if (ch == '"' || ch == '\\') out.push_back('\\');
      out.push_back(ch);
    }
    return out + "\"";
  }
  if (const auto* i = n.as_integer()) return fmt::format("{}", i->get());
  if (const auto* d = n.as_floating_point()) {
    const double v = d->get();
    if (std::isinf(v)) return v > 0 ? "inf" : "-inf";
    if (std::isnan(v)) return "nan";
    std::string t = fmt::format("{}", v);
    if (t.find_first_of(".e") == std::string::npos) t += ".0";
    return t;
  }
  if (const auto* b = n.as_boolean()) return b->get() ? "true" : "false";
  if (const auto* a = n.as_array()) {
    std::string out = "[";
    for (std::size_t k = 0; k < a->size(); ++k)
      out += (k ? ", " : "") + toml_value_text(*a->get(k));
    return out + "]";
  }
  return {};
}

std::string number_text(double v) {
  std::string t = fmt::format("{}", v);
  if (t.find_first_of(".e") == std::string::npos && t.find("inf") == std::string::npos &&
      t.find("nan") == std::string::npos)
    t += ".0";
  return t;
}

int line_of(const toml::node& n) {
  return static_cast<int>(n.source().begin.line);
}

// A table of overrides, flattened: {model = {mu = 0.0}} and {"model.mu" = 0.0} both give model.mu.
void flatten(const toml::table& t, const std::string& prefix, std::vector<SweepSetting>& out,
             const std::string& where) {
  for (auto&& [k, v] : t) {
    const std::string key = prefix.empty() ? std::string(k.str()) : prefix + "." + std::string(k.str());
    if (const auto* sub = v.as_table()) {
      flatten(*sub, key, out, where);
      continue;
    }
    const std::string text = toml_value_text(v);
    if (text.empty()) {
      throw InputError(
          fmt::format("{}:{}: {}: expected a number, string, boolean or array", where, line_of(v), key));
    }
    out.push_back({key, text, line_of(v)});
  }
}

SweepCost parse_cost(const toml::node& n, const std::string& file) {
  const auto* s = n.as_string();
  const std::string v = s ? s->get() : "";
  if (v == "run_time") return SweepCost::run_time;
  if (v == "wall_time") return SweepCost::wall_time;
  if (v == "particle_steps") return SweepCost::particle_steps;
  throw InputError(fmt::format("{}:{}: cost: expected \"run_time\", \"wall_time\" or \"particle_steps\"",
                               file, line_of(n)));
}

// The last row's `step` of an observables.csv (0 when the file has no data row).
double last_step(const fs::path& csv) {
  std::ifstream in(csv);
  std::string line, last;
  while (std::getline(in, line))
    if (!line.empty() && line.front() != '#' && std::isdigit(static_cast<unsigned char>(line.front())))
      last = line;
  if (last.empty()) return 0.0;
  return std::stod(last.substr(0, last.find(',')));
}

// A run folder's simulations: the folder itself, or an experiment's sides and ensemble members.
void simulations(const compare::RunData& run, std::vector<const compare::RunData*>& out) {
  if (run.sim) out.push_back(&run);
  for (const auto& s : run.sides)
    simulations(s, out);
  for (const auto& e : run.ensemble)
    simulations(e, out);
}

// A pair case's cost, disks x steps, and the mean step: pairs.csv does not record the steps, so each
// collision is integrated again here exactly as sim::run_pairs does (sim::collide, milliseconds for a case).
// The child's wall time is mostly its start-up for such short runs.
std::pair<double, double> pair_particle_steps(const core::Case& c) {
  double steps = 0.0, dt_sum = 0.0;
  const auto collisions = sim::collide_pairs(c);
  for (const auto& p : collisions) {
    steps += 2.0 * static_cast<double>(p.result.steps);
    dt_sum += p.result.dt;
  }
  const auto n = static_cast<double>(collisions.size());
  return {steps, n > 0 ? dt_sum / n : sweep_nan};
}

// The simulation a point's error reads: the run itself, or an experiment's model side.
const compare::RunData& scored_run(const compare::RunData& run) {
  if (const auto* m = run.find_side("model")) return *m;
  return run;
}
fs::path scored_dir(const core::Case& c, const fs::path& dir) {
  return c.is_experiment() ? dir / "model" : dir;
}

// RMS of ln E_T(t) of `run` against the run folder `reference` (compare's rms_log_energy: E_T/E0 since each
// run's impact, after the impact, where both curves have data); pairs: RMS over the collisions of
// ln(E_f/E_i) minus the reference's. NaN with `why` when it cannot be evaluated.
//
// A point with softer contacts (speed_scale = s: speeds times s, the clock divided by s) is compared at the same
// v0 t: its E_T/E0 at time t since its impact against the reference's at s t (linear interpolation), over the
// times after the impact where both have data, the same RMS as rms_log_energy's.
double log_energy_error(const core::Case& c, const compare::RunData& run, const compare::RunData& ref,
                        const fs::path& ref_dir, std::string& why, double time_scale = 1.0) {
  if (time_scale != 1.0 && !c.is_pairs()) {
    core::TargetSpec t;
    t.index = -1;
    t.metric = "sweep";
    t.units = core::Units::System::reduced;
    t.source = core::TargetSource::simulation;
    try {
      const auto a = compare::energy_curve(scored_run(run), t);
      const auto b = compare::energy_curve(scored_run(ref), t);
      double sum = 0.0;
      std::size_t n = 0;
      for (std::size_t i = 0; i < a.t.size(); ++i) {
        const double tr = a.t[i] * time_scale;
        if (!(a.t[i] > 0.0) || b.t.size() < 2 || tr < b.t.front() || tr > b.t.back()) continue;
        const auto hi = static_cast<std::size_t>(std::lower_bound(b.t.begin(), b.t.end(), tr) - b.t.begin());
        const std::size_t k = std::clamp<std::size_t>(hi, 1, b.t.size() - 1);
        const double w = (tr - b.t[k - 1]) / (b.t[k] - b.t[k - 1]);
        const double e = b.E_T[k - 1] + w * (b.E_T[k] - b.E_T[k - 1]);
        if (!(a.E_T[i] > 0.0) || !(e > 0.0)) continue;
        const double d = std::log(a.E_T[i]) - std::log(e);
        sum += d * d;
        ++n;
      }
      if (n < 2) {
        why = fmt::format("{} times after the impact inside the reference's (scaled by {})", n, time_scale);
        return sweep_nan;
      }
      return std::sqrt(sum / static_cast<double>(n));
    } catch (const Error& e) {
      why = e.what();
      return sweep_nan;
    }
  }
  if (c.is_pairs()) {
    if (run.pairs.size() != ref.pairs.size() || run.pairs.empty()) {
      why = fmt::format("{} collisions against the reference's {}", run.pairs.size(), ref.pairs.size());
      return sweep_nan;
    }
    double s = 0.0;
    for (std::size_t i = 0; i < run.pairs.size(); ++i) {
      const double d = std::log(run.pairs[i].energy_ratio) - std::log(ref.pairs[i].energy_ratio);
      s += d * d;
    }
    return std::sqrt(s / static_cast<double>(run.pairs.size()));
  }
  core::TargetSpec t;
  t.index = -1;
  t.metric = "rms_log_energy";
  t.units = core::Units::System::reduced;
  t.source = core::TargetSource::simulation;
  t.keys["against"] = {std::string("reference"), 0};
  t.keys["reference"] = {scored_dir(c, ref_dir).string(), 0};
  const auto s = compare::evaluate(t, scored_run(run));
  if (s.status == compare::Status::error) {
    why = s.error;
    return sweep_nan;
  }
  return s.measured.value;
}

double target_scale(const core::TargetSpec& t) {
  if (t.tolerance > 0.0) return t.tolerance;
  if (t.is_range && std::isfinite(t.expected_hi - t.expected_lo) && t.expected_hi > t.expected_lo)
    return 0.5 * (t.expected_hi - t.expected_lo);
  if (t.baseline_tolerance && *t.baseline_tolerance > 0.0) return *t.baseline_tolerance;
  return sweep_nan;
}

// What the sweep keeps of a finished child, DIR/points/<id>/point.json.
struct Measured {
  std::string key;
  int exit_status = -1;
  double wall_time_s = sweep_nan, peak_rss_mb = sweep_nan;
};

std::optional<Measured> read_measured(const fs::path& file) {
  std::ifstream in(file);
  if (!in) return std::nullopt;
  try {
    const auto j = nlohmann::json::parse(in);
    Measured m;
    m.key = j.at("key").get<std::string>();
    m.exit_status = j.at("exit_status").get<int>();
    m.wall_time_s = j.at("wall_time_s").get<double>();
    m.peak_rss_mb = j.at("peak_rss_mb").get<double>();
    return m;
  } catch (const std::exception&) {
    return std::nullopt;  // unreadable: run it again
  }
}

void write_measured(const fs::path& file, const Measured& m) {
  nlohmann::json j = {{"key", m.key},
                      {"exit_status", m.exit_status},
                      {"wall_time_s", m.wall_time_s},
                      {"peak_rss_mb", m.peak_rss_mb}};
  core::write_text_atomically(file, j.dump(2) + "\n");
}

// A point's film (frames.h5: the render of its trajectory, tens of MB) is not kept: PIV has read it.
void remove_films(const fs::path& dir) {
  std::error_code ec;
  for (auto it = fs::recursive_directory_iterator(dir, ec); !ec && it != fs::recursive_directory_iterator();
       it.increment(ec)) {
    if (it->is_regular_file() && it->path().filename() == "frames.h5") fs::remove(it->path(), ec);
  }
}

struct Planned {
  SweepPoint point;
  core::Case c;
  std::string key;  // what the result is made from (the resolved case, the files it reads, the code)
};

std::string settings_label(const std::vector<SweepSetting>& s) {
  std::string out;
  for (const auto& x : s)
    out += (out.empty() ? "" : " ") + x.key + "=" + x.value;
  return out.empty() ? "(the case as written)" : out;
}

std::vector<std::string> set_args(const std::vector<SweepSetting>& s) {
  std::vector<std::string> out;
  for (const auto& x : s)
    out.push_back(x.key + "=" + x.value);
  return out;
}

std::string json_number_or_null_text(double v) {
  return std::isfinite(v) ? fmt::format("{:.4g}", v) : "n/a";
}

nlohmann::json num(double v) {
  return std::isfinite(v) ? nlohmann::json(v) : nlohmann::json(nullptr);
}

}  // namespace

std::string_view to_string(SweepCost c) {
  switch (c) {
    case SweepCost::run_time:
      return "run_time";
    case SweepCost::wall_time:
      return "wall_time";
    case SweepCost::particle_steps:
      return "particle_steps";
  }
  return "run_time";
}

double SweepPoint::cost(SweepCost c) const {
  switch (c) {
    case SweepCost::run_time:
      return run_time_s;
    case SweepCost::wall_time:
      return wall_time_s;
    case SweepCost::particle_steps:
      return particle_steps;
  }
  return sweep_nan;
}

// ---- grids ----------------------------------------------------------------------------------------------

SweepGrid parse_grid(std::string_view text, const fs::path& file_for_messages) {
  const std::string file = file_for_messages.string();
  toml::table root;
  try {
    root = toml::parse(text, file);
  } catch (const toml::parse_error& e) {
    throw InputError(fmt::format("{}:{}: {}", file, e.source().begin.line, e.description()));
  }
  SweepGrid g;
  g.file = file_for_messages;
  g.kind = "file";
  for (auto&& [k, v] : root) {
    const std::string key(k.str());
    if (key != "axis" && key != "reference" && key != "chaos" && key != "cost" && key != "max_error") {
      throw InputError(
          fmt::format("{}:{}: {}: unknown key; expected [[axis]], [reference], [chaos], cost or max_error",
                      file, line_of(v), key));
    }
  }
  if (const auto* m = root.get("max_error")) {
    const auto x = m->value<double>();
    if (!x || !(*x > 0.0)) {
      throw InputError(
          fmt::format("{}:{}: max_error: expected a number > 0 (RMS ln E_T)", file, line_of(*m)));
    }
    g.max_error = *x;
  }
  if (const auto* c = root.get("cost")) g.cost = parse_cost(*c, file);
  if (const auto* axes = root.get("axis")) {
    const auto* arr = axes->as_array();
    if (arr == nullptr || !arr->is_array_of_tables()) {
      throw InputError(fmt::format("{}:{}: axis: expected [[axis]] tables", file, line_of(*axes)));
    }
    for (const auto& node : *arr) {
      const auto& t = *node.as_table();
      SweepAxis a;
      a.line = line_of(t);
      for (auto&& [k, v] : t) {
        const std::string key(k.str());
        if (key != "key" && key != "name" && key != "values" && key != "labels") {
          throw InputError(fmt::format("{}:{}: axis.{}: unknown key; expected key or name, values, labels",
                                       file, line_of(v), key));
        }
      }
      const auto* values = t.get_as<toml::array>("values");
      if (values == nullptr || values->empty()) {
        throw InputError(
            fmt::format("{}:{}: axis.values: missing or empty; expected a list of values", file, a.line));
      }
      if (const auto* key = t.get_as<std::string>("key")) {
        a.name = key->get();
        if (a.name.empty()) throw InputError(fmt::format("{}:{}: axis.key: empty", file, line_of(*key)));
        for (const auto& v : *values) {
          if (v.is_table()) {
            throw InputError(fmt::format(
                "{}:{}: axis.values: a table for key {}; tables of overrides need `name` instead of `key`",
                file, line_of(v), a.name));
          }
          a.values.push_back({{a.name, toml_value_text(v), line_of(v)}});
          a.labels.push_back(toml_value_text(v));
        }
      } else if (const auto* name = t.get_as<std::string>("name")) {
        a.name = name->get();
        for (const auto& v : *values) {
          const auto* tab = v.as_table();
          if (tab == nullptr) {
            throw InputError(
                fmt::format("{}:{}: axis.values: expected tables of overrides, e.g. {{ \"model.mu\" = 0.0 }}",
                            file, line_of(v)));
          }
          std::vector<SweepSetting> s;
          flatten(*tab, "", s, file);
          for (auto& x : s)
            if (x.line == 0) x.line = line_of(v);
          a.labels.push_back(s.empty() ? "none" : settings_label(s));
          a.values.push_back(std::move(s));
        }
      } else {
        throw InputError(fmt::format(
            "{}:{}: axis: expected key = \"case.key\" (values: its values) or name = \"...\" (values: tables "
            "of overrides)",
            file, a.line));
      }
      if (const auto* labels = t.get_as<toml::array>("labels")) {
        if (labels->size() != a.values.size()) {
          throw InputError(fmt::format("{}:{}: axis.labels: {} labels for {} values", file, line_of(*labels),
                                       labels->size(), a.values.size()));
        }
        for (std::size_t i = 0; i < labels->size(); ++i) {
          const auto* s = labels->get(i)->as_string();
          if (s == nullptr)
            throw InputError(fmt::format("{}:{}: axis.labels: expected strings", file, line_of(*labels)));
          a.labels[i] = s->get();
        }
      }
      g.axes.push_back(std::move(a));
    }
  }
  if (g.axes.empty()) throw InputError(fmt::format("{}: no [[axis]]: a grid needs at least one axis", file));
  const auto* ref = root.get_as<toml::table>("reference");
  if (ref == nullptr) {
    throw InputError(fmt::format(
        "{}: [reference]: missing; expected the most accurate setting, e.g. \"run.integrator\" = \"gear5\"",
        file));
  }
  flatten(*ref, "", g.reference, file);
  if (const auto* chaos = root.get("chaos")) {
    const auto* t = chaos->as_table();
    if (t == nullptr) throw InputError(fmt::format("{}:{}: chaos: expected a table", file, line_of(*chaos)));
    for (auto&& [k, v] : *t) {
      const std::string key(k.str());
      if (key == "members") {
        const auto* n = v.as_integer();
        if (n == nullptr || n->get() < 0 || n->get() > 64) {
          throw InputError(
              fmt::format("{}:{}: chaos.members: expected a whole number in [0, 64]", file, line_of(v)));
        }
        g.chaos_members = static_cast<int>(n->get());
      } else if (key == "perturbation") {
        const auto x = v.value<double>();
        if (!x || !(*x > 0.0) || !(*x < 1e-2)) {
          throw InputError(
              fmt::format("{}:{}: chaos.perturbation: expected a number in (0, 0.01)", file, line_of(v)));
        }
        g.chaos_perturbation = *x;
      } else {
        throw InputError(fmt::format("{}:{}: chaos.{}: unknown key; expected members, perturbation", file,
                                     line_of(v), key));
      }
    }
  }
  return g;
}

SweepGrid load_grid(const fs::path& file) {
  std::ifstream in(file);
  if (!in) throw InputError(fmt::format("{}: cannot read the grid file", file.string()));
  std::stringstream ss;
  ss << in.rdbuf();
  return parse_grid(ss.str(), file);
}

std::string default_grid_text(const core::Case& c) {
  if (c.is_pairs()) {
    return R"grid(# The default grid of a pair case: each collision is short, so the grid is wide. The cost is counted in
# particle-steps: a pair case's wall time is mostly the process's start-up.
cost = "particle_steps"
[[axis]]
key = "run.integrator"
values = ["verlet", "gear5", "symplectic_euler"]
[[axis]]
key = "run.steps_per_contact"
values = [200.0, 100.0, 50.0, 25.0]
[[axis]]
key = "model.law"
values = ["hertz_viscoelastic", "linear_dashpot"]
[[axis]]
name = "reduction"
labels = ["full model", "no friction"]
values = [{}, { "model.mu" = 0.0 }]
[reference]
"run.integrator" = "gear5"
"run.steps_per_contact" = 3200.0
[chaos]
members = 4
)grid";
  }
  if (c.is_experiment()) {
    return R"grid(# The default grid of an experiment case: every point films and measures its model, so it is small.
# At the CI variant's 50 steps per contact the friction branch's stability bound sets the step: a shorter
# contact resolution pays only without friction.
cost = "particle_steps"
[[axis]]
key = "run.integrator"
values = ["verlet", "symplectic_euler"]
[[axis]]
name = "model"
labels = ["the paper's law", "no friction, t_c/25"]
values = [{}, { "model.mu" = 0.0, "run.steps_per_contact" = 25.0 }]
[reference]
"run.integrator" = "gear5"
"run.steps_per_contact" = 200.0
[chaos]
members = 3
)grid";
  }
  // Softer contacts need generated clusters in reduced units (speed_scale, expand_speed_scale).
  const bool soft =
      c.initial.source == core::InitialSource::clusters && c.units.system == core::Units::System::reduced;
  return std::string(
             R"grid(# The default grid of a scene (clusters, a jamming front). gear5 is the reference only: its step costs 3-4
# verlet steps (jamming_circle ci, t_c/200: 152 s against 40 s), so it is never the cheapest.
cost = "particle_steps"
[[axis]]
key = "run.integrator"
values = ["verlet", "symplectic_euler"]
[[axis]]
key = "run.steps_per_contact"
values = [200.0, 100.0, 50.0, 25.0]
[[axis]]
name = "model"
)grid") +
         (soft
              ? R"grid(labels = ["the paper's law", "linear spring-dashpot", "no friction", "softer contacts (4 v0)"]
values = [{}, { "model.law" = "linear_dashpot" }, { "model.mu" = 0.0 }, { speed_scale = 4.0 }]
)grid"
              : R"grid(labels = ["the paper's law", "linear spring-dashpot", "no friction"]
values = [{}, { "model.law" = "linear_dashpot" }, { "model.mu" = 0.0 }]
)grid") +
         R"grid([reference]
"run.integrator" = "gear5"
"run.steps_per_contact" = 400.0
[chaos]
members = 3
)grid";
}

SweepGrid default_grid(const core::Case& c) {
  auto g = parse_grid(default_grid_text(c), "(default grid)");
  g.file.clear();
  g.kind = c.is_pairs() ? "pairs" : c.is_experiment() ? "experiment" : "plain";
  return g;
}

std::vector<SweepSetting> chaos_settings(const core::Case& c, int k, double size) {
  const double f = 1.0 + static_cast<double>(k) * size;
  if (c.is_pairs()) {
    const double to_file = c.units.system == core::Units::System::physical ? c.units.sound_speed_cm_s : 1.0;
    return {{"pairs.speed", fmt::format("[{}, {}]", number_text(c.pairs.speed_lo * to_file * f),
                                        number_text(c.pairs.speed_hi * to_file * f))}};
  }
  if (c.is_experiment()) {
    const double to_file = c.units.system == core::Units::System::physical ? c.units.sigma_cm : 1.0;
    return {{"experiment.plate_origin",
             fmt::format("[{}, {}]",
                         number_text((c.experiment.plate_origin_x + static_cast<double>(k) * size) * to_file),
                         number_text(c.experiment.plate_origin_y * to_file))}};
  }
  if (c.initial.source == core::InitialSource::clusters) {
    const auto& cl = c.initial.clusters;
    if (cl.packing == core::Packing::hex_expanded) {
      if (cl.jitter > 0.0) return {{"initial.clusters.jitter", number_text(cl.jitter * f)}};
      // The jitter is a fraction of half the gap between lattice neighbours: `size` sigma at most.
      const double half_gap =
          std::sqrt(0.9068996821171089 / cl.phi0) - 1.0;  // (d - 2) / 2, d = 2 sqrt(phi_hex/phi0)
      return {{"initial.clusters.jitter", number_text(size / std::max(half_gap, 1e-6))},
              {"initial.clusters.seed", fmt::format("{}", cl.seed + static_cast<std::uint64_t>(k))}};
    }
    // Other packings draw the sites from the seed: scale the speed instead.
    const double to_file = c.units.system == core::Units::System::physical ? c.units.sound_speed_cm_s : 1.0;
    return {{"initial.clusters.v0", number_text(cl.v0 * to_file * f)}};
  }
  return {};
}

std::vector<std::size_t> pareto_front(const std::vector<double>& cost, const std::vector<double>& error) {
  std::vector<std::size_t> front;
  const std::size_t n = std::min(cost.size(), error.size());
  for (std::size_t i = 0; i < n; ++i) {
    if (!std::isfinite(cost[i]) || !std::isfinite(error[i])) continue;
    bool dominated = false;
    for (std::size_t j = 0; j < n && !dominated; ++j) {
      if (j == i || !std::isfinite(cost[j]) || !std::isfinite(error[j])) continue;
      dominated = cost[j] <= cost[i] && error[j] <= error[i] && (cost[j] < cost[i] || error[j] < error[i]);
    }
    if (!dominated) front.push_back(i);
  }
  std::sort(front.begin(), front.end(),
            [&](std::size_t a, std::size_t b) { return cost[a] < cost[b] || (cost[a] == cost[b] && a < b); });
  return front;
}

// ---- the sweep --------------------------------------------------------------------------------------------

namespace {

// The grid's points (Cartesian product, first axis slowest), then the default, the reference and the chaos
// members; points whose resolved case is the same share one run (the first role is kept, the later ones
// point at it through `alias`).
struct Plan {
  std::vector<Planned> points;
  std::size_t reference = 0, default_point = 0;
  std::vector<std::size_t> chaos;  // the reference first
};

// `speed_scale = s` (softer contacts: a lower c/v0): the clusters' speed times s and the run's clock (t_end,
// observe_interval, frame_interval) divided by s, so that the scene runs to the same v0 t. Hertz contacts
// then last (c/v0)^(1/5) longer relative to the scene's time: the run takes about s^(-4/5) of the steps.
// Only for generated clusters in reduced units (a measured or physical scene has its speeds and clock).
std::vector<SweepSetting> expand_speed_scale(const std::vector<SweepSetting>& in, const core::Case& base,
                                             const SweepGrid& g) {
  std::vector<SweepSetting> out;
  for (const auto& x : in) {
    if (x.key != "speed_scale") {
      out.push_back(x);
      continue;
    }
    const std::string where =
        g.file.empty() ? "(default grid)" : fmt::format("{}:{}", g.file.string(), x.line);
    double scale = 0.0;
    try {
      scale = std::stod(x.value);
    } catch (const std::exception&) {
      scale = 0.0;
    }
    if (!(scale > 0.0) || !std::isfinite(scale))
      throw InputError(fmt::format("{}: speed_scale = {}: expected a number > 0", where, x.value));
    if (base.initial.source != core::InitialSource::clusters ||
        base.units.system != core::Units::System::reduced) {
      throw InputError(fmt::format(
          "{}: speed_scale: only for generated clusters in reduced units ({} is neither or not both)", where,
          base.file.string()));
    }
    out.push_back({"initial.clusters.v0", number_text(base.initial.clusters.v0 * scale), x.line});
    out.push_back({"run.t_end", number_text(base.run.t_end / scale), x.line});
    if (base.run.observe_interval > 0.0)
      out.push_back({"run.observe_interval", number_text(base.run.observe_interval / scale), x.line});
    if (base.run.frame_interval > 0.0)
      out.push_back({"run.frame_interval", number_text(base.run.frame_interval / scale), x.line});
  }
  return out;
}

Plan plan_sweep(const SweepOptions& o, const SweepGrid& g, const core::Case& base,
                const std::string& exe_hash) {
  Plan plan;
  std::map<std::string, std::size_t> by_id;
  const auto add = [&](std::vector<SweepSetting> settings, const std::string& role) -> std::size_t {
    double time_scale = 1.0;
    for (const auto& x : settings)
      if (x.key == "speed_scale") time_scale *= std::stod(x.value);
    settings = expand_speed_scale(settings, base, g);
    core::CaseOptions co;
    co.variant = o.variant;
    co.fallback_to_full = true;
    co.set = set_args(settings);
    core::Case c;
    try {
      c = core::load_case(o.case_file, co);
    } catch (const InputError& e) {
      // Name the grid's line of the setting the case refused (the first one the message names).
      const SweepSetting* culprit = nullptr;
      for (const auto& s : settings)
        if (culprit == nullptr && std::string_view(e.what()).find(s.key) != std::string_view::npos)
          culprit = &s;
      const std::string where = g.file.empty()
                                    ? "(default grid)"
                                    : fmt::format("{}:{}", g.file.string(), culprit ? culprit->line : 0);
      throw InputError(
          fmt::format("{}: {}: {}", where, culprit ? culprit->key : settings_label(settings), e.what()));
    }
    std::string text = c.resolved_toml();
    if (c.initial.source == core::InitialSource::csv) text += file_text(c.initial.csv_file);
    const std::string id = compare::fingerprint(text);
    if (const auto it = by_id.find(id); it != by_id.end()) return it->second;
    Planned p;
    p.point.id = id;
    p.point.role = role;
    p.point.settings = std::move(settings);
    p.point.label = settings_label(p.point.settings);
    p.point.integrator = std::string(core::to_string(c.run.integrator));
    p.point.law = c.model.law;
    p.point.method = p.point.integrator + " / " + p.point.law;
    p.point.time_scale = time_scale;
    p.key = fmt::format("case {} code {}", id, exe_hash);
    p.c = std::move(c);
    plan.points.push_back(std::move(p));
    by_id[id] = plan.points.size() - 1;
    return plan.points.size() - 1;
  };
  // Cartesian product.
  std::vector<std::size_t> idx(g.axes.size(), 0);
  for (bool more = true; more;) {
    std::vector<SweepSetting> s;
    for (std::size_t a = 0; a < g.axes.size(); ++a) {
      const auto& v = g.axes[a].values[idx[a]];
      s.insert(s.end(), v.begin(), v.end());
    }
    add(std::move(s), "grid");
    more = false;
    for (std::size_t a = g.axes.size(); a-- > 0;) {
      if (++idx[a] < g.axes[a].values.size()) {
        more = true;
        break;
      }
      idx[a] = 0;
    }
  }
  plan.default_point = add({}, "default");
  plan.reference = add(g.reference, "reference");
  plan.chaos.push_back(plan.reference);
  const core::Case& ref_case = plan.points[plan.reference].c;
  for (int k = 1; k < g.chaos_members; ++k) {
    auto extra = chaos_settings(ref_case, k, g.chaos_perturbation);
    if (extra.empty()) break;
    auto s = g.reference;
    s.insert(s.end(), extra.begin(), extra.end());
    const std::size_t before = plan.points.size();
    const std::size_t i = add(std::move(s), "chaos");
    if (plan.points.size() == before) break;  // the perturbation changed nothing
    plan.chaos.push_back(i);
  }
  return plan;
}

// Runs the points not done yet, `jobs` at a time; records each finished one's point.json.
bool run_points(const SweepOptions& o, std::vector<Planned>& pts, int jobs) {
  const auto say = [&o](const std::string& s) {
    if (o.progress) o.progress(s);
  };
  std::vector<std::size_t> todo;
  for (std::size_t i = 0; i < pts.size(); ++i) {
    auto& p = pts[i];
    const fs::path dir = o.out / "points" / p.point.id;
    if (const auto m = read_measured(dir / "point.json");
        m && m->key == p.key && m->exit_status != 130 && m->exit_status < 128) {
      p.point.reused = true;
      continue;
    }
    todo.push_back(i);
  }
  const std::size_t total = todo.size();
  if (total < pts.size())
    say(fmt::format("{} of {} points done by an earlier sweep into {}: reused", pts.size() - total,
                    pts.size(), o.out.string()));
  PoolOptions pool;
  pool.jobs = jobs;
  pool.stop = o.stop;
  // An experiment's first point makes the apparatus's film (DIR/points/films/, shared by every point): it
  // runs alone, so that the others find the film instead of each rendering it at once.
  pool.first_alone = !pts.empty() && pts.front().c.is_experiment();
  std::size_t next = 0, done = 0;
  double finished_s = 0.0;
  return run_pool(
      pool,
      [&]() -> std::optional<Command> {
        if (next == total) return std::nullopt;
        const std::size_t i = todo[next++];
        const auto& p = pts[i];
        const fs::path dir = o.out / "points" / p.point.id;
        fs::create_directories(dir);
        fs::remove(dir / "point.json");
        fs::remove(dir / "scorecard.json");
        std::vector<std::string> argv = {
            o.executable.string(), "pipeline", o.case_file.string(), "--out",     dir.string(),
            "--variant",           o.variant,  "--fallback-to-full", "--threads", "1"};
        for (const auto& s : set_args(p.point.settings)) {
          argv.push_back("--set");
          argv.push_back(s);
        }
        return Command{std::move(argv), dir / "log.txt", p.point.label, i};
      },
      [&](const Command& command, const Outcome& out) {
        ++done;
        auto& p = pts[command.tag];
        const fs::path dir = o.out / "points" / p.point.id;
        Measured m;
        m.key = p.key;
        m.exit_status = out.exit_status;
        m.wall_time_s = out.wall_time_s;
        m.peak_rss_mb = out.peak_rss_mb;
        finished_s += m.wall_time_s;
        remove_films(dir);
        const bool stopping = o.stop != nullptr && o.stop->load();
        if (m.exit_status == 130 || (stopping && m.exit_status >= 128)) return;  // interrupted: not a result
        write_measured(dir / "point.json", m);
        const double eta = finished_s / static_cast<double>(done) * static_cast<double>(total - done) /
                           static_cast<double>(std::max(1, jobs));
        say(fmt::format(
            "[{}/{}] {} {}: {} in {:.1f} s, {:.0f} MiB{}", done, total, p.point.role, p.point.label,
            m.exit_status == 0   ? "ok"
            : m.exit_status == 1 ? "a target failed"
                                 : fmt::format("FAILED (exit status {})", m.exit_status),
            m.wall_time_s, m.peak_rss_mb, done < total ? fmt::format(", ETA {:.0f} s", eta) : ""));
      });
}

// Reads a finished point's folder: cost, scorecard, the run itself (for the error); NaN fields when absent.
void measure_point(const fs::path& dir, Planned& p, std::optional<compare::RunData>& run,
                   std::optional<compare::CaseScore>& score) {
  auto& pt = p.point;
  const auto m = read_measured(dir / "point.json");
  if (!m) return;
  pt.ran = true;
  pt.exit_status = m->exit_status;
  pt.wall_time_s = m->wall_time_s;
  pt.peak_rss_mb = m->peak_rss_mb;
  pt.failed = !(m->exit_status == 0 || m->exit_status == 1);
  if (pt.failed) {
    pt.failure = log_tail(dir / "log.txt", 2);
    return;
  }
  try {
    auto card = compare::read_scorecard(dir / "scorecard.json");
    if (card.cases.size() == 1) {
      score = std::move(card.cases.front());
      const auto st = score->stage_s.find("run");
      pt.run_time_s = st != score->stage_s.end() ? st->second : sweep_nan;
    }
    run = compare::load_run(dir);
    if (p.c.is_pairs()) std::tie(pt.particle_steps, pt.dt) = pair_particle_steps(p.c);
    std::vector<const compare::RunData*> sims;
    simulations(*run, sims);
    if (!sims.empty()) {
      double ps = 0.0;
      for (const auto* s : sims)
        ps += static_cast<double>(s->sim->radius.size()) * last_step(s->dir / "observables.csv");
      pt.particle_steps = ps;
      pt.dt = scored_run(*run).sim ? scored_run(*run).sim->dt : sweep_nan;
    }
  } catch (const Error& e) {
    pt.failed = true;
    pt.failure = fmt::format("its folder cannot be read: {}", e.what());
  }
}

}  // namespace

SweepResult run_sweep(const SweepOptions& o) {
  const auto start = sweep_clock::now();
  core::CaseOptions co;
  co.variant = o.variant;
  co.fallback_to_full = true;
  SweepResult r;
  r.c = core::load_case(o.case_file, co);
  compare::check_targets(r.c);
  r.grid = o.grid_file ? load_grid(*o.grid_file) : default_grid(r.c);
  const std::string exe_hash = compare::fingerprint(file_text(o.executable));
  Plan plan = plan_sweep(o, r.grid, r.c, exe_hash);
  const int jobs = std::max(1, o.jobs);
  if (o.progress) {
    const auto count = [&plan](const char* role) {
      return std::count_if(plan.points.begin(), plan.points.end(),
                           [role](const Planned& p) { return p.point.role == role; });
    };
    o.progress(
        fmt::format("sweep of {} ({}): {} runs ({} grid settings, {} default, {} reference, {} chaos "
                    "members; a setting that resolves to an earlier one's case runs once), {} at a time",
                    r.c.name, r.c.variant, plan.points.size(), count("grid"), count("default"),
                    count("reference"), count("chaos"), jobs));
  }
  fs::create_directories(o.out / "points");
  r.interrupted = run_points(o, plan.points, jobs);

  // Measure every point, then compare with the reference.
  std::vector<std::optional<compare::RunData>> runs(plan.points.size());
  std::vector<std::optional<compare::CaseScore>> scores(plan.points.size());
  for (std::size_t i = 0; i < plan.points.size(); ++i)
    measure_point(o.out / "points" / plan.points[i].point.id, plan.points[i], runs[i], scores[i]);
  const std::size_t ref = plan.reference;
  const fs::path ref_dir = o.out / "points" / plan.points[ref].point.id;
  const bool have_ref = runs[ref].has_value();
  for (std::size_t i = 0; i < plan.points.size(); ++i) {
    auto& pt = plan.points[i].point;
    if (!runs[i] || !have_ref) continue;
    std::string why;
    pt.error = log_energy_error(r.c, *runs[i], *runs[ref], ref_dir, why,
                                pt.time_scale / plan.points[ref].point.time_scale);
    if (!why.empty()) pt.failure = "error against the reference: " + why;
    if (scores[i] && scores[ref]) {
      pt.targets_kept = true;
      pt.gate_ok = true;
      for (const auto& ts : scores[i]->targets) {
        TargetChange tc;
        tc.index = ts.target.index;
        tc.metric = ts.target.metric;
        tc.status = std::string(compare::to_string(ts.score.status));
        tc.value = ts.score.measured.value;
        tc.scale = target_scale(ts.target);
        const auto rt = std::find_if(
            scores[ref]->targets.begin(), scores[ref]->targets.end(), [&ts](const compare::TargetScore& x) {
              return x.target.index == ts.target.index && x.target.metric == ts.target.metric;
            });
        if (rt != scores[ref]->targets.end()) {
          tc.reference_status = std::string(compare::to_string(rt->score.status));
          tc.reference_value = rt->score.measured.value;
          tc.change = (tc.value - tc.reference_value) / tc.scale;
        }
        if (tc.status != tc.reference_status) pt.targets_kept = false;
        const auto s = ts.score.status;
        if (s == compare::Status::fail || s == compare::Status::unexpected_pass ||
            s == compare::Status::error)
          pt.gate_ok = false;
        pt.targets.push_back(std::move(tc));
      }
      if (scores[i]->targets.size() != scores[ref]->targets.size()) pt.targets_kept = false;
    }
  }
  // The chaos floor: the mean RMS ln E_T over the pairs of ensemble members.
  if (plan.chaos.size() >= 2) {
    for (std::size_t a = 0; a < plan.chaos.size(); ++a) {
      for (std::size_t b = a + 1; b < plan.chaos.size(); ++b) {
        const std::size_t i = plan.chaos[a], j = plan.chaos[b];
        if (!runs[i] || !runs[j]) continue;
        std::string why;
        const double e =
            log_energy_error(r.c, *runs[j], *runs[i], o.out / "points" / plan.points[i].point.id, why);
        if (std::isfinite(e)) r.chaos_pairs.push_back(e);
      }
    }
    if (!r.chaos_pairs.empty()) {
      double s = 0.0;
      for (const double e : r.chaos_pairs)
        s += e;
      r.chaos_floor = s / static_cast<double>(r.chaos_pairs.size());
    }
  }
  // The front over the grid, default and reference points, errors below the floor counted as the floor.
  std::vector<std::size_t> candidates;
  std::vector<double> cost, err;
  for (std::size_t i = 0; i < plan.points.size(); ++i) {
    auto& pt = plan.points[i].point;
    if (pt.role == "chaos" || !pt.ran || pt.failed) continue;
    pt.below_floor = std::isfinite(r.chaos_floor) && pt.error < r.chaos_floor;
    candidates.push_back(i);
    cost.push_back(pt.cost(r.grid.cost));
    err.push_back(std::isfinite(r.chaos_floor) ? std::max(pt.error, r.chaos_floor) : pt.error);
  }
  for (const std::size_t k : pareto_front(cost, err))
    plan.points[candidates[k]].point.pareto = true;
  for (std::size_t k = 0; k < candidates.size(); ++k) {
    const auto& pt = plan.points[candidates[k]].point;
    if (!pt.targets_kept || !std::isfinite(cost[k])) continue;
    if (r.grid.max_error && !(pt.error <= *r.grid.max_error)) continue;
    // Ties in cost go to the smaller error.
    const auto& best = r.cheapest ? plan.points[*r.cheapest].point : pt;
    const double best_cost = best.cost(r.grid.cost);
    if (!r.cheapest || cost[k] < best_cost || (cost[k] == best_cost && pt.error < best.error))
      r.cheapest = candidates[k];
  }
  for (auto& p : plan.points)
    r.points.push_back(std::move(p.point));
  r.reference = plan.reference;
  r.default_point = plan.default_point;
  if (r.cheapest) {
    const auto& d = r.points[r.default_point];
    const auto& c = r.points[*r.cheapest];
    r.speedup = d.cost(r.grid.cost) / c.cost(r.grid.cost);
    r.speedup_particle_steps = d.particle_steps / c.particle_steps;
  }
  r.wall_time_s = seconds_since(start);
  core::write_text_atomically(o.out / "sweep.json", to_json(r).dump(2) + "\n");
  return r;
}

nlohmann::json to_json(const SweepResult& r) {
  nlohmann::json axes = nlohmann::json::array();
  for (const auto& a : r.grid.axes)
    axes.push_back({{"name", a.name}, {"labels", a.labels}});
  nlohmann::json ref = nlohmann::json::object();
  for (const auto& s : r.grid.reference)
    ref[s.key] = s.value;
  nlohmann::json points = nlohmann::json::array();
  for (const auto& p : r.points) {
    nlohmann::json settings = nlohmann::json::object();
    for (const auto& s : p.settings)
      settings[s.key] = s.value;
    nlohmann::json targets = nlohmann::json::array();
    for (const auto& t : p.targets) {
      targets.push_back({{"index", t.index + 1},
                         {"metric", t.metric},
                         {"status", t.status},
                         {"reference_status", t.reference_status},
                         {"value", num(t.value)},
                         {"reference_value", num(t.reference_value)},
                         {"scale", num(t.scale)},
                         {"change", num(t.change)}});
    }
    points.push_back({{"id", p.id},
                      {"role", p.role},
                      {"settings", settings},
                      {"label", p.label},
                      {"method", p.method},
                      {"integrator", p.integrator},
                      {"law", p.law},
                      {"dt", num(p.dt)},
                      {"time_scale", p.time_scale},
                      {"ran", p.ran},
                      {"reused", p.reused},
                      {"exit_status", p.exit_status},
                      {"failed", p.failed},
                      {"failure", p.failure},
                      {"wall_time_s", num(p.wall_time_s)},
                      {"run_time_s", num(p.run_time_s)},
                      {"particle_steps", num(p.particle_steps)},
                      {"peak_rss_mb", num(p.peak_rss_mb)},
                      {"cost", num(p.cost(r.grid.cost))},
                      {"error", num(p.error)},
                      {"below_floor", p.below_floor},
                      {"targets_kept", p.targets_kept},
                      {"gate_ok", p.gate_ok},
                      {"pareto", p.pareto},
                      {"targets", targets}});
  }
  nlohmann::json j = {
      {"schema", "granbench-sweep/1"},
      {"case", r.c.name},
      {"case_file", r.c.file.string()},
      {"variant", r.c.variant},
      {"grid", {{"file", r.grid.file.string()}, {"kind", r.grid.kind}, {"axes", axes}, {"reference", ref}}},
      {"cost", std::string(to_string(r.grid.cost))},
      {"max_error", r.grid.max_error ? nlohmann::json(*r.grid.max_error) : nlohmann::json(nullptr)},
      {"chaos",
       {{"members", r.grid.chaos_members},
        {"perturbation", r.grid.chaos_perturbation},
        {"floor", num(r.chaos_floor)},
        {"pairs", r.chaos_pairs}}},
      {"reference", r.points.empty() ? "" : r.points[r.reference].id},
      {"default", r.points.empty() ? "" : r.points[r.default_point].id},
      {"cheapest", r.cheapest ? nlohmann::json(r.points[*r.cheapest].id) : nlohmann::json(nullptr)},
      {"speedup", num(r.speedup)},
      {"speedup_particle_steps", num(r.speedup_particle_steps)},
      {"interrupted", r.interrupted},
      {"wall_time_s", r.wall_time_s},
      {"points", points}};
  return j;
}

std::string variant_toml(const SweepPoint& p, const std::string& why) {
  // Group the dotted keys by their table: run.integrator -> [variants.cheapest.run] integrator = ...
  std::map<std::string, std::vector<std::pair<std::string, std::string>>> tables;
  for (const auto& s : p.settings) {
    const auto dot = s.key.rfind('.');
    tables[dot == std::string::npos ? "" : s.key.substr(0, dot)].emplace_back(
        dot == std::string::npos ? s.key : s.key.substr(dot + 1), s.value);
  }
  std::string out = "[variants.cheapest]\nwhy = \"\"\"" + why + "\"\"\"\n";
  if (const auto it = tables.find(""); it != tables.end())
    for (const auto& [k, v] : it->second)
      out += k + " = " + v + "\n";
  for (const auto& [t, kv] : tables) {
    if (t.empty()) continue;
    out += "[variants.cheapest." + t + "]\n";
    for (const auto& [k, v] : kv)
      out += k + " = " + v + "\n";
  }
  return out;
}

std::string sweep_summary(const SweepResult& r) {
  std::string s;
  const auto unit = r.grid.cost == SweepCost::particle_steps ? "particle-steps" : "s";
  const std::size_t ran = static_cast<std::size_t>(
      std::count_if(r.points.begin(), r.points.end(), [](const SweepPoint& p) { return p.ran; }));
  const std::size_t failed = static_cast<std::size_t>(
      std::count_if(r.points.begin(), r.points.end(), [](const SweepPoint& p) { return p.failed; }));
  s += fmt::format("sweep of {} ({}): {} of {} points done, {} failed{}\n", r.c.name, r.c.variant, ran,
                   r.points.size(), failed, r.interrupted ? " (interrupted)" : "");
  if (r.points.empty()) return s;
  const auto& ref = r.points[r.reference];
  s += fmt::format("reference: {} (cost {} {})\n", ref.label, json_number_or_null_text(ref.cost(r.grid.cost)),
                   unit);
  s += fmt::format("chaos floor: RMS ln E_T {} ({} pairs of {} members)\n",
                   json_number_or_null_text(r.chaos_floor), r.chaos_pairs.size(), r.grid.chaos_members);
  const auto& d = r.points[r.default_point];
  s += fmt::format("default: {} — cost {} {}, error {}{}\n", d.label,
                   json_number_or_null_text(d.cost(r.grid.cost)), unit, json_number_or_null_text(d.error),
                   d.targets_kept ? ", every target keeps its status" : "");
  if (!r.cheapest) {
    s += fmt::format("cheapest passing setting: none (no point keeps every target's status{})\n",
                     r.grid.max_error ? fmt::format(" within max_error = {}", *r.grid.max_error) : "");
    return s;
  }
  const auto& c = r.points[*r.cheapest];
  s += fmt::format(
      "cheapest passing setting: {}\n  cost {} {} ({} particle-steps), error {}{}; speed-up over the default "
      "{}x ({}x in particle-steps)\n",
      c.label, json_number_or_null_text(c.cost(r.grid.cost)), unit,
      json_number_or_null_text(c.particle_steps), json_number_or_null_text(c.error),
      c.below_floor ? " (below the chaos floor)" : "", json_number_or_null_text(r.speedup),
      json_number_or_null_text(r.speedup_particle_steps));
  s += "  as overrides:";
  for (const auto& x : c.settings)
    s += fmt::format(" --set '{}={}'", x.key, x.value);
  s += "\n  in the case file (over the case as written" +
       std::string(r.c.variant == "full" ? "" : "; the sweep ran variant " + r.c.variant + ", add its keys") +
       "):\n";
  s += variant_toml(c, fmt::format("the cheapest setting of `granbench sweep` that keeps every target's "
                                   "status ({}x faster than the default)",
                                   json_number_or_null_text(r.speedup)));
  return s;
}

}  // namespace gb::pipeline
