// SPDX-License-Identifier: MIT
// Filming a run as the case's camera would ([film]: render, then PIV), and the film of an experiment's
// apparatus, made once and cached.
#pragma once

#include <filesystem>

#include "core/case.hpp"
#include "pipeline/pipeline.hpp"
#include "piv/render.hpp"

namespace gb::pipeline {

// The renderer's options of a case's [film]: camera, first frame, imperfections (times converted to s).
piv::RenderOptions render_options(const core::Case& c);

struct FilmStages {
  std::size_t frames = 0, pairs = 0;
  double fps = 0.0;
  int window = 0;
  double valid_fraction = 0.0;
  double render_s = 0.0, piv_s = 0.0;
};

// DIR/trajectory.h5 -> DIR/frames.h5 (render) -> DIR/piv.h5 (PIV).
FilmStages film_and_piv(const core::Case& c, const std::filesystem::path& dir);

struct ApparatusFilm {
  std::filesystem::path dir;  // holds case.toml, trajectory.h5, frames.h5
  bool cached = false;
  bool interrupted = false;
  double seconds = 0.0;
};

// The film of `experiment`'s apparatus case (its variant when it has one, else as written): the apparatus
// run and rendered into FILMS/<apparatus name>-<fingerprint of its resolved case and the code version>,
// where FILMS is control.film_cache or the run folder's parent's films/. A film already there is reused; a
// new one is made in a temporary folder renamed into place when complete.
ApparatusFilm apparatus_film(const core::Case& experiment, const std::filesystem::path& out_dir,
                             const PipelineControl& control);

}  // namespace gb::pipeline
