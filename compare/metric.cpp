// SPDX-License-Identifier: MIT
#include "compare/metric.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <filesystem>
#include <fstream>
#include <set>

#include "core/error.hpp"
#include "core/strings.hpp"

namespace gb::compare {

namespace {

// The keys every target has (core/target.hpp); a metric's own keys come on top.
constexpr std::string_view common_keys[] = {"metric", "source", "expected", "tolerance", "baseline_tolerance",
                                            "expect", "reason", "units",    "variants",  "index"};

std::vector<MetricInfo> gather() {
  std::vector<MetricInfo> all;
  for (auto family : {energy_metrics, velocity_metrics, conservation_metrics, front_metrics}) {
    for (auto& m : family())
      all.push_back(std::move(m));
  }
  std::set<std::string> names;
  for (const auto& m : all)
    GB_ASSERT(names.insert(m.name).second, "metric '{}' registered twice", m.name);
  return all;
}

std::string where(const core::TargetSpec& t, const std::string& file, int line) {
  return line > 0 ? fmt::format("{}:{}: {}", file, line, t.label()) : fmt::format("{}: {}", file, t.label());
}

}  // namespace

std::optional<double> MetricArgs::number(const std::string& key) const {
  const auto it = numbers_.find(key);
  if (it == numbers_.end()) return std::nullopt;
  return it->second;
}

std::optional<fits::Window> MetricArgs::range(const std::string& key) const {
  const auto it = ranges_.find(key);
  if (it == ranges_.end()) return std::nullopt;
  return it->second;
}

std::string MetricArgs::text(const std::string& key) const {
  const auto it = texts_.find(key);
  GB_ASSERT(it != texts_.end(), "text key '{}' not declared by the metric", key);
  return it->second;
}

KeySpec reference_side_key() {
  KeySpec k;
  k.name = "reference_side";
  k.kind = KeyKind::text;
  k.doc = "an experiment case's side to compare with (\"experiment\", \"model\", ...), in place of reference";
  return k;
}

KeySpec reference_source_key() {
  KeySpec k;
  k.name = "reference_source";
  k.kind = KeyKind::text;
  k.doc = "the other run's source: \"same\" as the target's, \"piv\" or \"simulation\"";
  k.choices = {"same", "piv", "simulation"};
  return k;
}

core::TargetSpec reference_target(const MetricArgs& args) {
  if (!args.text("reference_side").empty()) {
    throw InputError(
        fmt::format("{}: reference_side = \"{}\" names a side of an experiment case, and this "
                    "case has no sides",
                    args.target().label(), args.text("reference_side")));
  }
  core::TargetSpec t = args.target();
  const std::string source = args.text("reference_source");
  if (source == "piv") t.source = core::TargetSource::piv;
  if (source == "simulation") t.source = core::TargetSource::simulation;
  return t;
}

const std::vector<MetricInfo>& all_metrics() {
  static const std::vector<MetricInfo> metrics = gather();
  return metrics;
}

const MetricInfo& metric_of(const core::TargetSpec& target, const std::string& case_file) {
  const auto& all = all_metrics();
  const auto it =
      std::find_if(all.begin(), all.end(), [&](const MetricInfo& m) { return m.name == target.metric; });
  if (it == all.end()) {
    std::vector<std::string_view> names;
    for (const auto& m : all)
      names.emplace_back(m.name);
    throw InputError(fmt::format("{}: metric = \"{}\": unknown metric{}; known metrics (docs/compare.md): {}",
                                 where(target, case_file, target.line), target.metric,
                                 core::did_you_mean(target.metric, names), core::quoted_list(names)));
  }
  return *it;
}

MetricArgs check_target(const core::TargetSpec& target, const std::string& case_file) {
  const MetricInfo& m = metric_of(target, case_file);
  if (std::find(m.sources.begin(), m.sources.end(), target.source) == m.sources.end()) {
    std::vector<std::string_view> names;
    for (const auto s : m.sources)
      names.push_back(core::to_string(s));
    throw InputError(fmt::format("{}: source = \"{}\": this metric reads {}",
                                 where(target, case_file, target.line), core::to_string(target.source),
                                 core::quoted_list(names)));
  }
  std::map<std::string, double> numbers;
  std::map<std::string, fits::Window> ranges;
  std::map<std::string, std::string> texts;
  for (const auto& [key, tk] : target.keys) {
    const auto spec =
        std::find_if(m.keys.begin(), m.keys.end(), [&key = key](const KeySpec& k) { return k.name == key; });
    if (spec == m.keys.end()) {
      std::vector<std::string_view> known(std::begin(common_keys), std::end(common_keys));
      for (const auto& k : m.keys)
        known.emplace_back(k.name);
      throw InputError(fmt::format("{}: {}: unknown key{}; known keys of a {} target: {}",
                                   where(target, case_file, tk.line), key, core::did_you_mean(key, known),
                                   m.name, core::quoted_list(known)));
    }
    const auto bad = [&](std::string_view what) {
      return InputError(
          fmt::format("{}: {}: {} ({})", where(target, case_file, tk.line), key, what, spec->doc));
    };
    switch (spec->kind) {
      case KeyKind::number: {
        const auto* v = std::get_if<double>(&tk.value);
        if (v == nullptr) throw bad("expected a number");
        if (!std::isfinite(*v)) throw bad("must be finite");
        numbers[key] = *v;
        break;
      }
      case KeyKind::range: {
        const auto* v = std::get_if<std::vector<double>>(&tk.value);
        if (v == nullptr || v->size() != 2) throw bad("expected [low, high]");
        if (!std::isfinite((*v)[0]) || !std::isfinite((*v)[1])) throw bad("both ends must be finite");
        if ((*v)[0] > (*v)[1]) throw bad(fmt::format("low {} > high {}", (*v)[0], (*v)[1]));
        ranges[key] = fits::Window{(*v)[0], (*v)[1]};
        break;
      }
      case KeyKind::text: {
        const auto* v = std::get_if<std::string>(&tk.value);
        if (v == nullptr) throw bad("expected a string");
        if (!spec->choices.empty() &&
            std::find(spec->choices.begin(), spec->choices.end(), *v) == spec->choices.end()) {
          std::vector<std::string_view> names(spec->choices.begin(), spec->choices.end());
          throw bad(fmt::format("\"{}\": expected {}", *v, core::quoted_list(names)));
        }
        texts[key] = *v;
        break;
      }
    }
  }
  for (const auto& spec : m.keys) {
    const bool given = target.keys.contains(spec.name);
    if (spec.required && !given) {
      throw InputError(fmt::format("{}: {}: missing, expected {}", where(target, case_file, target.line),
                                   spec.name, spec.doc));
    }
    if (given) continue;
    if (spec.kind == KeyKind::number && spec.default_number) numbers[spec.name] = *spec.default_number;
    if (spec.kind == KeyKind::text)
      texts[spec.name] = spec.choices.empty() ? std::string() : spec.choices.front();
  }
  return MetricArgs(target, std::move(numbers), std::move(ranges), std::move(texts));
}

namespace {
// The engine a target compares with (the value of its `against` key when that names another engine), or "".
std::string engine_of(const core::TargetSpec& t) {
  const auto it = t.keys.find("against");
  if (it == t.keys.end()) return "";
  const auto* v = std::get_if<std::string>(&it->second.value);
  return v != nullptr && *v == "lammps" ? *v : "";
}
}  // namespace

std::vector<std::string> engines_wanted(const core::Case& c) {
  std::set<std::string> engines;
  for (const auto& t : c.targets)
    if (const auto e = engine_of(t); !e.empty()) engines.insert(e);
  return {engines.begin(), engines.end()};
}

std::filesystem::path engine_run_dir(const std::filesystem::path& run_dir, std::string_view engine) {
  return run_dir / "engines" / std::string(engine);
}

std::filesystem::path engine_result_dir(const std::filesystem::path& run_dir, std::string_view engine,
                                        const std::string& label, std::string_view needed) {
  const auto dir = engine_run_dir(run_dir, engine);
  const std::string name_of_engine = engine == "lammps" ? "LAMMPS" : std::string(engine);
  for (const auto name : {engine_skipped_file, engine_failed_file}) {
    if (!std::filesystem::exists(dir / name)) continue;
    std::ifstream in(dir / name);
    std::string reason;
    std::getline(in, reason);
    if (name == engine_skipped_file) throw Skipped(reason);
    throw InputError(
        fmt::format("{}: the {} run failed: {} ({})", label, name_of_engine, reason, (dir / name).string()));
  }
  if (!std::filesystem::exists(dir / needed)) {
    throw InputError(
        fmt::format("{}: against = \"{}\": no {} run of this case in {} (`granbench pipeline` and "
                    "`suite` make it)",
                    label, engine, name_of_engine, dir.string()));
  }
  return dir;
}

namespace {

// The targets of the case's other variants (its file read again for each), checked too: a target that applies
// to one variant only (`variants = ["ci"]`) is dropped from the others' resolved case, and a bad key in it
// would otherwise pass a run of another variant, which would then simulate before anything reads the key.
void check_other_variants(const core::Case& c) {
  std::error_code ec;
  if (c.variants.empty() || c.file.extension() != ".toml" || !std::filesystem::is_regular_file(c.file, ec))
    return;
  std::vector<std::string> names = c.variants;
  names.emplace_back("full");
  for (const auto& v : names) {
    if (v == c.variant) continue;
    core::CaseOptions o;
    o.variant = v;
    const core::Case other = core::load_case(c.file, o);
    for (const auto& t : other.targets) {
      const bool seen = std::any_of(c.targets.begin(), c.targets.end(),
                                    [&](const core::TargetSpec& mine) { return mine.index == t.index; });
      if (!seen) check_target(t, c.file.string());
    }
  }
}

}  // namespace

void check_targets(const core::Case& c) {
  for (const auto& t : c.targets) {
    const auto& m = metric_of(t, c.file.string());
    if (const auto e = engine_of(t); !e.empty()) {
      if (c.is_experiment()) {
        throw InputError(
            fmt::format("{}: against = \"{}\": an experiment case's sides run natively only; "
                        "the engine cross-check takes a scene case",
                        where(t, c.file.string(), t.line), e));
      }
      if (t.keys.contains("reference") || t.keys.contains("reference_side")) {
        throw InputError(
            fmt::format("{}: against = \"{}\" compares with the same case run by {}: reference "
                        "and reference_side are read only with against = \"reference\"",
                        where(t, c.file.string(), t.line), e, e));
      }
    }
    if (m.reads_group) {
      throw InputError(
          fmt::format("{}: this metric reads a group of cases' runs: it belongs in a group file "
                      "(group.toml, docs/cases.md)",
                      where(t, c.file.string(), t.line)));
    }
    if (c.is_pairs() ? !m.reads_pairs : !m.reads_scene) {
      throw InputError(fmt::format("{}: {}", where(t, c.file.string(), t.line),
                                   c.is_pairs()
                                       ? "this metric reads a scene's run, and a [pairs] case has none"
                                       : "this metric reads the collisions of a [pairs] case"));
    }
    check_target(t, c.file.string());
  }
  check_other_variants(c);
}

void check_targets(const core::Group& g) {
  for (const auto& t : g.targets) {
    const auto& m = metric_of(t, g.file.string());
    if (!m.reads_group) {
      throw InputError(
          fmt::format("{}: this metric scores one case's run: it belongs in that case's file, "
                      "not in a group",
                      where(t, g.file.string(), t.line)));
    }
    check_target(t, g.file.string());
  }
}

std::function<MetricValue(const RunData&, const MetricArgs&)> naming_target(
    MetricValue (*f)(const RunData&, const MetricArgs&)) {
  return [f](const RunData& run, const MetricArgs& args) {
    try {
      return f(run, args);
    } catch (const InputError& e) {
      const std::string label = args.target().label();
      if (std::string_view(e.what()).find(label) != std::string_view::npos) throw;
      throw InputError(fmt::format("{}: {}", label, e.what()));
    }
  };
}

}  // namespace gb::compare
