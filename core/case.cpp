// SPDX-License-Identifier: MIT
#include "core/case.hpp"

#include <toml++/toml.h>
#include <algorithm>
#include <cmath>
#include <fstream>
#include <limits>
#include <sstream>
#include <type_traits>
#include <variant>
#include <vector>

#include "core/error.hpp"
#include "core/keyword.hpp"
#include "core/strings.hpp"

namespace gb::core {

namespace {

template <class E>
using Choice = Keyword<E>;

constexpr Choice<Walls> walls_choices[] = {{"specular", Walls::specular}, {"none", Walls::none}};
constexpr Choice<ClusterShape> shape_choices[] = {{"circle", ClusterShape::circle},
                                                  {"ellipse", ClusterShape::ellipse},
                                                  {"half_disk", ClusterShape::half_disk}};
constexpr Choice<Packing> packing_choices[] = {{"hex_expanded", Packing::hex_expanded},
                                               {"random_sequential", Packing::random_sequential},
                                               {"hex_vacancies", Packing::hex_vacancies}};
constexpr Choice<InitialSource> source_choices[] = {{"clusters", InitialSource::clusters},
                                                    {"csv", InitialSource::csv},
                                                    {"release", InitialSource::release},
                                                    {"film", InitialSource::film}};
constexpr Choice<RampSide> side_choices[] = {{"left", RampSide::left},
                                             {"right", RampSide::right},
                                             {"bottom", RampSide::bottom},
                                             {"top", RampSide::top}};
constexpr Choice<Integrator> integrator_choices[] = {{"verlet", Integrator::verlet},
                                                     {"gear5", Integrator::gear5},
                                                     {"symplectic_euler", Integrator::symplectic_euler}};
constexpr Choice<Onset> onset_choices[] = {{"none", Onset::none}, {"exact", Onset::exact}};
constexpr Choice<Units::System> system_choices[] = {{"reduced", Units::System::reduced},
                                                    {"physical", Units::System::physical}};
constexpr Choice<TargetSource> target_source_choices[] = {{"simulation", TargetSource::simulation},
                                                          {"piv", TargetSource::piv}};
constexpr Choice<Expectation> expectation_choices[] = {{"pass", Expectation::pass},
                                                       {"fail", Expectation::fail}};

std::string describe(const toml::node& node) {
  std::ostringstream os;
  if (const auto* s = node.as_string()) {
    os << '"' << s->get() << '"';
  } else if (node.is_table()) {
    os << "a table";
  } else if (node.is_array()) {
    os << "an array";
  } else {
    node.visit([&os](const auto& v) { os << v; });
  }
  return os.str();
}

// A TOML number as a double. toml++'s value<double>() is empty for an integer that a double does not hold
// exactly (9223372036854775807): such an integer is taken rounded, like any huge number, and then checked.
double number_of(const toml::node& n) {
  if (const auto* i = n.as_integer()) return static_cast<double>(i->get());
  if (const auto* f = n.as_floating_point()) return f->get();
  return std::numeric_limits<double>::quiet_NaN();
}

// One TOML table of the case with checked access; finish() rejects keys nobody asked for.
class Section {
 public:
  Section(const toml::table& table, std::string prefix, const std::string& file)
      : table_(table), prefix_(std::move(prefix)), file_(file) {}

  std::string key_path(std::string_view key) const {
    return prefix_.empty() ? std::string(key) : fmt::format("{}.{}", prefix_, key);
  }

  InputError error(const toml::node* node, std::string_view key, std::string_view what) const {
    if (node == nullptr) return InputError(fmt::format("{}: {}: {}", file_, key_path(key), what));
    const auto& src = node->source();
    if (src.path && *src.path != file_) {  // a --set override: no line of the case file to name
      return InputError(fmt::format("{}: {} = {}: {}", *src.path, key_path(key), describe(*node), what));
    }
    return InputError(
        fmt::format("{}:{}: {} = {}: {}", file_, src.begin.line, key_path(key), describe(*node), what));
  }

  const toml::node* find(std::string_view key) {
    known_.push_back(key);
    return table_.get(key);
  }

  double number(std::string_view key, std::optional<double> fallback, Accept accept) {
    const auto* node = find(key);
    if (node == nullptr) {
      if (!fallback) throw error(nullptr, key, "missing, expected a number");
      return *fallback;
    }
    if (!node->is_number()) throw error(node, key, "expected a number");
    const double v = number_of(*node);
    if (!std::isfinite(v)) throw error(node, key, "must be finite");
    if (accept == Accept::non_negative && v < 0.0) throw error(node, key, "must be >= 0");
    if (accept == Accept::positive && v <= 0.0) throw error(node, key, "must be > 0");
    return v;
  }

  std::int64_t integer(std::string_view key, std::int64_t fallback, std::int64_t min_value) {
    const auto* node = find(key);
    if (node == nullptr) return fallback;
    if (!node->is_integer()) throw error(node, key, "expected an integer");
    const auto v = node->as_integer()->get();
    if (v < min_value) throw error(node, key, fmt::format("must be >= {}", min_value));
    return v;
  }

  std::optional<std::string> text(std::string_view key) {
    const auto* node = find(key);
    if (node == nullptr) return std::nullopt;
    if (!node->is_string()) throw error(node, key, "expected a string");
    return std::string(node->as_string()->get());
  }

  template <class E, std::size_t N>
  E choice(std::string_view key, E fallback, const Choice<E> (&choices)[N]) {
    const auto* node = find(key);
    if (node == nullptr) return fallback;
    const std::string_view text = node->is_string() ? std::string_view(node->as_string()->get()) : "";
    if (const auto v = find_keyword(choices, text)) return *v;
    throw error(node, key, keyword_expectation(choices, text));
  }

  std::optional<Section> sub(std::string_view key) {
    const auto* node = find(key);
    if (node == nullptr) return std::nullopt;
    if (!node->is_table()) throw error(node, key, "expected a table");
    return Section(*node->as_table(), key_path(key), file_);
  }

  Section require_sub(std::string_view key) {
    auto s = sub(key);
    if (!s) throw error(nullptr, key, fmt::format("missing, expected a [{}] table", key_path(key)));
    return *s;
  }

  const toml::table& table() const { return table_; }
  const std::string& file() const { return file_; }
  const std::vector<std::string_view>& known() const { return known_; }

  void finish() const {
    for (auto&& [k, v] : table_) {
      const std::string_view key = k.str();
      if (std::find(known_.begin(), known_.end(), key) == known_.end()) {
        throw error(&v, key,
                    fmt::format("unknown key{}; known keys here: {}", did_you_mean(key, known_),
                                quoted_list(known_)));
      }
    }
  }

 private:
  const toml::table& table_;
  std::string prefix_;
  const std::string& file_;
  std::vector<std::string_view> known_;
};

void parse_units(Section s, Units& u) {
  u.system = s.choice("system", Units::System::reduced, system_choices);
  u.sigma_cm = s.number("sigma_cm", Units::paper_sigma_cm, Accept::positive);
  u.sound_speed_cm_s = s.number("sound_speed_cm_s", Units::paper_sound_speed_cm_s, Accept::positive);
  s.finish();
}

void parse_box(Section s, const Units& u, BoxSpec& b) {
  b.width = u.length(s.number("width", std::nullopt, Accept::positive));
  b.height = u.length(s.number("height", std::nullopt, Accept::positive));
  b.walls = s.choice("walls", Walls::specular, walls_choices);
  s.finish();
}

void parse_clusters(Section s, const Units& u, ClusterSpec& c) {
  c.shape = s.choice("shape", ClusterShape::circle, shape_choices);
  const auto* n_node = s.find("n");
  const auto* axes_node = s.find("semi_axes");
  if ((n_node == nullptr) == (axes_node == nullptr)) {
    throw s.error(n_node ? n_node : axes_node, n_node ? "n" : "semi_axes",
                  "give exactly one of 'n' (disks per cluster) and 'semi_axes' ([along x, along y])");
  }
  if (n_node != nullptr) {
    if (!n_node->is_integer() || n_node->as_integer()->get() < 1 ||
        n_node->as_integer()->get() > 100'000'000) {
      throw s.error(n_node, "n", "expected an integer number of disks per cluster, >= 1");
    }
    c.n = static_cast<int>(n_node->as_integer()->get());
  } else {
    const auto* arr = axes_node->as_array();
    if (arr == nullptr || arr->size() != 2 || !(*arr)[0].is_number() || !(*arr)[1].is_number()) {
      throw s.error(axes_node, "semi_axes", "expected two numbers [along x, along y]");
    }
    c.semi_axis_x = u.length(number_of((*arr)[0]));
    c.semi_axis_y = u.length(number_of((*arr)[1]));
    if (!(c.semi_axis_x > 0.0) || !(c.semi_axis_y > 0.0) || !std::isfinite(c.semi_axis_x) ||
        !std::isfinite(c.semi_axis_y)) {
      throw s.error(axes_node, "semi_axes", "both semi-axes must be finite and > 0");
    }
  }
  c.aspect = s.number("aspect", 1.0, Accept::positive);
  if (c.shape == ClusterShape::circle && c.aspect != 1.0) {
    throw s.error(s.find("aspect"), "aspect", "a circle has aspect 1; use shape = \"ellipse\"");
  }
  c.packing = s.choice("packing", Packing::hex_expanded, packing_choices);
  c.phi0 = s.number("phi0", 0.71, Accept::positive);
  constexpr double phi_hex = 0.9068996821171089;  // pi / sqrt(12), the densest packing of equal disks
  if (c.phi0 > phi_hex) throw s.error(s.find("phi0"), "phi0", "must be <= pi/sqrt(12) = 0.9069");
  c.jitter = s.number("jitter", 0.0, Accept::non_negative);
  if (c.jitter >= 1.0)
    throw s.error(s.find("jitter"), "jitter", "must be in [0, 1) so that every gap stays open");
  c.seed = static_cast<std::uint64_t>(s.integer("seed", 1, 0));
  c.v0 = u.velocity(s.number("v0", std::nullopt, Accept::non_negative));
  c.gap = u.length(s.number("gap", 0.0, Accept::non_negative));
  s.finish();
}

// Two finite numbers [a, b] (no order between them).
std::optional<std::pair<double, double>> number_pair(Section& s, std::string_view key,
                                                     std::string_view what) {
  const auto* node = s.find(key);
  if (node == nullptr) return std::nullopt;
  const auto* arr = node->as_array();
  if (arr == nullptr || arr->size() != 2 || !(*arr)[0].is_number() || !(*arr)[1].is_number() ||
      !std::isfinite(number_of((*arr)[0])) || !std::isfinite(number_of((*arr)[1]))) {
    throw s.error(node, key, fmt::format("expected {}, two finite numbers", what));
  }
  return std::pair{number_of((*arr)[0]), number_of((*arr)[1])};
}

// [[initial.release.cluster]] tables: one ReleaseClusterSpec each.
void parse_release(Section s, const Units& u, std::vector<ReleaseClusterSpec>& out) {
  const auto* node = s.find("cluster");
  const auto* arr = node != nullptr ? node->as_array() : nullptr;
  if (arr == nullptr || arr->empty() || !arr->is_homogeneous(toml::node_type::table)) {
    throw s.error(node, "cluster", "expected one or more [[initial.release.cluster]] tables");
  }
  for (std::size_t k = 0; k < arr->size(); ++k) {
    const auto& table = *(*arr)[k].as_table();
    Section cs(table, fmt::format("{}[{}]", s.key_path("cluster"), k + 1), s.file());
    ReleaseClusterSpec r;
    r.line = static_cast<int>(table.source().begin.line);
    const auto* n_node = cs.find("n");
    if (n_node == nullptr || !n_node->is_integer() || n_node->as_integer()->get() < 1 ||
        n_node->as_integer()->get() > 10'000'000) {
      throw cs.error(n_node, "n",
                     n_node == nullptr ? "missing, expected the number of disks (>= 1)"
                                       : "expected an integer number of disks, >= 1");
    }
    r.n = static_cast<int>(n_node->as_integer()->get());
    if (cs.find("side") == nullptr) {
      throw cs.error(nullptr, "side", "missing, expected 'left', 'right', 'bottom' or 'top' (its ramp)");
    }
    r.side = cs.choice("side", RampSide::left, side_choices);
    r.up_slope = u.length(cs.number("up_slope", std::nullopt, Accept::non_negative));
    r.offset = u.length(cs.number("offset", 0.0, Accept::finite));
    r.seed = static_cast<std::uint64_t>(cs.integer("seed", 1, 0));
    r.gap = cs.number("gap", 1e-3, Accept::non_negative);
    r.radius_spread = cs.number("radius_spread", 0.0, Accept::non_negative);
    if (r.radius_spread >= 1.0) {
      throw cs.error(cs.find("radius_spread"), "radius_spread",
                     "must be in [0, 1): radii are drawn in [1 - radius_spread, 1] sigma");
    }
    cs.finish();
    out.push_back(r);
  }
  s.finish();
}

void parse_initial(Section s, const Units& u, const std::filesystem::path& case_file, InitialSpec& init) {
  init.source = s.choice("source", InitialSource::clusters, source_choices);
  init.max_overlap = s.number("max_overlap", 1e-3, Accept::non_negative);
  const auto file = s.text("file");
  auto clusters = s.sub("clusters");
  auto release = s.sub("release");
  if (init.source != InitialSource::release && release) {
    throw s.error(nullptr, "release", "only used with source = \"release\"; remove it");
  }
  if (init.source == InitialSource::csv) {
    if (!file)
      throw s.error(nullptr, "file", "missing, expected the initial-conditions CSV (source = \"csv\")");
    std::filesystem::path p(*file);
    if (p.is_relative()) p = case_file.parent_path() / p;
    init.csv_file = std::filesystem::absolute(p).lexically_normal();
    if (clusters) throw s.error(nullptr, "clusters", "not used with source = \"csv\"; remove it");
  } else if (init.source == InitialSource::film) {
    if (file) throw s.error(s.find("file"), "file", "only used with source = \"csv\"");
    if (clusters) throw s.error(nullptr, "clusters", "not used with source = \"film\"; remove it");
  } else if (init.source == InitialSource::release) {
    if (file) throw s.error(s.find("file"), "file", "only used with source = \"csv\"");
    if (clusters) throw s.error(nullptr, "clusters", "not used with source = \"release\"; remove it");
    if (!release) {
      throw s.error(nullptr, "release", "missing, expected [[initial.release.cluster]] tables");
    }
    parse_release(*release, u, init.release);
  } else {
    if (file) throw s.error(s.find("file"), "file", "only used with source = \"csv\"");
    if (!clusters) throw s.error(nullptr, "clusters", "missing, expected an [initial.clusters] table");
    parse_clusters(*clusters, u, init.clusters);
  }
  s.finish();
}

// [field]: g in the case's units of acceleration (physical: cm/s^2, converted as a_red = a_phys sigma_cm /
// c^2; reduced: sigma/tau^2), default 981 cm/s^2; [field.ramps] and tilt.
void parse_field(Section s, const Units& u, const BoxSpec& box, FieldSpec& f) {
  f.enabled = true;
  const double to_reduced = u.sigma_cm / (u.sound_speed_cm_s * u.sound_speed_cm_s);  // cm/s^2 -> sigma/tau^2
  const double g_default =
      u.system == Units::System::reduced ? standard_gravity_cm_s2 * to_reduced : standard_gravity_cm_s2;
  const double g = s.number("g", g_default, Accept::positive);
  f.g = u.system == Units::System::reduced ? g : g * to_reduced;
  if (const auto tilt = number_pair(s, "tilt", "[tilt_x, tilt_y]")) {
    f.tilt_x = tilt->first;
    f.tilt_y = tilt->second;
    if (std::hypot(f.tilt_x, f.tilt_y) > 1.0) {
      throw s.error(s.find("tilt"), "tilt", "|tilt| must be <= 1 (it is the sine of the plate's tilt)");
    }
  }
  if (auto ramps = s.sub("ramps")) {
    RampsSpec& r = f.ramps;
    r.enabled = true;
    const auto plate = number_pair(*ramps, "plate", "[width, height] of the flat plate");
    if (!plate) throw ramps->error(nullptr, "plate", "missing, expected [width, height] of the flat plate");
    r.plate_width = u.length(plate->first);
    r.plate_height = u.length(plate->second);
    if (!(r.plate_width > 0.0) || !(r.plate_height > 0.0)) {
      throw ramps->error(ramps->find("plate"), "plate", "both sides must be > 0");
    }
    if (r.plate_width > box.width || r.plate_height > box.height) {
      throw ramps->error(ramps->find("plate"), "plate",
                         fmt::format("the plate must fit in the box ({:.6g} x {:.6g} sigma): the box is the "
                                     "plate plus its ramps",
                                     box.width, box.height));
    }
    r.angle_deg = ramps->number("angle_deg", 8.0, Accept::positive);
    if (r.angle_deg >= 90.0) {
      throw ramps->error(ramps->find("angle_deg"), "angle_deg", "must be in (0, 90) degrees");
    }
    ramps->finish();
  }
  s.finish();
}

void parse_model(Section s, ModelSpec& m) {
  m.law = s.text("law").value_or("hertz_viscoelastic");
  for (auto&& [k, v] : s.table()) {
    const std::string_view key = k.str();
    if (key == "law") continue;
    if (!v.is_number()) throw s.error(&v, key, "expected a number (model parameters are reduced)");
    m.params.set(std::string(key), number_of(v));
  }
}

void parse_run(Section s, const Units& u, RunSpec& r, bool needs_t_end) {
  r.t_end = u.time(s.number("t_end", needs_t_end ? std::nullopt : std::optional<double>(0.0),
                            needs_t_end ? Accept::positive : Accept::non_negative));
  if (const auto* dt = s.find("dt")) {
    if (dt->is_string() && dt->as_string()->get() == "auto") {
      r.dt.reset();
    } else if (dt->is_string() && dt->as_string()->get() == "adaptive") {
      r.dt.reset();
      r.adaptive = true;
    } else if (dt->is_number() && std::isfinite(number_of(*dt)) && number_of(*dt) > 0.0) {
      r.dt = u.time(number_of(*dt));
    } else {
      throw s.error(dt, "dt", "expected \"auto\" or a time step > 0, or \"adaptive\"");
    }
  }
  r.dt_max = u.time(s.number("dt_max", 0.0, Accept::non_negative));
  if (r.dt_max > 0.0 && !r.adaptive) {
    throw s.error(s.find("dt_max"), "dt_max", "applies to dt = \"adaptive\" only");
  }
  r.integrator = s.choice("integrator", Integrator::verlet, integrator_choices);
  r.onset = s.choice("onset", Onset::none, onset_choices);
  if (r.onset != Onset::none && r.integrator == Integrator::gear5) {
    throw s.error(s.find("onset"), "onset",
                  "applies to integrator = \"verlet\" or \"symplectic_euler\" (Gear's corrector is no sum of "
                  "force samples)");
  }
  r.max_overlap_fraction = s.number("max_overlap_fraction", 0.1, Accept::positive);
  if (r.max_overlap_fraction > 1.0) {
    throw s.error(s.find("max_overlap_fraction"), "max_overlap_fraction", "must be in (0, 1]");
  }
  r.steps_per_contact = s.number("steps_per_contact", default_steps_per_contact, Accept::positive);
  r.friction_dt_fraction = s.number("friction_dt_fraction", default_friction_dt_fraction, Accept::positive);
  if (r.friction_dt_fraction >= 1.0) {
    throw s.error(s.find("friction_dt_fraction"), "friction_dt_fraction",
                  "must be in (0, 1): 1 is the stability limit");
  }
  r.observe_interval = u.time(s.number("observe_interval", 0.0, Accept::non_negative));
  r.frame_interval = u.time(s.number("frame_interval", 0.0, Accept::non_negative));
  r.threads = static_cast<int>(s.integer("threads", 1, 1));
  if (const auto* skin = s.find("skin")) {
    if (skin->is_string() && skin->as_string()->get() == "auto") {
      r.skin.reset();
    } else if (skin->is_number() && std::isfinite(number_of(*skin)) && number_of(*skin) > 0.0) {
      r.skin = number_of(*skin);  // sigma in every unit system
    } else {
      throw s.error(skin, "skin", "expected \"auto\" or a skin > 0 (sigma)");
    }
  }
  r.checkpoint_wall_interval = s.number("checkpoint_wall_interval", 60.0, Accept::non_negative);
  r.checkpoint_interval = u.time(s.number("checkpoint_interval", 0.0, Accept::non_negative));
  if (s.table().contains("impact_time")) {
    r.impact_time = u.time(s.number("impact_time", 0.0, Accept::non_negative));
  }
  s.finish();
}

void parse_film(Section s, const Units& u, FilmSpec& f) {
  f.enabled = true;
  f.px_per_cm = s.number("px_per_cm", 12.5, Accept::positive);
  if (const auto* size = s.find("size")) {
    const auto* arr = size->as_array();
    if (arr == nullptr || arr->size() != 2 || !(*arr)[0].is_integer() || !(*arr)[1].is_integer() ||
        (*arr)[0].as_integer()->get() < 16 || (*arr)[1].as_integer()->get() < 16 ||
        (*arr)[0].as_integer()->get() > 16384 || (*arr)[1].as_integer()->get() > 16384) {
      throw s.error(size, "size", "expected [width, height] in pixels, integers in [16, 16384]");
    }
    f.width = static_cast<int>((*arr)[0].as_integer()->get());
    f.height = static_cast<int>((*arr)[1].as_integer()->get());
  }
  f.start = u.time(s.number("start", 0.0, Accept::non_negative));
  if (auto imp = s.sub("imperfections")) {
    auto& m = f.imperfections;
    m.texture = imp->number("texture", 0.0, Accept::non_negative);
    m.texture_spots = static_cast<int>(imp->integer("texture_spots", 6, 0));
    m.noise = imp->number("noise", 0.0, Accept::non_negative);
    m.brightness_spread = imp->number("brightness_spread", 0.0, Accept::non_negative);
    if (m.brightness_spread >= 1.0) {
      throw imp->error(imp->find("brightness_spread"), "brightness_spread",
                       "must be in [0, 1): disk brightness is uniform in [1 - spread, 1]");
    }
    m.opacity_min = imp->number("opacity_min", 1.0, Accept::positive);
    if (m.opacity_min > 1.0) throw imp->error(imp->find("opacity_min"), "opacity_min", "must be in (0, 1]");
    m.background = imp->number("background", 0.0, Accept::non_negative);
    m.background_gradient = imp->number("background_gradient", 0.0, Accept::non_negative);
    m.vignette = imp->number("vignette", 0.0, Accept::non_negative);
    if (m.vignette >= 1.0) throw imp->error(imp->find("vignette"), "vignette", "must be in [0, 1)");
    m.exposure = u.time(imp->number("exposure", 0.0, Accept::non_negative));
    m.blur_samples = static_cast<int>(imp->integer("blur_samples", 8, 1));
    m.seed = static_cast<std::uint64_t>(imp->integer("seed", 1, 0));
    imp->finish();
  }
  s.finish();
}

// [experiment] (see ExperimentSpec). The [experiment.models.<name>] tables were applied (or removed) with
// the variant; only their names and reasons are kept here.
void parse_experiment(Section s, const Units& u, const std::filesystem::path& case_file,
                      const toml::table* models, ExperimentSpec& e) {
  e.enabled = true;
  const auto absolute = [&case_file](const std::string& path) {
    std::filesystem::path p(path);
    if (p.is_relative()) p = case_file.parent_path() / p;
    return std::filesystem::absolute(p).lexically_normal();
  };
  const auto film = s.text("film");
  const auto apparatus = s.text("apparatus");
  if (film.has_value() == apparatus.has_value()) {
    throw s.error(s.find(film ? "film" : "apparatus"), film ? "film" : "apparatus",
                  "give exactly one of 'film' (frames: a folder of images, a video or frames.h5) and "
                  "'apparatus' (the case of a simulated apparatus whose film is the experiment)");
  }
  if (film) e.film = absolute(*film);
  if (apparatus) e.apparatus = absolute(*apparatus);
  if (s.table().contains("px_per_cm")) e.px_per_cm = s.number("px_per_cm", 0.0, Accept::positive);
  if (s.table().contains("fps")) e.fps = s.number("fps", 0.0, Accept::positive);
  if (const auto* node = s.find("plate_origin")) {
    const auto* arr = node->as_array();
    if (arr == nullptr || arr->size() != 2 || !(*arr)[0].is_number() || !(*arr)[1].is_number() ||
        !std::isfinite(number_of((*arr)[0])) || !std::isfinite(number_of((*arr)[1]))) {
      throw s.error(node, "plate_origin",
                    "expected [x, y]: the flat plate's lower-left corner in the film's coordinates");
    }
    e.plate_origin_x = u.length(number_of((*arr)[0]));
    e.plate_origin_y = u.length(number_of((*arr)[1]));
  }
  if (const auto* node = s.find("impact_frame")) {
    if (!(node->is_string() && node->as_string()->get() == "auto")) {
      if (!node->is_integer() || node->as_integer()->get() < 1 || node->as_integer()->get() > 10'000'000) {
        throw s.error(node, "impact_frame",
                      "expected \"auto\" (found on the film) or the index of the first frame with contact "
                      "between the clusters, >= 1");
      }
      e.impact_frame = static_cast<int>(node->as_integer()->get());
    }
  }
  e.detect_frames = static_cast<int>(s.integer("detect_frames", 5, 2));
  e.ensemble = static_cast<int>(s.integer("ensemble", 0, 0));
  e.ensemble_seed = static_cast<std::uint64_t>(s.integer("ensemble_seed", 1, 0));
  if (const auto* node = s.find("true_state")) {
    if (!node->is_boolean()) throw s.error(node, "true_state", "expected true or false");
    e.true_state = node->as_boolean()->get();
  }
  s.find("models");  // checked in apply_variant_and_overrides
  if (models != nullptr) {
    for (auto&& [name, table] : *models) {
      e.models.emplace_back(name.str());
      e.models_why.emplace_back(table.as_table()->get("why")->as_string()->get());
    }
  }
  s.finish();
}

// A [lo, hi] array of two finite numbers with lo <= hi.
std::pair<double, double> number_range(Section& s, std::string_view key,
                                       std::optional<std::pair<double, double>> fallback,
                                       bool open_ends = false) {
  const auto* node = s.find(key);
  if (node == nullptr) {
    if (!fallback) throw s.error(nullptr, key, "missing, expected [low, high]");
    return *fallback;
  }
  const auto* arr = node->as_array();
  if (arr == nullptr || arr->size() != 2 || !(*arr)[0].is_number() || !(*arr)[1].is_number()) {
    throw s.error(node, key, "expected [low, high], two numbers");
  }
  const double lo = number_of((*arr)[0]);
  const double hi = number_of((*arr)[1]);
  if (std::isnan(lo) || std::isnan(hi) || (!open_ends && (std::isinf(lo) || std::isinf(hi)))) {
    throw s.error(node, key,
                  open_ends ? "ends must be numbers (-inf and inf allowed)" : "both ends must be finite");
  }
  if (lo > hi) throw s.error(node, key, "low > high; expected [low, high]");
  return {lo, hi};
}

void parse_pairs(Section s, const Units& u, PairsSpec& p) {
  p.count = static_cast<int>(s.integer("count", 15, 1));
  const auto speed = number_range(s, "speed", std::nullopt);
  if (speed.first <= 0.0) throw s.error(s.find("speed"), "speed", "speeds must be > 0");
  p.speed_lo = u.velocity(speed.first);
  p.speed_hi = u.velocity(speed.second);
  const auto b = number_range(s, "impact_parameter", std::pair{0.0, 1.0});
  if (b.first < 0.0 || b.second > 1.0) {
    throw s.error(s.find("impact_parameter"), "impact_parameter",
                  "expected b / (2 sigma) within [0, 1] (drawn in [lo, hi); 1 is a grazing miss)");
  }
  p.impact_lo = b.first;
  p.impact_hi = b.second;
  p.seed = static_cast<std::uint64_t>(s.integer("seed", 1, 0));
  s.finish();
}

TargetSpec parse_target(Section s, int index, const Units& case_units, const std::string& variant,
                        const std::filesystem::path& case_file, bool& applies) {
  TargetSpec t;
  t.index = index;
  const auto* metric = s.find("metric");
  if (metric == nullptr || !metric->is_string()) {
    throw s.error(metric, "metric", "missing, expected the name of a metric (docs/compare.md)");
  }
  t.metric = std::string(metric->as_string()->get());
  t.line = static_cast<int>(metric->source().begin.line);
  t.source = s.choice("source", TargetSource::simulation, target_source_choices);
  const auto* expected = s.find("expected");
  if (expected == nullptr) throw s.error(nullptr, "expected", "missing, expected a value or [low, high]");
  if (expected->is_number()) {
    t.expected_lo = t.expected_hi = number_of(*expected);
    if (!std::isfinite(t.expected_lo)) throw s.error(expected, "expected", "must be finite");
  } else if (expected->is_array()) {
    const auto r = number_range(s, "expected", std::nullopt, true);  // one-sided: [-inf, x] or [x, inf]
    t.expected_lo = r.first;
    t.expected_hi = r.second;
    t.is_range = true;
  } else {
    throw s.error(expected, "expected", "expected a value or [low, high]");
  }
  t.tolerance = s.number("tolerance", 0.0, Accept::non_negative);
  if (s.table().contains("baseline_tolerance")) {
    t.baseline_tolerance = s.number("baseline_tolerance", 0.0, Accept::non_negative);
  }
  t.expect = s.choice("expect", Expectation::pass, expectation_choices);
  t.reason = s.text("reason").value_or("");
  if (t.expect == Expectation::fail && t.reason.empty()) {
    throw s.error(
        s.find("expect"), "expect",
        "a known finding needs its reason: add reason = \"why the paper's model misses it (source)\"");
  }
  t.units = s.choice("units", case_units.system, system_choices);
  t.side = s.text("side").value_or("");
  // A resolved case keeps each target's number in its case file, so that a variant's targets are named as in
  // the file and baselines match them across variants.
  t.index = static_cast<int>(s.integer("index", index + 1, 1)) - 1;
  applies = true;
  if (const auto* v = s.find("variants")) {
    const auto* arr = v->as_array();
    if (arr == nullptr || arr->empty() || !arr->is_homogeneous(toml::node_type::string)) {
      throw s.error(v, "variants", "expected a list of variant names, e.g. [\"full\"]");
    }
    applies = false;
    for (const auto& name : *arr)
      applies = applies || name.as_string()->get() == variant;
  }
  // Everything else is the metric's own: kept as written, checked by compare/.
  for (auto&& [k, v] : s.table()) {
    const std::string key(k.str());
    if (std::find(s.known().begin(), s.known().end(), key) != s.known().end()) continue;
    TargetKey tk;
    tk.line = static_cast<int>(v.source().begin.line);
    if (v.is_number()) {
      tk.value = number_of(v);
    } else if (v.is_string()) {
      tk.value = std::string(v.as_string()->get());
      if (key == "reference") {  // a file, relative to the case file (like initial.file)
        std::filesystem::path p(std::get<std::string>(tk.value));
        if (p.is_relative()) p = case_file.parent_path() / p;
        tk.value = std::filesystem::absolute(p).lexically_normal().string();
      }
    } else if (const auto* arr = v.as_array(); arr != nullptr && arr->is_homogeneous(toml::node_type::none)) {
      std::vector<double> values;
      for (const auto& e : *arr) {
        if (!e.is_number()) throw s.error(&v, key, "expected a number, a string or an array of numbers");
        values.push_back(number_of(e));
      }
      tk.value = std::move(values);
    } else {
      throw s.error(&v, key, "expected a number, a string or an array of numbers");
    }
    t.keys.emplace(key, std::move(tk));
  }
  return t;
}

// Moves every key of `src` into `dst`, merging tables key by key (arrays and values replace). Moving keeps
// each node's source line, so that errors in an override point at the override.
void merge_into(toml::table& dst, toml::table&& src) {
  for (auto&& [k, v] : src) {
    auto* existing = dst.get(k);
    if (v.is_table() && existing != nullptr && existing->is_table()) {
      merge_into(*existing->as_table(), std::move(*v.as_table()));
    } else {
      dst.insert_or_assign(k, std::move(v));
    }
  }
}

}  // namespace

std::string_view to_string(TargetSource v) {
  return keyword_name(target_source_choices, v);
}
std::string_view to_string(Expectation v) {
  return keyword_name(expectation_choices, v);
}

std::string TargetSpec::label() const {
  return fmt::format("target {} ({})", index + 1, metric);
}

std::string_view to_string(Walls v) {
  return keyword_name(walls_choices, v);
}
std::string_view to_string(ClusterShape v) {
  return keyword_name(shape_choices, v);
}
std::string_view to_string(Packing v) {
  return keyword_name(packing_choices, v);
}
std::string_view to_string(InitialSource v) {
  return keyword_name(source_choices, v);
}
std::string_view to_string(RampSide v) {
  return keyword_name(side_choices, v);
}

std::string_view to_string(Integrator v) {
  return keyword_name(integrator_choices, v);
}
std::string_view to_string(Onset v) {
  return keyword_name(onset_choices, v);
}

namespace {

// An experiment case's [experiment.models.<name>] tables: checked (a table with its `why`, changing neither
// the case's name nor its targets), and the one options.model_side names applied over the case.
void apply_model_side(toml::table& root, const std::string& file, const CaseOptions& options) {
  toml::table* models = nullptr;
  if (auto* e = root.get("experiment"); e != nullptr && e->is_table()) {
    if (auto* m = e->as_table()->get("models")) {
      if (!m->is_table()) {
        throw InputError(fmt::format("{}:{}: experiment.models: expected tables [experiment.models.<name>]",
                                     file, m->source().begin.line));
      }
      models = m->as_table();
    }
  }
  if (models != nullptr) {
    for (auto&& [name, table] : *models) {
      const auto where =
          fmt::format("{}:{}: experiment.models.{}", file, table.source().begin.line, name.str());
      if (!table.is_table()) throw InputError(where + ": expected a table");
      for (const char* reserved : {"experiment", "model", "true_state"}) {
        if (name.str() == reserved) {
          throw InputError(fmt::format(
              "{}: \"{}\" names a side of every experiment case; choose another name", where, reserved));
        }
      }
      const auto* why = table.as_table()->get("why");
      if (why == nullptr || !why->is_string() || why->as_string()->get().empty()) {
        throw InputError(where + ".why: missing, expected a sentence saying what this model adds");
      }
      for (const char* forbidden : {"name", "variants", "target", "experiment"}) {
        if (table.as_table()->contains(forbidden)) {
          throw InputError(fmt::format("{}.{}: a model side cannot change this", where, forbidden));
        }
      }
    }
  }
  if (options.model_side.empty()) return;
  if (models == nullptr || !models->contains(options.model_side)) {
    std::vector<std::string_view> names;
    if (models != nullptr)
      for (auto&& [name, table] : *models)
        names.push_back(name.str());
    throw InputError(fmt::format("{}: model side '{}': no [experiment.models.{}] table{}", file,
                                 options.model_side, options.model_side,
                                 did_you_mean(options.model_side, names)));
  }
  // Moved, not copied, so that its keys keep their lines for the messages (a toml++ copy drops them); the
  // side's table stays behind with its `why` alone, as in a resolved case.
  toml::table& in_place = *models->get(options.model_side)->as_table();
  toml::table side = std::move(in_place);
  in_place = toml::table{};
  in_place.insert("why", side.get("why")->as_string()->get());
  side.erase("why");
  merge_into(root, std::move(side));
}

// The [variants.<name>] table applied over the case (and removed from it), then the --set overrides.
void apply_variant_and_overrides(toml::table& root, const std::string& file, const CaseOptions& options,
                                 Case& c) {
  if (auto* node = root.get("variants")) {
    if (!node->is_table()) {
      throw InputError(
          fmt::format("{}:{}: variants: expected tables [variants.<name>]", file, node->source().begin.line));
    }
    toml::table variants = std::move(*node->as_table());
    root.erase("variants");
    for (auto&& [name, table] : variants) {
      if (name.str() == "full") {
        throw InputError(
            fmt::format("{}:{}: variants.full: \"full\" is the case as written; choose another name", file,
                        table.source().begin.line));
      }
      if (!table.is_table()) {
        throw InputError(
            fmt::format("{}:{}: variants.{}: expected a table", file, table.source().begin.line, name.str()));
      }
      c.variants.emplace_back(name.str());
    }
    for (auto&& [name, table] : variants) {
      auto& t = *table.as_table();
      const auto* why = t.get("why");
      if (why == nullptr || !why->is_string() || why->as_string()->get().empty()) {
        throw InputError(
            fmt::format("{}:{}: variants.{}.why: missing, expected a sentence saying why this "
                        "variant is still a fair test",
                        file, t.source().begin.line, name.str()));
      }
      for (const char* forbidden : {"name", "variants", "target"}) {
        if (const auto* f = t.get(forbidden)) {
          throw InputError(fmt::format(
              "{}:{}: variants.{}.{}: a variant cannot change this; targets choose their variants with "
              "`variants = [...]`",
              file, f->source().begin.line, name.str(), forbidden));
        }
      }
      if (name.str() != options.variant) continue;
      c.variant = options.variant;
      c.variant_why = std::string(why->as_string()->get());
      t.erase("why");
      merge_into(root, std::move(t));
    }
  }
  if (options.variant != "full" && c.variant != options.variant && !options.fallback_to_full) {
    std::vector<std::string_view> names{"full"};
    for (const auto& v : c.variants)
      names.emplace_back(v);
    throw InputError(fmt::format("{}: variant '{}': not defined{}; the case has {}", file, options.variant,
                                 did_you_mean(options.variant, names), quoted_list(names)));
  }
  apply_model_side(root, file, options);
  for (const auto& assignment : options.set) {
    const auto eq = assignment.find('=');
    const std::string where = fmt::format("--set '{}'", assignment);
    if (eq == std::string::npos || eq == 0) {
      throw InputError(fmt::format("{}: expected KEY=VALUE, e.g. model.A=0.5", where));
    }
    toml::table snippet;
    try {
      snippet =
          toml::parse(fmt::format("{} = {}", assignment.substr(0, eq), assignment.substr(eq + 1)), where);
    } catch (const toml::parse_error& e) {
      throw InputError(fmt::format("{}: not a TOML key and value: {}", where, e.description()));
    }
    merge_into(root, std::move(snippet));
  }
}

toml::table parse_toml(std::string_view text, const std::string& file) {
  try {
    return toml::parse(text, file);
  } catch (const toml::parse_error& e) {
    throw InputError(fmt::format("{}:{}: not valid TOML: {}", file, e.source().begin.line, e.description()));
  }
}

// The whole file; IoError "<file>: cannot open <what>".
std::string read_text(const std::filesystem::path& file, std::string_view what) {
  std::ifstream in(file, std::ios::binary);
  if (!in) throw IoError(fmt::format("{}: cannot open {}", file.string(), what));
  std::ostringstream text;
  text << in.rdbuf();
  return text.str();
}

}  // namespace

Case parse_case(std::string_view text, const std::filesystem::path& file_for_messages,
                const CaseOptions& options) {
  const std::string file = file_for_messages.string();
  toml::table root = parse_toml(text, file);
  Case c;
  c.file = file_for_messages;
  apply_variant_and_overrides(root, file, options, c);
  Section top(root, "", file);
  c.name = top.text("name").value_or(file_for_messages.parent_path().filename().string());
  c.description = top.text("description").value_or("");
  // A resolved case records the variant it was made from.
  if (auto v = top.text("variant")) c.variant = *v;
  if (auto v = top.text("variant_why")) c.variant_why = *v;
  if (auto units = top.sub("units")) parse_units(*units, c.units);
  if (auto pairs = top.sub("pairs")) {
    parse_pairs(*pairs, c.units, c.pairs);
    for (const char* scene : {"box", "initial", "film", "field"}) {
      if (const auto* node = root.get(scene)) {
        throw top.error(node, scene, "a [pairs] case has no scene; remove it");
      }
    }
  } else {
    parse_box(top.require_sub("box"), c.units, c.box);
    if (auto field = top.sub("field")) parse_field(*field, c.units, c.box, c.field);
    if (auto experiment = top.sub("experiment")) {
      const toml::table* models = nullptr;
      if (const auto* m = experiment->table().get("models")) models = m->as_table();
      parse_experiment(*experiment, c.units, file_for_messages, models, c.experiment);
      if (auto initial = top.sub("initial")) {
        parse_initial(*initial, c.units, file_for_messages, c.initial);
        if (c.initial.source != InitialSource::film) {
          throw top.error(initial->table().get("source"), "initial.source",
                          "an experiment's initial state is measured on its film: source = \"film\" (or no "
                          "[initial] table)");
        }
      } else {
        c.initial.source = InitialSource::film;
      }
    } else {
      parse_initial(top.require_sub("initial"), c.units, file_for_messages, c.initial);
      if (c.initial.source == InitialSource::film) {
        throw top.error(nullptr, "initial.source",
                        "\"film\" is the state measured on an experiment's film: the case needs an "
                        "[experiment] table");
      }
    }
    if (c.initial.source == InitialSource::release && !c.field.ramps.enabled) {
      throw top.error(nullptr, "field.ramps",
                      "missing: initial.source = \"release\" puts clusters on the ramps; give [field.ramps]");
    }
  }
  c.model.params = ParamTable(fmt::format("{}: model", file));
  if (auto model = top.sub("model")) parse_model(*model, c.model);
  if (auto run = top.sub("run")) {
    parse_run(*run, c.units, c.run, !c.is_pairs());
  } else if (!c.is_pairs()) {
    throw top.error(nullptr, "run", "missing, expected a [run] table");
  }
  if (auto film = top.sub("film")) {
    parse_film(*film, c.units, c.film);
    if (!(c.run.frame_interval > 0.0)) {
      throw top.error(
          nullptr, "run.frame_interval",
          "a filmed case ([film]) needs frames: set run.frame_interval to the camera's frame interval");
    }
  }
  if (const auto* targets = top.find("target")) {
    const auto* arr = targets->as_array();
    if (arr == nullptr || !arr->is_homogeneous(toml::node_type::table)) {
      throw top.error(targets, "target", "expected [[target]] tables");
    }
    for (std::size_t i = 0; i < arr->size(); ++i) {
      Section ts(*(*arr)[i].as_table(), fmt::format("target[{}]", i + 1), file);
      bool applies = true;
      auto t = parse_target(ts, static_cast<int>(i), c.units, c.variant, file_for_messages, applies);
      if (!c.is_experiment() && !t.side.empty()) {
        throw InputError(
            fmt::format("{}:{}: {}: side = \"{}\": only an experiment case ([experiment]) has sides", file,
                        t.line, t.label(), t.side));
      }
      if (c.is_experiment()) {
        if (t.side.empty()) t.side = "model";
        const auto sides = c.sides();
        if (std::find(sides.begin(), sides.end(), t.side) == sides.end()) {
          throw InputError(fmt::format(
              "{}:{}: {}: side = \"{}\": not a side of this case{}; it has {}", file, t.line, t.label(),
              t.side, did_you_mean(t.side, std::vector<std::string_view>(sides.begin(), sides.end())),
              quoted_list(std::vector<std::string_view>(sides.begin(), sides.end()))));
        }
        if (t.side == "experiment" && t.source != TargetSource::piv) {
          throw InputError(fmt::format(
              "{}:{}: {}: side = \"experiment\" is measured by PIV only: expected source = \"piv\"", file,
              t.line, t.label()));
        }
        if (t.source == TargetSource::piv && t.side != "experiment" &&
            (t.side != "model" || !c.film.enabled)) {
          throw InputError(fmt::format(
              "{}:{}: {}: source = \"piv\" on side \"{}\": only the experiment and the filmed model "
              "([film]) have PIV",
              file, t.line, t.label(), t.side));
        }
      } else if (t.source == TargetSource::piv && !c.film.enabled) {
        throw InputError(
            fmt::format("{}:{}: {}: source = \"piv\" needs film, and the case has no [film] table", file,
                        t.line, t.label()));
      }
      if (applies) c.targets.push_back(std::move(t));
    }
  }
  top.finish();
  // Each model side is the case with its [experiment.models.<name>] table merged over it: parse every one
  // now, so that a bad key there is reported (file:line, key) before anything runs, not after the film.
  if (options.model_side.empty()) {
    for (const auto& side : c.experiment.models) {
      CaseOptions so = options;
      so.model_side = side;
      so.fallback_to_full = true;
      static_cast<void>(parse_case(text, file_for_messages, so));
    }
  }
  return c;
}

Case load_case(const std::filesystem::path& file, const CaseOptions& options) {
  return parse_case(read_text(file, "case file"), file, options);
}

Group parse_group(std::string_view text, const std::filesystem::path& file_for_messages,
                  const std::string& variant) {
  const std::string file = file_for_messages.string();
  toml::table root = parse_toml(text, file);
  Group g;
  g.file = file_for_messages;
  g.variant = variant;
  Section top(root, "", file);
  g.name = top.text("name").value_or(file_for_messages.parent_path().filename().string());
  g.description = top.text("description").value_or("");
  const auto* members = top.find("members");
  const auto* arr = members ? members->as_array() : nullptr;
  if (arr == nullptr || arr->size() < 2 || !arr->is_homogeneous(toml::node_type::string)) {
    throw top.error(members, "members",
                    "expected the names of at least two cases, e.g. [\"exp1\", \"exp2\"]");
  }
  for (const auto& m : *arr) {
    std::string name(m.as_string()->get());
    if (std::find(g.members.begin(), g.members.end(), name) != g.members.end()) {
      throw top.error(members, "members", fmt::format("'{}' is listed twice", name));
    }
    g.members.push_back(std::move(name));
  }
  if (auto units = top.sub("units")) parse_units(*units, g.units);
  const auto* targets = top.find("target");
  const auto* tarr = targets ? targets->as_array() : nullptr;
  if (tarr == nullptr || tarr->empty() || !tarr->is_homogeneous(toml::node_type::table)) {
    throw top.error(targets, "target", "expected [[target]] tables: a group is scored by its targets");
  }
  for (std::size_t i = 0; i < tarr->size(); ++i) {
    Section ts(*(*tarr)[i].as_table(), fmt::format("target[{}]", i + 1), file);
    bool applies = true;
    auto t = parse_target(ts, static_cast<int>(i), g.units, variant, file_for_messages, applies);
    if (applies) g.targets.push_back(std::move(t));
  }
  top.finish();
  return g;
}

Group load_group(const std::filesystem::path& file, const std::string& variant) {
  return parse_group(read_text(file, "group file"), file, variant);
}

std::vector<std::string> Case::sides() const {
  if (!is_experiment()) return {};
  std::vector<std::string> s{"experiment", "model"};
  s.insert(s.end(), experiment.models.begin(), experiment.models.end());
  if (experiment.true_state && !experiment.apparatus.empty()) s.emplace_back("true_state");
  return s;
}

std::string Case::resolved_toml() const {
  toml::table root;
  root.insert("name", name);
  root.insert("description", description);
  root.insert("variant", variant);
  if (!variant_why.empty()) root.insert("variant_why", variant_why);
  root.insert("units", toml::table{{"system", "reduced"},
                                   {"sigma_cm", units.sigma_cm},
                                   {"sound_speed_cm_s", units.sound_speed_cm_s}});
  if (is_pairs()) {
    root.insert("pairs", toml::table{{"count", pairs.count},
                                     {"speed", toml::array{pairs.speed_lo, pairs.speed_hi}},
                                     {"impact_parameter", toml::array{pairs.impact_lo, pairs.impact_hi}},
                                     {"seed", static_cast<std::int64_t>(pairs.seed)}});
  } else {
    root.insert("box",
                toml::table{{"width", box.width}, {"height", box.height}, {"walls", to_string(box.walls)}});
    if (field.enabled) {
      toml::table f{{"g", field.g}, {"tilt", toml::array{field.tilt_x, field.tilt_y}}};
      if (field.ramps.enabled) {
        f.insert("ramps",
                 toml::table{{"plate", toml::array{field.ramps.plate_width, field.ramps.plate_height}},
                             {"angle_deg", field.ramps.angle_deg}});
      }
      root.insert("field", std::move(f));
    }
    toml::table init{{"source", to_string(initial.source)}, {"max_overlap", initial.max_overlap}};
    if (initial.source == InitialSource::csv) {
      init.insert("file", initial.csv_file.string());
    } else if (initial.source == InitialSource::film) {
      // measured by the pipeline: nothing more to say
    } else if (initial.source == InitialSource::release) {
      toml::array list;
      for (const auto& r : initial.release) {
        list.push_back(toml::table{{"n", r.n},
                                   {"side", to_string(r.side)},
                                   {"up_slope", r.up_slope},
                                   {"offset", r.offset},
                                   {"seed", static_cast<std::int64_t>(r.seed)},
                                   {"gap", r.gap},
                                   {"radius_spread", r.radius_spread}});
      }
      init.insert("release", toml::table{{"cluster", std::move(list)}});
    } else {
      const auto& k = initial.clusters;
      toml::table cl{{"shape", to_string(k.shape)},
                     {"packing", to_string(k.packing)},
                     {"phi0", k.phi0},
                     {"jitter", k.jitter},
                     {"seed", static_cast<std::int64_t>(k.seed)},
                     {"v0", k.v0},
                     {"gap", k.gap}};
      if (k.n > 0) {
        cl.insert("n", k.n);
        cl.insert("aspect", k.aspect);
      } else {
        cl.insert("semi_axes", toml::array{k.semi_axis_x, k.semi_axis_y});
      }
      init.insert("clusters", std::move(cl));
    }
    root.insert("initial", std::move(init));
  }
  toml::table law_table{{"law", model.law}};
  for (const auto& [k, v] : model.params.values())
    law_table.insert(k, v);
  root.insert("model", std::move(law_table));
  toml::table r{{"t_end", run.t_end},
                {"steps_per_contact", run.steps_per_contact},
                {"friction_dt_fraction", run.friction_dt_fraction},
                {"observe_interval", run.observe_interval},
                {"frame_interval", run.frame_interval},
                {"threads", run.threads}};
  if (run.impact_time) r.insert("impact_time", *run.impact_time);
  if (run.dt) {
    r.insert("dt", *run.dt);
  } else {
    r.insert("dt", run.adaptive ? "adaptive" : "auto");
  }
  // Echoed only when not the default, so that the default's resolved text (and case hashes) do not move.
  if (run.dt_max > 0.0) r.insert("dt_max", run.dt_max);
  if (run.integrator != Integrator::verlet) r.insert("integrator", std::string(to_string(run.integrator)));
  if (run.onset != Onset::none) r.insert("onset", std::string(to_string(run.onset)));
  if (run.max_overlap_fraction != 0.1) r.insert("max_overlap_fraction", run.max_overlap_fraction);
  if (run.skin != std::optional<double>(default_skin)) {
    if (run.skin) {
      r.insert("skin", *run.skin);
    } else {
      r.insert("skin", "auto");
    }
  }
  root.insert("run", std::move(r));
  if (film.enabled) {
    const auto& m = film.imperfections;
    root.insert("film",
                toml::table{{"px_per_cm", film.px_per_cm},
                            {"size", toml::array{film.width, film.height}},
                            {"start", film.start},
                            {"imperfections", toml::table{{"texture", m.texture},
                                                          {"texture_spots", m.texture_spots},
                                                          {"noise", m.noise},
                                                          {"brightness_spread", m.brightness_spread},
                                                          {"opacity_min", m.opacity_min},
                                                          {"background", m.background},
                                                          {"background_gradient", m.background_gradient},
                                                          {"vignette", m.vignette},
                                                          {"exposure", m.exposure},
                                                          {"blur_samples", m.blur_samples},
                                                          {"seed", static_cast<std::int64_t>(m.seed)}}}});
  }
  if (experiment.enabled) {
    const auto& e = experiment;
    toml::table et;
    if (!e.film.empty()) et.insert("film", e.film.string());
    if (!e.apparatus.empty()) et.insert("apparatus", e.apparatus.string());
    if (e.px_per_cm) et.insert("px_per_cm", *e.px_per_cm);
    if (e.fps) et.insert("fps", *e.fps);
    et.insert("plate_origin", toml::array{e.plate_origin_x, e.plate_origin_y});
    if (e.impact_frame) {
      et.insert("impact_frame", *e.impact_frame);
    } else {
      et.insert("impact_frame", "auto");
    }
    et.insert("detect_frames", e.detect_frames);
    et.insert("ensemble", e.ensemble);
    et.insert("ensemble_seed", static_cast<std::int64_t>(e.ensemble_seed));
    et.insert("true_state", e.true_state);
    // The model sides by name: each side's own case, as run, is in its folder (docs/formats.md).
    if (!e.models.empty()) {
      toml::table models;
      for (std::size_t i = 0; i < e.models.size(); ++i)
        models.insert(e.models[i], toml::table{{"why", e.models_why[i]}});
      et.insert("models", std::move(models));
    }
    root.insert("experiment", std::move(et));
  }
  if (!targets.empty()) {
    toml::array list;
    for (const auto& t : targets) {
      toml::table tt{{"metric", t.metric}, {"index", t.index + 1}, {"source", to_string(t.source)}};
      if (t.is_range) {
        tt.insert("expected", toml::array{t.expected_lo, t.expected_hi});
      } else {
        tt.insert("expected", t.expected_lo);
      }
      tt.insert("tolerance", t.tolerance);
      if (t.baseline_tolerance) tt.insert("baseline_tolerance", *t.baseline_tolerance);
      if (t.expect == Expectation::fail) tt.insert("expect", "fail");
      if (!t.reason.empty()) tt.insert("reason", t.reason);
      tt.insert("units", keyword_name(system_choices, t.units));
      if (!t.side.empty()) tt.insert("side", t.side);
      for (const auto& entry : t.keys) {
        const auto& k = entry.first;  // a named variable: clang 14 cannot capture a structured binding
        const auto& v = entry.second;
        std::visit(
            [&tt, &k](const auto& x) {
              using X = std::decay_t<decltype(x)>;
              if constexpr (std::is_same_v<X, std::vector<double>>) {
                toml::array a;
                for (const double e : x)
                  a.push_back(e);
                tt.insert(k, std::move(a));
              } else {
                tt.insert(k, x);
              }
            },
            v.value);
      }
      list.push_back(std::move(tt));
    }
    root.insert("target", std::move(list));
  }
  std::ostringstream os;
  os << toml::toml_formatter{root};
  return os.str();
}

}  // namespace gb::core
