// SPDX-License-Identifier: MIT
// Checkpoints of a run (`granbench run`, sim/run.cpp): the whole state a run needs to continue bit for bit,
// and the outputs written up to it.
//
// A checkpoint is the folder OUT/checkpoint-<step>/ beside the outputs:
//   state.h5               the simulation's state in its own disk order (positions, velocities, angles,
//   spins,
//                          forces and torques of the last evaluation, the predicted velocities the forces
//                          saw, radii, masses, inertias, ids), the neighbour list's reference positions, the
//                          step, dt, the thread count, the resolved case, the code version, and the
//                          observers' state (frames and observation rows written, whether the last step was
//                          recorded, E_T at t = 0). The law has no history and the run no RNG, so this is
//                          all.
//   trajectory.h5.part     trajectory.h5 as it stood at that step (/parameters@complete = 0)
//   observables.csv.part   observables.csv as it stood
// It is written under OUT/checkpoint-<step>.tmp-<pid>/ and renamed when complete; then the older
// checkpoints are removed, so a kill at any moment leaves the last complete checkpoint (and maybe a stale
// temporary folder, which core::remove_stale_temporaries removes on the next run).
#pragma once

#include <cstdint>
#include <filesystem>
#include <optional>
#include <string>
#include <vector>

#include "sim/state.hpp"

namespace gb::sim {

struct Checkpoint {
  std::int64_t step = 0;
  double dt = 0.0;  // tau
  int threads = 1;
  std::string case_toml;     // the resolved case (core::Case::resolved_toml)
  std::string code_version;  // gb::version of the run that wrote it
  State state;
  std::vector<double> reference_x, reference_y;  // the neighbour list's positions at its last build, sigma
  std::size_t frames = 0;                        // frames in trajectory.h5.part
  std::size_t observable_rows = 0;               // rows of each observable in trajectory.h5.part
  bool last_recorded = true;                     // whether the last step was an observation
  double E_T_initial = 0.0;                      // m sigma^2/tau^2
};

inline constexpr const char* checkpoint_trajectory = "trajectory.h5.part";
inline constexpr const char* checkpoint_observables = "observables.csv.part";

// Writes out_dir/checkpoint-<cp.step>/ with copies of the run's partial outputs (`trajectory_part`,
// `observables_part`: the writers' temporary files, flushed), then removes the older checkpoints. Throws
// IoError (and leaves no temporary folder) when a write fails.
std::filesystem::path write_checkpoint(const std::filesystem::path& out_dir, const Checkpoint& cp,
                                       const std::filesystem::path& trajectory_part,
                                       const std::filesystem::path& observables_part);

// The complete checkpoint of out_dir with the highest step, if any.
std::optional<std::filesystem::path> latest_checkpoint(const std::filesystem::path& out_dir);

// Reads folder/state.h5; IoError naming the file when it is not a checkpoint.
Checkpoint read_checkpoint(const std::filesystem::path& folder);

// Removes every checkpoint folder of out_dir except `keep` (none when empty).
void remove_checkpoints(const std::filesystem::path& out_dir, const std::filesystem::path& keep = {});

}  // namespace gb::sim
