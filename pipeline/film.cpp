// SPDX-License-Identifier: MIT
#include "pipeline/film.hpp"

#include <fmt/format.h>
#include <unistd.h>

#include <chrono>

#include "compare/scorecard.hpp"
#include "core/atomic_file.hpp"
#include "core/error.hpp"
#include "core/version.hpp"
#include "pipeline/process.hpp"
#include "piv/piv_run.hpp"
#include "sim/run.hpp"

namespace gb::pipeline {

namespace fs = std::filesystem;

piv::RenderOptions render_options(const core::Case& c) {
  const double tau_s = c.units.tau_s();
  piv::RenderOptions ro;
  ro.camera.px_per_cm = c.film.px_per_cm;
  ro.camera.width = c.film.width;
  ro.camera.height = c.film.height;
  ro.start_s = c.film.start * tau_s;
  const auto& m = c.film.imperfections;
  auto& imp = ro.imperfections;
  imp.texture = m.texture;
  imp.texture_spots = m.texture_spots;
  imp.noise_sigma = m.noise;
  imp.brightness_spread = m.brightness_spread;
  imp.opacity_min = m.opacity_min;
  imp.background = m.background;
  imp.background_gradient = m.background_gradient;
  imp.vignette = m.vignette;
  imp.exposure_s = m.exposure * tau_s;
  imp.blur_samples = m.blur_samples;
  imp.seed = m.seed;
  return ro;
}

FilmStages film_and_piv(const core::Case& c, const fs::path& dir) {
  FilmStages s;
  auto t = std::chrono::steady_clock::now();
  const auto rs = piv::render_trajectory(dir / "trajectory.h5", dir / "frames.h5", render_options(c));
  s.render_s = seconds_since(t);
  s.frames = rs.frames;
  s.fps = rs.fps;
  t = std::chrono::steady_clock::now();
  const auto ps = piv::run_piv(dir / "frames.h5", dir / "piv.h5", piv::PivRunOptions{});
  s.piv_s = seconds_since(t);
  s.pairs = ps.pairs;
  s.window = ps.window;
  s.valid_fraction = ps.valid_fraction;
  return s;
}

ApparatusFilm apparatus_film(const core::Case& experiment, const fs::path& out_dir,
                             const PipelineControl& control) {
  core::CaseOptions ao;
  ao.variant = experiment.variant;
  ao.fallback_to_full = true;
  const core::Case app = core::load_case(experiment.experiment.apparatus, ao);
  if (!app.film.enabled) {
    throw InputError(fmt::format("{}: the apparatus of {} has no [film]: nothing to measure",
                                 app.file.string(), experiment.file.string()));
  }
  const std::string resolved = app.resolved_toml();
  // The film depends on the apparatus case and on the code that runs and renders it: keyed by both, the code
  // by the executable's bytes, so that a rebuilt simulator never reuses a film of the one before.
  const std::string executable_hash =
      control.executable.empty() ? std::string() : compare::fingerprint(file_text(control.executable));
  const std::string key =
      compare::fingerprint(fmt::format("{}\n{}\n{}", resolved, gb::version, executable_hash));
  const fs::path cache =
      control.film_cache.empty() ? fs::absolute(out_dir).parent_path() / "films" : control.film_cache;
  ApparatusFilm f;
  f.dir = cache / fmt::format("{}-{}", app.name, key);
  if (fs::exists(f.dir / "frames.h5") && fs::exists(f.dir / "trajectory.h5")) {
    f.cached = true;
    return f;
  }
  const auto start = std::chrono::steady_clock::now();
  const fs::path tmp = cache / fmt::format(".{}-{}.tmp-{}", app.name, key, ::getpid());
  fs::remove_all(tmp);
  fs::create_directories(tmp);
  core::write_text_atomically(tmp / "case.toml", resolved);
  sim::RunControl rc;
  rc.stop = control.stop;
  const auto r = sim::run_case(app, tmp, rc);
  if (r.interrupted) {
    fs::remove_all(tmp);
    f.interrupted = true;
    return f;
  }
  piv::render_trajectory(tmp / "trajectory.h5", tmp / "frames.h5", render_options(app));
  std::error_code ec;
  fs::rename(tmp, f.dir, ec);
  if (ec) {  // made meanwhile by another process: keep theirs
    fs::remove_all(tmp);
    if (!fs::exists(f.dir / "frames.h5")) {
      throw IoError(fmt::format("{}: cannot move the film into place: {}", f.dir.string(), ec.message()));
    }
  }
  f.seconds = seconds_since(start);
  return f;
}

}  // namespace gb::pipeline
