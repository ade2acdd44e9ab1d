// SPDX-License-Identifier: MIT
// The case model: a case.toml parsed once into typed structs, every key known, every default written here,
// every quantity converted to reduced units. The schema is documented in docs/cases.md.
#pragma once

#include <cstdint>
#include <filesystem>
#include <optional>
#include <string>
#include <vector>

#include "core/params.hpp"
#include "core/target.hpp"
#include "core/units.hpp"

namespace gb::core {

enum class Walls { specular, none };
enum class ClusterShape { circle, ellipse, half_disk };
enum class Packing { hex_expanded, random_sequential, hex_vacancies };
// film: measured from an experiment's film by the pipeline ([experiment]); the case itself cannot be run.
enum class InitialSource { clusters, csv, film };

std::string_view to_string(Walls);
std::string_view to_string(ClusterShape);
std::string_view to_string(Packing);
std::string_view to_string(InitialSource);

struct BoxSpec {
  double width = 0.0;  // sigma; the box is [0, width] x [0, height]
  double height = 0.0;
  Walls walls = Walls::specular;
};

// Two equal clusters, the left one moving at +v0 along x, the right one at -v0.
struct ClusterSpec {
  ClusterShape shape = ClusterShape::circle;
  int n = 0;                 // disks per cluster; 0 when the size is given by semi_axes
  double aspect = 1.0;       // ellipse: semi-axis along x over semi-axis along y (with n)
  double semi_axis_x = 0.0;  // sigma (with semi_axes)
  double semi_axis_y = 0.0;
  Packing packing = Packing::hex_expanded;
  double phi0 = 0.71;   // area fraction inside each cluster
  double jitter = 0.0;  // hex_expanded: random displacement, as a fraction of half the gap between neighbours
  std::uint64_t seed = 1;
  double v0 = 0.0;   // sigma/tau
  double gap = 0.0;  // smallest surface-to-surface distance between the two clusters, sigma
};

struct InitialSpec {
  InitialSource source = InitialSource::clusters;
  std::filesystem::path csv_file;  // absolute, for source = csv
  ClusterSpec clusters;
  double max_overlap = 1e-3;  // largest initial overlap tolerated, sigma
};

struct ModelSpec {
  std::string law = "hertz_viscoelastic";
  ParamTable params{"model"};  // the law's own parameters, reduced units; the law validates them
};

// Default auto step: t_c / 200. Chosen by tests/sim/collision_test.cpp: ε_n of a viscoelastic head-on
// collision (A = 10) converges only about as dt^1.2 (the damping force grows as sqrt(overlap) at the
// contact's onset), and 200 steps per contact keep it within 1e-3 of its converged value for impact speeds
// 1e-5 <= v <= 1e-3.
inline constexpr double default_steps_per_contact = 200.0;
inline constexpr double default_friction_dt_fraction = 0.5;

struct RunSpec {
  double t_end = 0.0;                                    // tau
  std::optional<double> dt;                              // tau; empty means auto
  double steps_per_contact = default_steps_per_contact;  // auto dt = t_c / steps_per_contact
  double friction_dt_fraction =
      default_friction_dt_fraction;  // auto dt <= this fraction of the friction branch's stability bound
  double observe_interval = 0.0;     // tau; 0 = every step
  double frame_interval = 0.0;       // tau; 0 = no frames
  int threads = 1;
  // The impact on this run's clock (tau), when it was measured (an experiment's film, or the model run from
  // the state measured on it); empty: found from the run (compare/inputs.hpp).
  std::optional<double> impact_time;
};

// [film.imperfections]: what makes a render look like the paper's film of dry ice (piv/render.hpp,
// Imperfections, documents each); all off by default (a perfect render).
struct FilmImperfections {
  double texture = 0.0;
  int texture_spots = 6;
  double noise = 0.0;  // grey levels
  double brightness_spread = 0.0;
  double opacity_min = 1.0;
  double background = 0.0;  // grey levels
  double background_gradient = 0.0;
  double vignette = 0.0;
  double exposure = 0.0;  // tau
  int blur_samples = 8;
  std::uint64_t seed = 1;
};

// [film]: the run is filmed as the experiment's camera would (render), and the film is measured (PIV), so
// that targets with source = "piv" have something to read. The frame rate is the run's frame interval.
struct FilmSpec {
  bool enabled = false;
  double px_per_cm = 12.5;  // the paper's camera (Sec. II)
  int width = 1200;         // px
  int height = 1200;
  double start = 0.0;  // tau: the first frame filmed (the film's clock starts there)
  FilmImperfections imperfections;
};

// [experiment]: the case is an experiment: a film (real, or made from an apparatus case: a reconstruction)
// measured by PIV and detection; the case's own model, box and run are the simulation seeded from what was
// measured (paper Sec. IV B-F). The pipeline (pipeline/experiment.hpp) runs the chain; docs/cases.md.
struct ExperimentSpec {
  bool enabled = false;
  std::filesystem::path film;       // absolute: frames (folder, video or frames.h5) of a real film, or
  std::filesystem::path apparatus;  // absolute: the apparatus case whose film is the experiment
  std::optional<double> px_per_cm;  // the camera, when the film does not say (cm, frames/s)
  std::optional<double> fps;
  double plate_origin_x = 0.0;  // sigma: the flat plate's lower-left corner in the film's coordinates
  double plate_origin_y = 0.0;
  std::optional<int> impact_frame;  // the first frame with contact; empty: found on the film
  int detect_frames = 5;            // frames before the impact used for velocities
  int ensemble = 0;                 // model runs from measured states perturbed within detect's errors
  std::uint64_t ensemble_seed = 1;
  bool true_state = true;                  // reconstructions: also run from the apparatus's true state
  std::vector<std::string> models;         // [experiment.models.<name>]: further model sides
  std::vector<std::string> models_why;     // each one's `why`
};

// [pairs]: isolated two-disk collisions (paper Sec. IV A), each its own short run, instead of a scene.
struct PairsSpec {
  int count = 0;                            // 0: not a pairs case
  double speed_lo = 0.0, speed_hi = 0.0;    // relative speed, uniform in [lo, hi] (sigma/tau)
  double impact_lo = 0.0, impact_hi = 1.0;  // impact parameter b / (2 sigma), uniform in [lo, hi)
  std::uint64_t seed = 1;
};

struct Case {
  std::filesystem::path file;  // where it was read from (for messages)
  std::string name;
  std::string description;
  // The variant this is ("full": the case as written; or a [variants.<name>] table applied over it) and why
  // that variant is still a fair test (the table's `why`).
  std::string variant = "full";
  std::string variant_why;
  std::vector<std::string> variants;  // the variants the case file defines, besides "full"
  Units units;
  BoxSpec box;
  InitialSpec initial;
  PairsSpec pairs;
  ModelSpec model;
  RunSpec run;
  FilmSpec film;
  ExperimentSpec experiment;
  std::vector<TargetSpec> targets;  // those that apply to `variant`

  bool is_pairs() const { return pairs.count > 0; }
  bool is_experiment() const { return experiment.enabled; }
  // The sides an experiment case scores: "experiment" (its film), "model" (the case's model), the
  // [experiment.models.<name>] sides, and "true_state" for a reconstruction. Empty for other cases.
  std::vector<std::string> sides() const;

  // The case as run, in reduced units and with every default filled in, the variant applied and only its
  // targets (each with its `units`): a valid case file of its own.
  std::string resolved_toml() const;
};

struct CaseOptions {
  // "full" (the case as written) or the name of one of its [variants.<name>] tables. A name the case does
  // not define falls back to "full" when fallback_to_full is set, and is an error otherwise.
  std::string variant = "full";
  bool fallback_to_full = false;
  // Overrides applied last, each "key.path=VALUE" with a TOML value (e.g. "model.A=0.5").
  std::vector<std::string> set;
  // An experiment case's [experiment.models.<name>] table applied over it after the variant (a model side);
  // empty: none.
  std::string model_side;
};

// Throws InputError ("file:line: key = value: what was expected") or IoError (unreadable file).
Case load_case(const std::filesystem::path& file, const CaseOptions& options = {});
Case parse_case(std::string_view text, const std::filesystem::path& file_for_messages,
                const CaseOptions& options = {});

}  // namespace gb::core
