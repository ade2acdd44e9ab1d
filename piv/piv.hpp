// SPDX-License-Identifier: MIT
// PIV of granular frames, after Burton, Lu & Nagel, PRE 88, 062204 (2013), Sec. II: windows of ~80 % of a
// disk diameter, frame n correlated with frame n + 1, the mass of each window counted on the binarised image.
//
// Method (per frame pair):
//  1. Frame n is binarised at a fixed threshold (Otsu on the first frame unless given). The grid tiles the
//  frame
//     with step = window (1 - overlap); each window of side `window` is centred on its tile, and its mass is
//     the white pixels of the tile, so the masses of all windows sum to the white area of the frame.
//  2. Coarse pass (when the largest displacement exceeds the fine search): a 2-level image pyramid
//  (cv::pyrDown),
//     16 px windows there (64 px in the frame) searched over the whole largest displacement; outliers of that
//     predictor are replaced by their neighbours' median (it is only a predictor, never output).
//  3. Fine pass: each non-empty window's normalised cross-correlation (zero mean, unit variance) with frame
//     n + 1 over +-radius px around the predictor offset (window offset), integer peak, then the 3-point
//     Gaussian sub-pixel fit in x and y; then up to `refine_iterations` symmetric sub-pixel window shifts
//     (frame n resampled at -d/2, frame n + 1 at +d/2, least-squares step on the residual), which removes the
//     peak locking that the broad correlation peaks of uniform disks cause in the plain fit.
//  4. Flags (bits, 0 = valid): empty (no white pixel in the window: skipped), no_texture (window uniform:
//  wholly
//     inside one disk, so no correlation peak exists; no vector is made up), weak_peak (peak below min_peak),
//     border_peak (peak on the edge of the search even after a full-range retry), outlier (normalised median
//     test, Westerweel & Scarano, Exp. Fluids 39, 1096 (2005), residual / (median residual + eps) > threshold
//     over the 3 x 3 neighbours; the measured vector is kept, flagged, not replaced).
//     out_of_range (32: the displacement is past what the engine can measure, no vector kept): a valid vector
//     beyond max_displacement on either axis; or one whose predictor no coarse match backs (none of the up to
//     4 coarse windows it interpolates found a valid peak >= support_peak, or the predictor itself lies past
//     max_displacement) and which the window of 4 x the side (64 px at 16 px windows: the coarse window at
//     full resolution) does not confirm, its normalised correlation at the same displacement < confirm_peak.
//     A shift past the search makes a W-px window lock onto a neighbouring disk's edge with peaks of 0.9 and
//     more, its neighbours agreeing (so the median test passes it); a window of 3 disk diameters does not
//     repeat (tests/piv/range_test.cpp: before the rule every valid vector of a 31-60 px shift was wrong by
//     20-90 px).
// Displacements are in image pixels with image axes (x right, y DOWN); the pipeline (piv_run.hpp) converts to
// physical velocities with y up.
#pragma once

#include <cstdint>
#include <memory>
#include <optional>
#include <vector>

namespace cv {
class Mat;
}

namespace gb::piv {

enum Flag : std::int64_t {
  flag_valid = 0,
  flag_empty = 1,
  flag_no_texture = 2,
  flag_weak_peak = 4,
  flag_border_peak = 8,
  flag_outlier = 16,
  flag_out_of_range = 32,
};

enum class CorrelatorKind { direct, fft };

struct PivOptions {
  int window = 16;                 // px (the command derives it: 0.8 disk diameters by default)
  double overlap = 0.5;            // fraction of the window shared with the next one, [0, 0.9]
  double max_displacement = 25.0;  // px per frame the coarse pass must reach (default 1.25 disk diameters)
  int radius = 5;                  // fine search radius around the predictor, px
  std::optional<int> threshold;    // binarisation grey level; nullopt = Otsu on the first frame
  CorrelatorKind correlator = CorrelatorKind::direct;
  double min_texture = 3.0;       // grey-level standard deviation below which a window is uniform
  double min_peak = 0.3;          // smallest accepted normalised correlation peak
  double median_threshold = 2.0;  // normalised median test
  double median_epsilon = 0.1;    // px, the test's noise floor
  bool median_test = true;
  // out_of_range (step 4): a vector whose predictor no coarse match of at least support_peak backs must be
  // confirmed by the window of twice the side, normalised correlation >= confirm_peak (0: no confirmation)
  double support_peak = 0.8;
  double confirm_peak = 0.8;
  double refine_smoothing = 1.0;  // px, Gaussian sigma of the frames the refinement resamples
  int refine_iterations = 3;      // symmetric sub-pixel window-shift iterations (0 = plain Gaussian fit)
};

struct Grid {
  int rows = 0, cols = 0;
  int window = 0, step = 0;
  int width = 0, height = 0;  // frame size, px
  // Window centre in continuous image coordinates (pixel centres at +0.5).
  double centre_x(int col) const { return (col + 0.5) * step; }
  double centre_y(int row) const { return (row + 0.5) * step; }
};

struct PairField {             // [row][col], row-major
  std::vector<double> dx, dy;  // px per frame, image axes (y down); NaN where no vector was measured
  std::vector<double> peak;    // normalised correlation peak
  std::vector<double> mass;    // white pixels of the window's tile in frame n
  std::vector<std::int64_t> flag;
};

class PivEngine {
 public:
  // Throws InputError when the window does not fit the frame or an option is out of range.
  PivEngine(int width, int height, const PivOptions& options);
  ~PivEngine();
  PivEngine(const PivEngine&) = delete;
  PivEngine& operator=(const PivEngine&) = delete;

  const Grid& grid() const;
  int threshold() const;  // the binarisation level in use (known after the first frame)

  // Feeds the next frame (CV_8UC1, the declared size). From the second frame on, fills `out` with the pair
  // (previous, this) and returns true. Each frame is prepared once (pyramid, integrals, mask).
  bool push(const cv::Mat& frame, PairField& out);
  void reset();  // forget the previous frame

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

// Median of the positive distance-transform maxima of the binarised frame, times 2: the typical disk
// diameter, px. `threshold` < 0 means Otsu. Throws InputError naming `where` when no disk is found.
double measure_disk_diameter(const cv::Mat& frame, int threshold, const char* where);

}  // namespace gb::piv
