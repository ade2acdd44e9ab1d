// SPDX-License-Identifier: MIT
#include "sim/checkpoint.hpp"

#include <fmt/core.h>
#include <unistd.h>

#include <charconv>
#include <cmath>
#include <system_error>

#include "core/error.hpp"
#include "core/h5.hpp"

namespace gb::sim {

namespace {

constexpr std::string_view checkpoint_prefix = "checkpoint-";

// The step of a complete checkpoint folder's name (checkpoint-<step>), or nothing.
std::optional<std::int64_t> checkpoint_step(const std::filesystem::path& p) {
  const std::string name = p.filename().string();
  if (name.rfind(checkpoint_prefix, 0) != 0) return std::nullopt;
  const char* first = name.data() + checkpoint_prefix.size();
  const char* last = name.data() + name.size();
  std::int64_t step = 0;
  const auto [end, err] = std::from_chars(first, last, step);
  if (err != std::errc() || end != last || first == last) return std::nullopt;
  return step;
}

// The State's per-disk double arrays by name, in State::double_arrays() order.
constexpr const char* state_names[] = {"x",      "y",    "vx",       "vy",      "angle",      "omega",
                                       "fx",     "fy",   "torque",   "pvx",     "pvy",        "pomega",
                                       "radius", "mass", "inv_mass", "inertia", "inv_inertia"};

}  // namespace

std::filesystem::path write_checkpoint(const std::filesystem::path& out_dir, const Checkpoint& cp,
                                       const std::filesystem::path& trajectory_part,
                                       const std::filesystem::path& observables_part) {
  namespace fs = std::filesystem;
  const fs::path final_dir = out_dir / fmt::format("{}{}", checkpoint_prefix, cp.step);
  const fs::path temp_dir = out_dir / fmt::format("{}{}.tmp-{}", checkpoint_prefix, cp.step, ::getpid());
  struct RemoveOnFailure {
    const fs::path& dir;
    bool done = false;
    ~RemoveOnFailure() {
      if (!done) {
        std::error_code ec;
        fs::remove_all(dir, ec);
      }
    }
  } guard{temp_dir};
  std::error_code ec;
  fs::remove_all(temp_dir, ec);
  fs::create_directories(temp_dir, ec);
  if (ec)
    throw IoError(
        fmt::format("{}: cannot create the checkpoint folder: {}", temp_dir.string(), ec.message()));
  const auto copy = [&](const fs::path& from, const char* name) {
    std::error_code e;
    fs::copy_file(from, temp_dir / name, fs::copy_options::overwrite_existing, e);
    if (e) {
      throw IoError(fmt::format("{}: cannot write the checkpoint's copy of {}: {}",
                                (temp_dir / name).string(), from.string(), e.message()));
    }
  };
  copy(trajectory_part, checkpoint_trajectory);
  copy(observables_part, checkpoint_observables);
  {
    const fs::path state_file = temp_dir / "state.h5";
    auto file = core::h5::create_file(state_file);
    const hid_t root = file.get();
    const auto& s = cp.state;
    const hsize_t dims[] = {s.size()};
    core::h5::write_dataset(root, "id", std::span<const std::int64_t>(s.id), dims);
    const auto arrays = s.double_arrays();
    for (std::size_t k = 0; k < arrays.size(); ++k)
      core::h5::write_dataset(root, state_names[k], *arrays[k], dims);
    core::h5::write_dataset(root, "reference_x", cp.reference_x, dims);
    core::h5::write_dataset(root, "reference_y", cp.reference_y, dims);
    core::h5::write_string_dataset(root, "case_toml", cp.case_toml);
    core::h5::write_attribute(root, "code_version", cp.code_version);
    core::h5::write_attribute(root, "step", cp.step);
    core::h5::write_attribute(root, "dt", cp.dt);
    core::h5::write_attribute(root, "threads", std::int64_t{cp.threads});
    core::h5::write_attribute(root, "frames", static_cast<std::int64_t>(cp.frames));
    core::h5::write_attribute(root, "observable_rows", static_cast<std::int64_t>(cp.observable_rows));
    core::h5::write_attribute(root, "last_recorded", std::int64_t{cp.last_recorded ? 1 : 0});
    core::h5::write_attribute(root, "E_T_initial", cp.E_T_initial);
    if (H5Fflush(root, H5F_SCOPE_GLOBAL) < 0)
      throw IoError(fmt::format("{}: cannot flush", state_file.string()));
  }
  fs::remove_all(final_dir, ec);
  fs::rename(temp_dir, final_dir, ec);
  if (ec) {
    throw IoError(
        fmt::format("{}: cannot rename from {}: {}", final_dir.string(), temp_dir.string(), ec.message()));
  }
  guard.done = true;
  remove_checkpoints(out_dir, final_dir);
  return final_dir;
}

std::optional<std::filesystem::path> latest_checkpoint(const std::filesystem::path& out_dir) {
  std::error_code ec;
  std::filesystem::directory_iterator it(out_dir, ec);
  if (ec) return std::nullopt;
  std::optional<std::filesystem::path> best;
  std::int64_t best_step = -1;
  for (const auto& entry : it) {
    const auto step = checkpoint_step(entry.path());
    if (!step || !entry.is_directory()) continue;
    if (*step > best_step) {
      best_step = *step;
      best = entry.path();
    }
  }
  return best;
}

Checkpoint read_checkpoint(const std::filesystem::path& folder) {
  const auto path = folder / "state.h5";
  if (!std::filesystem::is_regular_file(path)) {
    throw IoError(fmt::format("{}: not a checkpoint: no state.h5", folder.string()));
  }
  auto file = core::h5::open_file(path);
  const hid_t root = file.get();
  Checkpoint cp;
  const auto id = core::h5::read_int64s(root, "id");
  auto& s = cp.state;
  s.resize(id.size());
  s.id = id;
  const auto arrays = s.double_arrays();
  const auto read_n = [&](const char* name) {
    auto v = core::h5::read_doubles(root, name).data;
    if (v.size() != id.size()) {
      throw IoError(
          fmt::format("{}: /{} holds {} values for {} disks", path.string(), name, v.size(), id.size()));
    }
    return v;
  };
  for (std::size_t k = 0; k < arrays.size(); ++k)
    *arrays[k] = read_n(state_names[k]);
  cp.reference_x = read_n("reference_x");
  cp.reference_y = read_n("reference_y");
  cp.case_toml = core::h5::read_string_dataset(root, "case_toml");
  cp.code_version = core::h5::read_string_attribute(root, "code_version");
  const auto integer = [&](const char* name) {
    const double v = core::h5::read_double_attribute(root, name);
    if (!(v >= 0.0) || v != std::floor(v)) {
      throw IoError(fmt::format("{}: @{} = {}: expected an integer >= 0", path.string(), name, v));
    }
    return static_cast<std::int64_t>(v);
  };
  cp.step = integer("step");
  cp.dt = core::h5::read_double_attribute(root, "dt");
  cp.threads = static_cast<int>(integer("threads"));
  cp.frames = static_cast<std::size_t>(integer("frames"));
  cp.observable_rows = static_cast<std::size_t>(integer("observable_rows"));
  cp.last_recorded = integer("last_recorded") != 0;
  cp.E_T_initial = core::h5::read_double_attribute(root, "E_T_initial");
  return cp;
}

void remove_checkpoints(const std::filesystem::path& out_dir, const std::filesystem::path& keep) {
  std::error_code ec;
  std::filesystem::directory_iterator it(out_dir, ec);
  if (ec) return;
  std::vector<std::filesystem::path> doomed;
  for (const auto& entry : it) {
    if (checkpoint_step(entry.path()) && entry.path() != keep) doomed.push_back(entry.path());
  }
  for (const auto& p : doomed) {
    std::error_code rm;
    std::filesystem::remove_all(p, rm);
  }
}

}  // namespace gb::sim
