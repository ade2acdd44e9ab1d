// SPDX-License-Identifier: MIT
#include "piv/piv.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <limits>
#include <opencv2/core.hpp>
#include <opencv2/imgproc.hpp>
#include <variant>

#if defined(__SSE2__)
#include <emmintrin.h>
#endif

#include "core/error.hpp"
#include "piv/correlate.hpp"

namespace gb::piv {
namespace {

constexpr double nan = std::numeric_limits<double>::quiet_NaN();
constexpr int coarse_window = 16;  // px at the pyramid level
// Lattice aliasing in the coarse pass: of the correlation's local maxima within this of the best, the
// smallest displacement is taken. At the pyramid level the disks are 5 px and the correlation peak is sharper
// than a pixel, so the true peak, sampled off its sub-pixel maximum, can fall 0.10-0.16 below a lattice alias
// that happens to land on a whole pixel (measured at the jamming front of cases/default, 80-disk clusters at
// 52 cm/s: 17-20 of ~115 coarse windows aliased by ~-16 px with 0.1, making E_T +100 %; none with 0.15-0.25).
constexpr double coarse_alias_tolerance = 0.2;

struct Level {
  int pad = 0;
  cv::Mat padded;   // CV_8U, `pad` black pixels on every side
  cv::Mat paddedf;  // smoothed CV_32F copy for the sub-pixel refinement (fine level only; valid only in the
                    // region that windows with mass can read, see prepare())
};

// Integral of the binarised (unpadded) frame, stored only over the white pixels' bounding box: outside it the
// integral is that of the nearest point of the box (no white pixel above or left of it; all of them below or
// right), so at() clamps. Most of the frame is empty plate, and the whole-frame cv::integral was 6 % of a
// pair.
struct MaskIntegral {
  cv::Mat sum;  // CV_32S, (h + 1) x (w + 1)
  int x0 = 0, y0 = 0, w = 0, h = 0;
  int at(int y, int x) const { return sum.at<int>(std::clamp(y - y0, 0, h), std::clamp(x - x0, 0, w)); }
};

struct Prepared {
  Level fine, coarse;
  MaskIntegral mask_sum;
};

struct Buffers {  // sized once for the largest search; reused by every window
  std::vector<std::int16_t> templ;
  std::vector<double> plane;
  std::vector<std::int32_t> sum, sqsum;  // integral images of the search patch, (W + 2S + 1)^2
  std::vector<double> box_sum, box_var;  // per displacement: the patch's window sum and variance (x n)
};

struct WindowResult {
  double dx = nan, dy = nan, peak = 0.0;
  std::int64_t flag = flag_valid;
};

// Integral images (sum, sum of squares) of the search patch only: (W + 2S)^2 px, <= 4900 px * 255^2 fits
// int32. Cheaper than whole-frame integrals when most of the frame is empty plate.
inline void patch_integrals(const std::uint8_t* patch, int stride, int span, Buffers& buf) {
  const int m = span + 1;
  std::int32_t* s = buf.sum.data();
  std::int32_t* q = buf.sqsum.data();
  for (int x = 0; x < m; ++x)
    s[x] = q[x] = 0;
  for (int y = 0; y < span; ++y) {
    const std::uint8_t* p = patch + y * stride;
    std::int32_t* sr = s + (y + 1) * m;
    std::int32_t* qr = q + (y + 1) * m;
    const std::int32_t* su = s + y * m;
    const std::int32_t* qu = q + y * m;
    std::int32_t rs = 0, rq = 0;
    sr[0] = qr[0] = 0;
    for (int x = 0; x < span; ++x) {
      rs += p[x];
      rq += p[x] * p[x];
      sr[x + 1] = su[x + 1] + rs;
      qr[x + 1] = qu[x + 1] + rq;
    }
  }
}

inline double box(const std::vector<std::int32_t>& integral, int m, int x, int y, int w) {
  const std::int32_t* t = integral.data();
  return static_cast<double>(t[(y + w) * m + x + w] - t[y * m + x + w] - t[(y + w) * m + x] + t[y * m + x]);
}

// One window: template W x W at (x0, y0) of frame a (unpadded coordinates, may reach into the padding),
// search +-s around the integer offset (px, py) in frame b.
// hot loop body: no allocation, no virtual calls
template <class Corr>
WindowResult correlate_window(Corr& corr, const Level& a, const Level& b, int x0, int y0, int w, int px,
                              int py, int s, double min_texture, Buffers& buf, bool prefer_small = false) {
  WindowResult r;
  const int n_px = w * w;
  std::int64_t sum_t = 0, sum_t2 = 0;
  for (int y = 0; y < w; ++y) {
    const std::uint8_t* src = a.padded.ptr<std::uint8_t>(y0 + a.pad + y) + x0 + a.pad;
    std::int16_t* dst = buf.templ.data() + y * w;
    for (int x = 0; x < w; ++x) {
      dst[x] = src[x];
      sum_t += src[x];
      sum_t2 += src[x] * src[x];
    }
  }
  const double var_t =
      static_cast<double>(sum_t2) - static_cast<double>(sum_t) * static_cast<double>(sum_t) / n_px;
  if (var_t <= min_texture * min_texture * n_px) {
    r.flag = flag_no_texture;
    return r;
  }
  const int sx = x0 + px - s + b.pad, sy = y0 + py - s + b.pad;
  corr(buf.templ.data(), b.padded.ptr<std::uint8_t>(sy) + sx, static_cast<int>(b.padded.step[0]), w, s,
       buf.plane.data());
  const int n = 2 * s + 1;
  const int span = w + 2 * s;
  patch_integrals(b.padded.ptr<std::uint8_t>(sy) + sx, static_cast<int>(b.padded.step[0]), span, buf);
  const double mean_t = static_cast<double>(sum_t) / n_px;
  // Normalisation: the patch's box sums first (integer), then the division by the standard deviations as an
  // elementwise loop (SSE2 sqrt and div, two lanes; the scalar loop's sqrt/div latency was ~1/3 of this
  // function), then the arg max. Same values and the same first maximum as the fused loop.
  const int np = n * n;
  double* pl = buf.plane.data();
  double* bs = buf.box_sum.data();
  double* bv = buf.box_var.data();
  for (int j = 0; j < n; ++j) {
    for (int i = 0; i < n; ++i) {
      const double si = box(buf.sum, span + 1, i, j, w);
      bs[j * n + i] = si;
      bv[j * n + i] = box(buf.sqsum, span + 1, i, j, w) - si * si / n_px;
    }
  }
  int k0 = 0;
#if defined(__SSE2__)
  {
    const __m128d vt = _mm_set1_pd(var_t), mt = _mm_set1_pd(mean_t), tiny = _mm_set1_pd(1e-6);
    for (; k0 + 2 <= np; k0 += 2) {
      const __m128d c = _mm_loadu_pd(pl + k0), si = _mm_loadu_pd(bs + k0), vi = _mm_loadu_pd(bv + k0);
      const __m128d q = _mm_div_pd(_mm_sub_pd(c, _mm_mul_pd(mt, si)), _mm_sqrt_pd(_mm_mul_pd(vt, vi)));
      _mm_storeu_pd(pl + k0, _mm_and_pd(_mm_cmpgt_pd(vi, tiny), q));
    }
  }
#endif
  for (int k = k0; k < np; ++k)
    pl[k] = bv[k] > 1e-6 ? (pl[k] - mean_t * bs[k]) / std::sqrt(var_t * bv[k]) : 0.0;
  int best = -1;
  double best_v = -2.0;
  for (int k = 0; k < np; ++k) {
    if (pl[k] > best_v) {
      best_v = pl[k];
      best = k;
    }
  }
  if (prefer_small) {
    // A close-packed cluster is a lattice: its correlation has near-equal peaks one lattice vector apart. Of
    // the local maxima within coarse_alias_tolerance of the best, take the smallest displacement (the
    // predictor's job is the gross motion; an aliased predictor sends the fine search a lattice vector off,
    // where the fine correlation finds the alias again: a valid, wrong vector of ~one disk diameter).
    double best_d2 = 1e300;
    for (int j = 1; j < n - 1; ++j) {
      for (int i = 1; i < n - 1; ++i) {
        const double c = buf.plane[static_cast<std::size_t>(j * n + i)];
        if (c < best_v - coarse_alias_tolerance) continue;
        const double* q = buf.plane.data() + j * n + i;
        if (c < q[-1] || c < q[1] || c < q[-n] || c < q[n]) continue;
        const double d2 = (px - s + i) * (px - s + i) + (py - s + j) * (py - s + j);
        if (d2 < best_d2) {
          best_d2 = d2;
          best = j * n + i;
        }
      }
    }
    best_v = buf.plane[static_cast<std::size_t>(best)];
  }
  const int bi = best % n, bj = best / n;
  r.peak = best_v;
  if (bi == 0 || bj == 0 || bi == n - 1 || bj == n - 1) {
    r.flag = flag_border_peak;
    return r;
  }
  const double* p = buf.plane.data();
  const double ox = gaussian_peak_offset(p[best - 1], p[best], p[best + 1]);
  const double oy = gaussian_peak_offset(p[best - n], p[best], p[best + n]);
  r.dx = px - s + bi + ox;
  r.dy = py - s + bj + oy;
  return r;
}

// Symmetric sub-pixel refinement (iterative window shifting, central-difference offset): frame n is resampled
// (bilinear, as cv::getRectSubPix, on a Gaussian-smoothed float copy) at the window shifted by -d/2 and
// frame n + 1 at +d/2, and d is corrected by the least-squares (Lucas-Kanade) step that brings the two
// patches together, delta = G^-1 sum g (a - b), g the gradient of (a + b)/2. At the true shift of a pure
// translation both patches sample the same image points, so the fixed point is unbiased whatever the pattern;
// the 3-point Gaussian fit alone is biased by ~0.1 px on the broad, asymmetric correlation peaks of uniform
// disks with window edges cutting them. hot loop body: no allocation (the patches are sized once), no virtual
// calls
struct RefineBuffers {
  cv::Mat ta, tb;          // CV_32F, (W + 2) x (W + 2)
  std::vector<float> acc;  // 5 W per-column partial sums
};

// Bilinear resampling of a (size x size) patch whose top-left sample is at (x, y) of a CV_32F image, the
// arithmetic of cv::getRectSubPix (float weights) without its per-call overhead; the patch lies inside the
// image (the frames are padded by more than the largest displacement plus a window).
inline void sample_patch(const cv::Mat& img, double x, double y, cv::Mat& out) {
  const int ix = static_cast<int>(std::floor(x)), iy = static_cast<int>(std::floor(y));
  const float a = static_cast<float>(x - ix), b = static_cast<float>(y - iy);
  const float a11 = (1.f - a) * (1.f - b), a12 = a * (1.f - b), a21 = (1.f - a) * b, a22 = a * b;
  const int size = out.rows;
  for (int r = 0; r < size; ++r) {
    const float* s0 = img.ptr<float>(iy + r) + ix;
    const float* s1 = img.ptr<float>(iy + r + 1) + ix;
    float* d = out.ptr<float>(r);
    for (int c = 0; c < size; ++c)
      d[c] = s0[c] * a11 + s0[c + 1] * a12 + s1[c] * a21 + s1[c + 1] * a22;
  }
}

// One row of the refinement's normal equations into per-column sums; restrict lets the compiler vectorise.
inline void refine_row(const float* __restrict pa, const float* __restrict pb, const float* __restrict pau,
                       const float* __restrict pbu, const float* __restrict pad, const float* __restrict pbd,
                       int w, float* __restrict axx, float* __restrict axy, float* __restrict ayy,
                       float* __restrict abx, float* __restrict aby) {
  for (int x = 0; x < w; ++x) {
    const float gx = 0.25f * (pa[x + 1] - pa[x - 1] + pb[x + 1] - pb[x - 1]);
    const float gy = 0.25f * (pad[x] - pau[x] + pbd[x] - pbu[x]);
    const float e = pa[x] - pb[x];
    axx[x] += gx * gx;
    axy[x] += gx * gy;
    ayy[x] += gy * gy;
    abx[x] += gx * e;
    aby[x] += gy * e;
  }
}

void refine_window(const Level& a, const Level& b, int x0, int y0, int w, int iterations, RefineBuffers& rb,
                   WindowResult& r) {
  const double dx0 = r.dx, dy0 = r.dy;
  for (int it = 0; it < iterations; ++it) {
    // (W + 2)-px patches centred on the window, one pixel of margin for the gradients: the patch's top-left
    // sample sits at the window's top-left - 1 -+ d/2
    cv::Point2f ca(static_cast<float>(x0 + a.pad - 1 - 0.5 * r.dx),
                   static_cast<float>(y0 + a.pad - 1 - 0.5 * r.dy));
    cv::Point2f cb(static_cast<float>(x0 + b.pad - 1 + 0.5 * r.dx),
                   static_cast<float>(y0 + b.pad - 1 + 0.5 * r.dy));
    sample_patch(a.paddedf, ca.x, ca.y, rb.ta);
    sample_patch(b.paddedf, cb.x, cb.y, rb.tb);
    // Per-column partial sums (float, over at most W rows), combined in double at the end: an elementwise
    // loop over x that the compiler vectorises (a scalar FP reduction does not, without -ffast-math).
    float* axx = rb.acc.data();
    float* axy = axx + w;
    float* ayy = axy + w;
    float* abx = ayy + w;
    float* aby = abx + w;
    std::fill(rb.acc.begin(), rb.acc.end(), 0.0f);
    for (int y = 1; y <= w; ++y) {
      const float* pa = rb.ta.ptr<float>(y) + 1;
      const float* pb = rb.tb.ptr<float>(y) + 1;
      const float* pau = rb.ta.ptr<float>(y - 1) + 1;
      const float* pbu = rb.tb.ptr<float>(y - 1) + 1;
      const float* pad = rb.ta.ptr<float>(y + 1) + 1;
      const float* pbd = rb.tb.ptr<float>(y + 1) + 1;
      refine_row(pa, pb, pau, pbu, pad, pbd, w, axx, axy, ayy, abx, aby);
    }
    double gxx = 0.0, gxy = 0.0, gyy = 0.0, bx = 0.0, by = 0.0;
    for (int x = 0; x < w; ++x) {
      gxx += axx[x], gxy += axy[x], gyy += ayy[x], bx += abx[x], by += aby[x];
    }
    const double det = gxx * gyy - gxy * gxy;
    if (!(det > 1e-9 * (gxx + gyy) * (gxx + gyy)) || gxx + gyy <= 0.0) return;  // aperture: keep the fit
    // b(x) = a(x - s) with s the residual shift: a - b ~ g . s
    const double sx = (gyy * bx - gxy * by) / det, sy = (gxx * by - gxy * bx) / det;
    r.dx += sx;
    r.dy += sy;
    if (std::abs(r.dx - dx0) > 1.0 || std::abs(r.dy - dy0) > 1.0) {  // ran away from the correlation peak
      r.dx = dx0;
      r.dy = dy0;
      return;
    }
    if (std::abs(sx) < 0.005 && std::abs(sy) < 0.005) return;  // converged
  }
}

// The confirmation window's side, in fine windows: 4 W = 64 px at the default 16 px window, the coarse pass's
// window at full resolution (3.2 disk diameters). A W-px window sees one or two disk edges, which a disk
// nearby matches as well (a displacement past the search locks onto it with peaks of 0.9 and more); 2 W still
// confirmed 12-18 such vectors of ~400 per pair on a sparse random pattern at confirm_peak 0.9, 3 W 1-2 at
// 0.8, 4 W none (tests/piv/range_test.cpp).
constexpr int confirm_factor = 4;

// Normalised cross-correlation of the (4 W) x (4 W) window centred on the W x W window at (x0, y0) of frame a
// with frame b at the integer displacement (dx, dy): one value, not a plane. NaN when the larger window is
// uniform or would leave the padded frames.
double confirm_ncc(const Level& a, const Level& b, int x0, int y0, int w, int dx, int dy) {
  const int cw = confirm_factor * w;
  const int ax = x0 - (cw - w) / 2 + a.pad, ay = y0 - (cw - w) / 2 + a.pad;
  const int bx = ax - a.pad + b.pad + dx, by = ay - a.pad + b.pad + dy;
  if (ax < 0 || ay < 0 || bx < 0 || by < 0 || ax + cw > a.padded.cols || ay + cw > a.padded.rows ||
      bx + cw > b.padded.cols || by + cw > b.padded.rows)
    return nan;
  std::int64_t sa = 0, sb = 0, saa = 0, sbb = 0, sab = 0;
  for (int y = 0; y < cw; ++y) {
    const std::uint8_t* pa = a.padded.ptr<std::uint8_t>(ay + y) + ax;
    const std::uint8_t* pb = b.padded.ptr<std::uint8_t>(by + y) + bx;
    std::int32_t ra = 0, rb = 0, raa = 0, rbb = 0, rab = 0;
    for (int x = 0; x < cw; ++x) {
      const std::int32_t u = pa[x], v = pb[x];
      ra += u;
      rb += v;
      raa += u * u;
      rbb += v * v;
      rab += u * v;
    }
    sa += ra, sb += rb, saa += raa, sbb += rbb, sab += rab;
  }
  const double n = static_cast<double>(cw * cw);
  const double va = static_cast<double>(saa) - static_cast<double>(sa) * static_cast<double>(sa) / n;
  const double vb = static_cast<double>(sbb) - static_cast<double>(sb) * static_cast<double>(sb) / n;
  if (!(va > 1e-6) || !(vb > 1e-6)) return nan;
  return (static_cast<double>(sab) - static_cast<double>(sa) * static_cast<double>(sb) / n) /
         std::sqrt(va * vb);
}

double median_of(std::array<double, 8>& v, int n) {
  std::nth_element(v.begin(), v.begin() + n / 2, v.begin() + n);
  const double hi = v[static_cast<std::size_t>(n / 2)];
  if (n % 2) return hi;
  const double lo = *std::max_element(v.begin(), v.begin() + n / 2);
  return 0.5 * (lo + hi);
}

// Normalised median test over the 3 x 3 neighbours that are valid; returns true for an outlier.
bool median_outlier(const std::vector<double>& dx, const std::vector<double>& dy,
                    const std::vector<std::int64_t>& flag, int rows, int cols, int r, int c, double thr,
                    double eps, double* med_x, double* med_y) {
  std::array<double, 8> nx{}, ny{};
  int n = 0;
  for (int j = std::max(0, r - 1); j <= std::min(rows - 1, r + 1); ++j) {
    for (int i = std::max(0, c - 1); i <= std::min(cols - 1, c + 1); ++i) {
      const auto k = static_cast<std::size_t>(j * cols + i);
      if ((j == r && i == c) || flag[k] != flag_valid) continue;
      nx[static_cast<std::size_t>(n)] = dx[k];
      ny[static_cast<std::size_t>(n)] = dy[k];
      ++n;
    }
  }
  if (n < 3) return false;
  std::array<double, 8> rx{}, ry{};
  const double mx = median_of(nx, n), my = median_of(ny, n);
  for (int k = 0; k < n; ++k) {
    const auto ks = static_cast<std::size_t>(k);
    rx[ks] = std::abs(nx[ks] - mx);
    ry[ks] = std::abs(ny[ks] - my);
  }
  const double sx = median_of(rx, n), sy = median_of(ry, n);
  if (med_x) *med_x = mx;
  if (med_y) *med_y = my;
  const auto k = static_cast<std::size_t>(r * cols + c);
  return std::abs(dx[k] - mx) / (sx + eps) > thr || std::abs(dy[k] - my) / (sy + eps) > thr;
}

}  // namespace

struct PivEngine::Impl {
  PivOptions opt;
  Grid grid;
  int levels = 0;  // pyramid levels of the coarse pass; 0 = no coarse pass
  int coarse_radius = 0, full_radius = 0;
  int coarse_rows = 0, coarse_cols = 0, coarse_step = 0;
  int threshold = -1;
  bool have_prev = false;
  Prepared prev, cur;
  Buffers buf;
  RefineBuffers rbuf;
  std::vector<double> cdx, cdy;
  std::vector<std::int64_t> cflag;
  std::vector<double> csupport;  // per coarse window: its peak when it is a valid match, else 0
  std::variant<DirectCorrelator, FftCorrelator> corr;
  cv::Mat binary, ftmp;
  std::array<cv::Mat, 2> pyr_buf;  // one per pyramid level

  void prepare_level(const cv::Mat& img, int pad, Level& l) {
    l.pad = pad;
    cv::copyMakeBorder(img, l.padded, pad, pad, pad, pad, cv::BORDER_CONSTANT, cv::Scalar(0));
  }

  void prepare(const cv::Mat& frame, Prepared& p) {
    if (threshold < 0) {
      threshold =
          opt.threshold
              ? *opt.threshold
              : static_cast<int>(cv::threshold(frame, binary, 0, 1, cv::THRESH_BINARY | cv::THRESH_OTSU));
      threshold = std::clamp(threshold, 0, 254);
    }
    cv::threshold(frame, binary, threshold, 1, cv::THRESH_BINARY);
    const cv::Rect white = cv::boundingRect(binary);
    p.mask_sum.x0 = white.x, p.mask_sum.y0 = white.y, p.mask_sum.w = white.width, p.mask_sum.h = white.height;
    if (white.area() > 0) {
      cv::integral(binary(white), p.mask_sum.sum, CV_32S);
    } else {
      p.mask_sum.sum = cv::Mat::zeros(1, 1, CV_32S);
    }
    // room for the largest displacement and the confirmation window (confirm_ncc) around any window
    const int pad = 2 * full_radius + (confirm_factor / 2 + 1) * opt.window + 2;
    prepare_level(frame, pad, p.fine);
    if (opt.refine_iterations > 0) {
      // Band-limited copy for the refinement: sampled anti-aliased edges alias; a 1 px Gaussian makes the
      // bilinear resampling accurate to ~0.01 px. Only the part that the refinement can read is made: the
      // white pixels' bounding box grown by a window plus the largest displacement (the windows with mass of
      // this frame, and of the previous one, which lie within a displacement of this frame's white pixels),
      // plus the Gaussian's reach. On a 1200^2 frame of two clusters this is ~1/5 of the frame.
      const int grow = opt.window + full_radius + 4;
      const int reach = static_cast<int>(std::ceil(4.0 * opt.refine_smoothing)) + 1;
      const cv::Rect all(0, 0, p.fine.padded.cols, p.fine.padded.rows);
      if (p.fine.paddedf.size() != p.fine.padded.size()) {
        p.fine.paddedf = cv::Mat::zeros(p.fine.padded.size(), CV_32F);
        ftmp = cv::Mat::zeros(p.fine.padded.size(), CV_32F);
      }
      if (white.area() > 0) {
        const cv::Rect roi = cv::Rect(white.x + pad - grow, white.y + pad - grow, white.width + 2 * grow,
                                      white.height + 2 * grow) &
                             all;
        const cv::Rect src(roi.x - reach, roi.y - reach, roi.width + 2 * reach, roi.height + 2 * reach);
        const cv::Rect src_in = src & all;
        p.fine.padded(src_in).convertTo(ftmp(src_in), CV_32F);
        cv::GaussianBlur(ftmp(roi), p.fine.paddedf(roi), cv::Size(0, 0), opt.refine_smoothing);
      }
    }
    if (levels > 0) {
      // ping-pong between two buffers of fixed sizes (no allocation per frame)
      const cv::Mat* src = &frame;
      for (int k = 0; k < levels; ++k) {
        cv::Mat& dst = pyr_buf[static_cast<std::size_t>(k)];
        cv::pyrDown(*src, dst);
        src = &dst;
      }
      prepare_level(*src, coarse_radius + coarse_window + 2, p.coarse);
    }
  }

  template <class Corr>
  void coarse_pass(Corr& c) {
    const std::size_t n = static_cast<std::size_t>(coarse_rows * coarse_cols);
    cdx.assign(n, 0.0);
    cdy.assign(n, 0.0);
    cflag.assign(n, flag_valid);
    csupport.assign(n, 0.0);
    // hot loop: no allocation, no virtual calls
    for (int r = 0; r < coarse_rows; ++r) {
      for (int col = 0; col < coarse_cols; ++col) {
        const int x0 = col * coarse_step + coarse_step / 2 - coarse_window / 2;
        const int y0 = r * coarse_step + coarse_step / 2 - coarse_window / 2;
        const auto k = static_cast<std::size_t>(r * coarse_cols + col);
        {  // no white pixel under the window (full-resolution mask): nothing to correlate, even on a noisy
           // plate
          const MaskIntegral& ms = prev.mask_sum;
          const int fx0 = std::clamp(x0 * (1 << levels), 0, grid.width),
                    fy0 = std::clamp(y0 * (1 << levels), 0, grid.height);
          const int fx1 = std::clamp((x0 + coarse_window) * (1 << levels), 0, grid.width);
          const int fy1 = std::clamp((y0 + coarse_window) * (1 << levels), 0, grid.height);
          if (ms.at(fy1, fx1) - ms.at(fy0, fx1) - ms.at(fy1, fx0) + ms.at(fy0, fx0) == 0) {
            cflag[k] = flag_empty;
            cdx[k] = cdy[k] = nan;
            continue;
          }
        }
        const WindowResult w = correlate_window(c, prev.coarse, cur.coarse, x0, y0, coarse_window, 0, 0,
                                                coarse_radius, opt.min_texture, buf, true);
        cflag[k] = w.flag == flag_valid && w.peak < opt.min_peak ? flag_weak_peak : w.flag;
        csupport[k] = w.peak;
        cdx[k] = w.dx;
        cdy[k] = w.dy;
      }
    }
    // The predictor: outliers and holes take their valid neighbours' median (a few sweeps fill larger holes).
    for (int r = 0; r < coarse_rows; ++r) {
      for (int col = 0; col < coarse_cols; ++col) {
        const auto k = static_cast<std::size_t>(r * coarse_cols + col);
        if (cflag[k] == flag_valid && median_outlier(cdx, cdy, cflag, coarse_rows, coarse_cols, r, col,
                                                     opt.median_threshold, 0.25, nullptr, nullptr)) {
          cflag[k] = flag_outlier;
        }
      }
    }
    for (std::size_t k = 0; k < n; ++k) {  // support: the peak of a match that stood the median test
      if (cflag[k] != flag_valid) csupport[k] = 0.0;
    }
    for (int sweep = 0; sweep < 4; ++sweep) {
      bool changed = false;
      for (int r = 0; r < coarse_rows; ++r) {
        for (int col = 0; col < coarse_cols; ++col) {
          const auto k = static_cast<std::size_t>(r * coarse_cols + col);
          if (cflag[k] == flag_valid) continue;
          std::array<double, 8> nx{}, ny{};
          int m = 0;
          for (int j = std::max(0, r - 1); j <= std::min(coarse_rows - 1, r + 1); ++j) {
            for (int i = std::max(0, col - 1); i <= std::min(coarse_cols - 1, col + 1); ++i) {
              const auto q = static_cast<std::size_t>(j * coarse_cols + i);
              if (cflag[q] != flag_valid) continue;
              nx[static_cast<std::size_t>(m)] = cdx[q];
              ny[static_cast<std::size_t>(m)] = cdy[q];
              ++m;
            }
          }
          if (m == 0) continue;
          cdx[k] = median_of(nx, m);
          cdy[k] = median_of(ny, m);
          cflag[k] = -1;  // filled this sweep: valid for the next
          changed = true;
        }
      }
      for (auto& f : cflag)
        f = f == -1 ? flag_valid : f;
      if (!changed) break;
    }
    for (std::size_t k = 0; k < n; ++k) {
      if (cflag[k] != flag_valid) cdx[k] = cdy[k] = 0.0;
    }
  }

  // The predictor at (x, y) (bilinear in the coarse field, px), and its support: the largest coarse peak of
  // the (up to 4) coarse windows it interpolates that found a valid match themselves (0 when all were filled
  // in from neighbours, or when the predictor lies past max_displacement; 1 without a coarse pass, whose fine
  // search covers the whole range).
  void predict(double x, double y, int& px, int& py, double& support) const {
    if (levels == 0) {
      px = py = 0;
      support = 1.0;
      return;
    }
    const double f = static_cast<double>(1 << levels);
    const double u = std::clamp(x / (f * coarse_step) - 0.5, 0.0, coarse_cols - 1.0);
    const double v = std::clamp(y / (f * coarse_step) - 0.5, 0.0, coarse_rows - 1.0);
    const int i0 = std::min(static_cast<int>(u), coarse_cols - 1),
              j0 = std::min(static_cast<int>(v), coarse_rows - 1);
    const int i1 = std::min(i0 + 1, coarse_cols - 1), j1 = std::min(j0 + 1, coarse_rows - 1);
    const double a = u - i0, b = v - j0;
    auto at = [&](const std::vector<double>& g, int j, int i) {
      return g[static_cast<std::size_t>(j * coarse_cols + i)];
    };
    auto lerp = [&](const std::vector<double>& g) {
      return (1 - b) * ((1 - a) * at(g, j0, i0) + a * at(g, j0, i1)) +
             b * ((1 - a) * at(g, j1, i0) + a * at(g, j1, i1));
    };
    support = std::max({csupport[static_cast<std::size_t>(j0 * coarse_cols + i0)],
                        csupport[static_cast<std::size_t>(j0 * coarse_cols + i1)],
                        csupport[static_cast<std::size_t>(j1 * coarse_cols + i0)],
                        csupport[static_cast<std::size_t>(j1 * coarse_cols + i1)]});
    const double lim = opt.max_displacement + 1.0;
    const double ux = f * lerp(cdx), uy = f * lerp(cdy);
    px = static_cast<int>(std::lround(std::clamp(ux, -lim, lim)));
    py = static_cast<int>(std::lround(std::clamp(uy, -lim, lim)));
    if (std::abs(ux) > opt.max_displacement || std::abs(uy) > opt.max_displacement)
      support = 0.0;  // the coarse motion is past the range: the fine search there backs nothing
  }

  // Step 4's out_of_range rule for a valid vector (piv.hpp): beyond max_displacement on either axis; or, when
  // no coarse match of at least support_peak backs the predictor, not confirmed by the window of 4 x the side
  // at the same displacement (its normalised correlation below confirm_peak).
  std::int64_t range_check(int x0, int y0, int w, const WindowResult& res, double support) const {
    if (std::abs(res.dx) > opt.max_displacement || std::abs(res.dy) > opt.max_displacement)
      return flag_out_of_range;
    if (support >= opt.support_peak || opt.confirm_peak <= 0.0) return flag_valid;
    const double q = confirm_ncc(prev.fine, cur.fine, x0, y0, w, static_cast<int>(std::lround(res.dx)),
                                 static_cast<int>(std::lround(res.dy)));
    return q >= opt.confirm_peak ? flag_valid : flag_out_of_range;
  }

  template <class Corr>
  void fine_pass(Corr& c, PairField& out) {
    const Grid& g = grid;
    const int w = g.window;
    // hot loop: no allocation, no virtual calls
    for (int r = 0; r < g.rows; ++r) {
      for (int col = 0; col < g.cols; ++col) {
        const auto k = static_cast<std::size_t>(r * g.cols + col);
        // tile mass (the tiles partition the frame)
        const int tx0 = col * g.step, ty0 = r * g.step;
        const int tx1 = std::min(tx0 + g.step, g.width), ty1 = std::min(ty0 + g.step, g.height);
        const MaskIntegral& m = prev.mask_sum;
        out.mass[k] = static_cast<double>(m.at(ty1, tx1) - m.at(ty0, tx1) - m.at(ty1, tx0) + m.at(ty0, tx0));
        // window, centred on its tile
        const int x0 = tx0 + g.step / 2 - w / 2, y0 = ty0 + g.step / 2 - w / 2;
        const int wx0 = std::clamp(x0, 0, g.width), wy0 = std::clamp(y0, 0, g.height);
        const int wx1 = std::clamp(x0 + w, 0, g.width), wy1 = std::clamp(y0 + w, 0, g.height);
        const int white = m.at(wy1, wx1) - m.at(wy0, wx1) - m.at(wy1, wx0) + m.at(wy0, wx0);
        out.dx[k] = out.dy[k] = nan;
        out.peak[k] = 0.0;
        if (white == 0) {
          out.flag[k] = flag_empty;
          continue;
        }
        if (white == (wx1 - wx0) * (wy1 - wy0) && x0 >= 0 && y0 >= 0 && x0 + w <= g.width &&
            y0 + w <= g.height) {
          out.flag[k] = flag_no_texture;
          continue;
        }
        int px = 0, py = 0;
        double support = 0.0;
        predict(g.centre_x(col), g.centre_y(r), px, py, support);
        WindowResult res =
            correlate_window(c, prev.fine, cur.fine, x0, y0, w, px, py, opt.radius, opt.min_texture, buf);
        if (res.flag == flag_border_peak && full_radius > opt.radius) {
          res = correlate_window(c, prev.fine, cur.fine, x0, y0, w, 0, 0, full_radius, opt.min_texture, buf);
        }
        if (res.flag == flag_valid && opt.refine_iterations > 0) {
          refine_window(prev.fine, cur.fine, x0, y0, w, opt.refine_iterations, rbuf, res);
        }
        if (res.flag == flag_valid && res.peak < opt.min_peak) res.flag = flag_weak_peak;
        if (res.flag == flag_valid) res.flag = range_check(x0, y0, w, res, support);
        if (res.flag == flag_border_peak || res.flag == flag_no_texture || res.flag == flag_out_of_range)
          res.dx = res.dy = nan;
        out.dx[k] = res.dx;
        out.dy[k] = res.dy;
        out.peak[k] = res.peak;
        out.flag[k] = res.flag;
      }
    }
    if (!opt.median_test) return;
    for (int r = 0; r < g.rows; ++r) {
      for (int col = 0; col < g.cols; ++col) {
        const auto k = static_cast<std::size_t>(r * g.cols + col);
        if (out.flag[k] == flag_valid &&
            median_outlier(out.dx, out.dy, out.flag, g.rows, g.cols, r, col, opt.median_threshold,
                           opt.median_epsilon, nullptr, nullptr)) {
          out.flag[k] = -flag_outlier;  // marked; neighbours still see it as valid during this sweep
        }
      }
    }
    for (auto& f : out.flag)
      f = f == -flag_outlier ? flag_outlier : f;
  }
};

PivEngine::PivEngine(int width, int height, const PivOptions& o) : impl_(std::make_unique<Impl>()) {
  Impl& m = *impl_;
  m.opt = o;
  if (o.window < 4) throw InputError(fmt::format("piv: window = {} px: must be at least 4 px", o.window));
  if (o.window > width || o.window > height) {
    throw InputError(
        fmt::format("piv: window = {} px is larger than the {}x{} px frame", o.window, width, height));
  }
  if (!(o.overlap >= 0.0 && o.overlap <= 0.9)) {
    throw InputError(fmt::format("piv: overlap = {}: must be in [0, 0.9]", o.overlap));
  }
  if (!(o.max_displacement >= 0.0 && o.max_displacement <= 0.5 * std::min(width, height))) {
    throw InputError(
        fmt::format("piv: max_displacement = {} px: must be in [0, half the frame]", o.max_displacement));
  }
  if (o.radius < 1 || o.radius > 64)
    throw InputError(fmt::format("piv: radius = {} px: must be in [1, 64]", o.radius));
  if (!(o.support_peak >= 0.0 && o.support_peak <= 1.0) ||
      !(o.confirm_peak >= 0.0 && o.confirm_peak <= 1.0)) {
    throw InputError(fmt::format("piv: support_peak = {}, confirm_peak = {}: must be in [0, 1]",
                                 o.support_peak, o.confirm_peak));
  }
  if (o.threshold && (*o.threshold < 0 || *o.threshold > 254)) {
    throw InputError(fmt::format("piv: threshold = {}: must be in [0, 254] or otsu", *o.threshold));
  }
  Grid& g = m.grid;
  g.window = o.window;
  g.step = std::max(1, static_cast<int>(std::lround(o.window * (1.0 - o.overlap))));
  g.width = width;
  g.height = height;
  g.cols = (width + g.step - 1) / g.step;
  g.rows = (height + g.step - 1) / g.step;
  m.full_radius = std::max(o.radius, static_cast<int>(std::ceil(o.max_displacement)) + 1);
  if (o.max_displacement + 1.0 > o.radius) {
    m.levels = o.max_displacement > 8.0 ? 2 : 1;
    const double f = 1 << m.levels;
    m.coarse_radius = static_cast<int>(std::ceil(o.max_displacement / f)) + 1;
    m.coarse_step = coarse_window / 2;
    const int cw = (width + (1 << m.levels) - 1) >> m.levels, ch = (height + (1 << m.levels) - 1) >> m.levels;
    m.coarse_cols = std::max(1, (cw + m.coarse_step - 1) / m.coarse_step);
    m.coarse_rows = std::max(1, (ch + m.coarse_step - 1) / m.coarse_step);
  }
  m.rbuf.ta.create(o.window + 2, o.window + 2, CV_32F);
  m.rbuf.tb.create(o.window + 2, o.window + 2, CV_32F);
  m.rbuf.acc.assign(static_cast<std::size_t>(5 * o.window), 0.0f);
  const int max_w = std::max(o.window, coarse_window);
  const int max_r = std::max({m.full_radius, m.coarse_radius, o.radius});
  m.buf.templ.assign(static_cast<std::size_t>(max_w * max_w), 0);
  m.buf.plane.assign(static_cast<std::size_t>((2 * max_r + 1) * (2 * max_r + 1)), 0.0);
  m.buf.sum.assign(static_cast<std::size_t>((max_w + 2 * max_r + 1) * (max_w + 2 * max_r + 1)), 0);
  m.buf.sqsum.assign(m.buf.sum.size(), 0);
  m.buf.box_sum.assign(m.buf.plane.size(), 0.0);
  m.buf.box_var.assign(m.buf.plane.size(), 0.0);
  if (o.correlator == CorrelatorKind::fft) m.corr = FftCorrelator{};
}

PivEngine::~PivEngine() = default;

const Grid& PivEngine::grid() const {
  return impl_->grid;
}
int PivEngine::threshold() const {
  return impl_->threshold;
}
void PivEngine::reset() {
  impl_->have_prev = false;
}

bool PivEngine::push(const cv::Mat& frame, PairField& out) {
  Impl& m = *impl_;
  GB_ASSERT(frame.type() == CV_8UC1 && frame.cols == m.grid.width && frame.rows == m.grid.height,
            "frame {}x{} type {} for a {}x{} engine", frame.cols, frame.rows, frame.type(), m.grid.width,
            m.grid.height);
  std::swap(m.prev, m.cur);
  m.prepare(frame, m.cur);
  if (!m.have_prev) {
    m.have_prev = true;
    return false;
  }
  const std::size_t n = static_cast<std::size_t>(m.grid.rows * m.grid.cols);
  out.dx.resize(n);
  out.dy.resize(n);
  out.peak.resize(n);
  out.mass.resize(n);
  out.flag.resize(n);
  // one dispatch per frame pair (G6)
  std::visit(
      [&](auto& c) {
        if (m.levels > 0) m.coarse_pass(c);
        m.fine_pass(c, out);
      },
      m.corr);
  return true;
}

double measure_disk_diameter(const cv::Mat& frame, int threshold, const char* where) {
  cv::Mat bin, dist, dil;
  if (threshold < 0) {
    cv::threshold(frame, bin, 0, 255, cv::THRESH_BINARY | cv::THRESH_OTSU);
  } else {
    cv::threshold(frame, bin, threshold, 255, cv::THRESH_BINARY);
  }
  cv::distanceTransform(bin, dist, cv::DIST_L2, cv::DIST_MASK_PRECISE);
  cv::dilate(dist, dil, cv::getStructuringElement(cv::MORPH_RECT, cv::Size(5, 5)));
  std::vector<float> peaks;
  for (int r = 0; r < dist.rows; ++r) {
    const float* d = dist.ptr<float>(r);
    const float* e = dil.ptr<float>(r);
    for (int c = 0; c < dist.cols; ++c) {
      if (d[c] >= 2.0f && d[c] >= e[c]) peaks.push_back(d[c]);
    }
  }
  if (peaks.empty())
    throw InputError(
        fmt::format("{}: no disk found to measure the disk diameter; give it (disk_diameter_px)", where));
  std::nth_element(peaks.begin(), peaks.begin() + static_cast<std::ptrdiff_t>(peaks.size() / 2), peaks.end());
  // The distance to the nearest black pixel centre underestimates the radius by ~half a pixel.
  return 2.0 * (peaks[peaks.size() / 2] + 0.5);
}

}  // namespace gb::piv
