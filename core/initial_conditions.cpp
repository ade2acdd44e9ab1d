// SPDX-License-Identifier: MIT
#include "core/initial_conditions.hpp"

#include <charconv>
#include <cmath>
#include <fstream>
#include <map>
#include <optional>
#include <sstream>
#include <unordered_map>

#include "core/atomic_file.hpp"
#include "core/error.hpp"
#include "core/strings.hpp"

namespace gb::core {

void InitialConditions::push_back(std::int64_t i, double x0, double y0, double vx0, double vy0, double w0,
                                  double r0) {
  id.push_back(i);
  x.push_back(x0);
  y.push_back(y0);
  vx.push_back(vx0);
  vy.push_back(vy0);
  omega.push_back(w0);
  radius.push_back(r0);
}

namespace {

struct Scales {
  double length = 1.0, velocity = 1.0, angular = 1.0;  // multiply file values to get reduced
};

Scales parse_units_line(std::string_view line, const Units& u, const std::string& where) {
  Scales s;
  std::map<std::string, std::string, std::less<>> kv;
  for (auto item : split_fields(line, ' ')) {
    if (item.empty()) continue;
    const auto eq = item.find('=');
    if (eq == std::string_view::npos) {
      throw InputError(fmt::format("{}: units line: '{}' is not key=value", where, item));
    }
    kv[std::string(item.substr(0, eq))] = std::string(item.substr(eq + 1));
  }
  const auto pick = [&](const char* key, const char* reduced, const char* physical, double physical_scale) {
    const auto it = kv.find(key);
    if (it == kv.end()) throw InputError(fmt::format("{}: units line: missing '{}='", where, key));
    if (it->second == reduced) return 1.0;
    if (it->second == physical) return physical_scale;
    throw InputError(fmt::format("{}: units line: {}={}: expected '{}' or '{}'", where, key, it->second,
                                 reduced, physical));
  };
  s.length = pick("length", "sigma", "cm", 1.0 / u.sigma_cm);
  s.velocity = pick("velocity", "sigma/tau", "cm/s", 1.0 / u.sound_speed_cm_s);
  s.angular = pick("angular_velocity", "rad/tau", "rad/s", u.tau_s());
  return s;
}

}  // namespace

InitialConditions read_initial_csv(const std::filesystem::path& file, const Units& units) {
  if (std::filesystem::is_directory(file)) {
    throw InputError(fmt::format("{}: is a folder, expected an initial-conditions CSV file", file.string()));
  }
  std::ifstream in(file);
  if (!in) throw IoError(fmt::format("{}: cannot open initial-conditions CSV", file.string()));
  const std::string name = file.string();
  std::string line;
  int line_no = 0;
  std::optional<Scales> scales;
  bool header_seen = false;
  InitialConditions ic;
  std::unordered_map<std::int64_t, int> id_line;  // id -> the line that gave it
  static constexpr std::string_view header[] = {"id", "x", "y", "vx", "vy", "omega", "radius"};
  while (std::getline(in, line)) {
    ++line_no;
    const auto where = fmt::format("{}:{}", name, line_no);
    auto text = trim(line);
    if (text.empty()) continue;
    if (text.front() == '#') {
      text.remove_prefix(1);
      text = trim(text);
      if (text.starts_with("units:")) scales = parse_units_line(trim(text.substr(6)), units, where);
      continue;
    }
    const auto fields = split_fields(text, ',');
    if (!header_seen) {
      if (fields.size() != 7 || !std::equal(fields.begin(), fields.end(), std::begin(header))) {
        throw InputError(
            fmt::format("{}: expected the header 'id,x,y,vx,vy,omega,radius', got '{}'", where, text));
      }
      if (!scales) {
        throw InputError(fmt::format(
            "{}: missing '# units: length=... velocity=... angular_velocity=...' line before the header",
            where));
      }
      header_seen = true;
      continue;
    }
    if (fields.size() != 7)
      throw InputError(fmt::format("{}: expected 7 fields, got {}", where, fields.size()));
    double v[7];
    for (int k = 0; k < 7; ++k) {
      const auto f = fields[static_cast<std::size_t>(k)];
      const auto [end, ec] = std::from_chars(f.data(), f.data() + f.size(), v[k]);
      if (ec != std::errc{} || end != f.data() + f.size() || !std::isfinite(v[k])) {
        throw InputError(
            fmt::format("{}: column '{}' = '{}': expected a finite number", where, header[k], f));
      }
    }
    // Ids up to 2^53 (exact in a double, and in the frames' id order); each disk once.
    if (v[0] != std::floor(v[0]) || std::fabs(v[0]) > 9007199254740992.0)
      throw InputError(
          fmt::format("{}: id = {}: expected an integer of magnitude <= 2^53", where, fields[0]));
    if (!(v[6] > 0.0)) throw InputError(fmt::format("{}: radius = {}: must be > 0", where, v[6]));
    const auto id = static_cast<std::int64_t>(v[0]);
    if (const auto [it, fresh] = id_line.emplace(id, line_no); !fresh) {
      throw InputError(fmt::format("{}: id = {}: duplicate, line {} has it already (each disk once)", where,
                                   id, it->second));
    }
    const double scaled[6] = {v[1] * scales->length,   v[2] * scales->length,  v[3] * scales->velocity,
                              v[4] * scales->velocity, v[5] * scales->angular, v[6] * scales->length};
    for (int k = 0; k < 6; ++k) {
      if (!std::isfinite(scaled[k])) {
        throw InputError(fmt::format("{}: column '{}' = '{}': out of range in reduced units", where,
                                     header[k + 1], fields[static_cast<std::size_t>(k + 1)]));
      }
    }
    ic.push_back(id, scaled[0], scaled[1], scaled[2], scaled[3], scaled[4], scaled[5]);
  }
  if (!header_seen) throw InputError(fmt::format("{}: no header line 'id,x,y,vx,vy,omega,radius'", name));
  if (ic.size() == 0) throw InputError(fmt::format("{}: no disks after the header", name));
  return ic;
}

void write_initial_csv(const std::filesystem::path& file, const InitialConditions& ic, const Units& u,
                       bool physical) {
  const double L = physical ? u.sigma_cm : 1.0;
  const double V = physical ? u.sound_speed_cm_s : 1.0;
  const double W = physical ? 1.0 / u.tau_s() : 1.0;
  std::ostringstream os;
  os << (physical ? "# units: length=cm velocity=cm/s angular_velocity=rad/s\n"
                  : "# units: length=sigma velocity=sigma/tau angular_velocity=rad/tau\n");
  os << "id,x,y,vx,vy,omega,radius\n";
  for (std::size_t i = 0; i < ic.size(); ++i) {
    os << fmt::format("{},{:.17g},{:.17g},{:.17g},{:.17g},{:.17g},{:.17g}\n", ic.id[i], ic.x[i] * L,
                      ic.y[i] * L, ic.vx[i] * V, ic.vy[i] * V, ic.omega[i] * W, ic.radius[i] * L);
  }
  write_text_atomically(file, os.str());
}

}  // namespace gb::core
