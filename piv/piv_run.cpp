// SPDX-License-Identifier: MIT
#include "piv/piv_run.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <memory>
#include <numbers>
#include <opencv2/core.hpp>
#include <string>

#include "core/atomic_file.hpp"
#include "core/error.hpp"
#include "core/h5.hpp"
#include "core/progress.hpp"
#include "core/version.hpp"
#include "piv/frames.hpp"

namespace gb::piv {
namespace fs = std::filesystem;
namespace h5 = gb::core::h5;

namespace {

struct Pdf {
  double time = 0.0;
  std::vector<double> vx, vy, vx_edges, vy_edges;
};

void histogram(const std::vector<double>& v, const std::vector<double>& w, int bins,
               std::vector<double>& density, std::vector<double>& edges) {
  double vmax = 0.0;
  for (double x : v)
    vmax = std::max(vmax, std::abs(x));
  if (vmax == 0.0) vmax = 1.0;
  edges.resize(static_cast<std::size_t>(bins) + 1);
  for (int k = 0; k <= bins; ++k)
    edges[static_cast<std::size_t>(k)] = -vmax + 2.0 * vmax * k / bins;
  density.assign(static_cast<std::size_t>(bins), 0.0);
  double total = 0.0;
  for (std::size_t i = 0; i < v.size(); ++i) {
    const int b = std::clamp(static_cast<int>((v[i] + vmax) / (2.0 * vmax) * bins), 0, bins - 1);
    density[static_cast<std::size_t>(b)] += w[i];
    total += w[i];
  }
  const double width = 2.0 * vmax / bins;
  for (double& d : density)
    d = total > 0.0 ? d / (total * width) : 0.0;
}

// --- run_piv, stage 1: the options and what the frames say ------------------------------------------------
struct Setup {
  std::unique_ptr<FrameSource> source;
  FrameInfo info;    // as the frames carry it
  FrameInfo timing;  // with the options' camera scale and frame rate
  double px_per_cm = 0.0;
  double diameter = 0.0;  // px
  cv::Mat first;          // frame 0
  std::unique_ptr<PivEngine> engine;
  std::size_t n_pairs = 0;
  std::vector<std::size_t> pdf_pair;  // the pair nearest each requested time of P(v)
};

Setup set_up(const fs::path& frames, const PivRunOptions& o) {
  Setup st;
  st.source = open_frames(frames);
  FrameSource& source = *st.source;
  st.info = source.info();
  const std::string where = frames.string();
  st.timing = apply_camera_flags(st.info, o.px_per_cm, o.fps, where);
  st.px_per_cm = *st.timing.px_per_cm;
  if (!st.timing.fps && st.timing.times_s.empty()) {
    throw InputError(fmt::format(
        "{}: the frame rate is unknown (no fps in the frames): give the frame rate (fps)", where));
  }
  if (source.size() < 2)
    throw InputError(fmt::format("{}: {} frame(s); PIV needs at least 2", where, source.size()));
  if (o.pdf_bins < 3 || o.pdf_bins > 10000)
    throw InputError(fmt::format("piv: pdf_bins = {}: must be in [3, 10000]", o.pdf_bins));

  source.read(0, st.first);
  if (o.disk_diameter_px) {
    st.diameter = *o.disk_diameter_px;
  } else if (st.info.disk_diameter_px) {
    st.diameter = *st.info.disk_diameter_px;
  } else {
    const std::string name = source.frame_name(0);
    st.diameter = measure_disk_diameter(st.first, o.threshold.value_or(-1), name.c_str());
  }
  if (!(st.diameter >= 2.0))
    throw InputError(fmt::format("{}: disk diameter {} px: must be >= 2 px", where, st.diameter));

  PivOptions po;
  po.window = o.window ? *o.window : std::max(4, static_cast<int>(std::lround(0.8 * st.diameter)));
  po.overlap = o.overlap;
  po.threshold = o.threshold;
  po.max_displacement = o.max_displacement ? *o.max_displacement : 1.25 * st.diameter;
  po.radius = std::max(4, static_cast<int>(std::ceil(0.25 * st.diameter)));
  po.correlator = o.correlator;
  try {
    st.engine = std::make_unique<PivEngine>(st.first.cols, st.first.rows, po);
  } catch (const InputError& e) {
    throw InputError(fmt::format("{}: {}", source.frame_name(0), e.what()));
  }

  st.n_pairs = o.max_pairs > 0 ? std::min(o.max_pairs, source.size() - 1) : source.size() - 1;
  for (double t : o.pdf_times) {
    std::size_t best = 0;
    double best_d = 1e300;
    for (std::size_t k = 0; k < st.n_pairs; ++k) {
      const double tm = 0.5 * (frame_time(st.timing, k, where) + frame_time(st.timing, k + 1, where));
      if (std::abs(tm - t) < best_d) {
        best_d = std::abs(tm - t);
        best = k;
      }
    }
    st.pdf_pair.push_back(best);
  }
  return st;
}

// --- stage 2: one frame pair's velocities and kinetic energy ----------------------------------------------
struct PairSums {
  double energy = 0.0;      // sum_w m_w |u_w|^2, px cm^2/s^2 (halved and divided by the disk area outside)
  double mass = 0.0;        // white pixels of the frame
  double unresolved = 0.0;  // mass with no valid vector nearby, left out of the energy
  std::size_t with_mass = 0, valid = 0;
};

// u, v (cm/s, physical axes) from the pair's displacements; `scale` = 1 / (px_per_cm dt).
PairSums pair_sums(const PairField& field, const Grid& g, double scale, std::vector<double>& u,
                   std::vector<double>& v) {
  const std::size_t n = u.size();
  PairSums p;
  for (std::size_t i = 0; i < n; ++i) {
    u[i] = field.dx[i] * scale;
    v[i] = -field.dy[i] * scale;  // image y down -> physical y up
  }
  for (int r = 0; r < g.rows; ++r) {
    for (int c = 0; c < g.cols; ++c) {
      const auto i = static_cast<std::size_t>(r * g.cols + c);
      p.mass += field.mass[i];
      if (field.flag[i] != flag_empty) ++p.with_mass;
      if (field.flag[i] == flag_valid) {
        ++p.valid;
        p.energy += field.mass[i] * (u[i] * u[i] + v[i] * v[i]);
        continue;
      }
      if (field.mass[i] <= 0.0) continue;
      // A flagged window with mass (no texture, weak or border peak, outlier, out of range) carries the
      // mean kinetic energy per unit mass of its valid 3 x 3 neighbours, <|u|^2>, not |<u>|^2: the square of
      // the mean vector drops the neighbours' velocity differences (measured on the collision validation:
      // -4 % of E_T in the compaction, tests/piv/collision_test.cpp). No vector is written for it in /fields.
      double s2 = 0.0;
      int m = 0;
      for (int j = std::max(0, r - 1); j <= std::min(g.rows - 1, r + 1); ++j) {
        for (int q = std::max(0, c - 1); q <= std::min(g.cols - 1, c + 1); ++q) {
          const auto w = static_cast<std::size_t>(j * g.cols + q);
          if (field.flag[w] != flag_valid) continue;
          s2 += u[w] * u[w] + v[w] * v[w];
          ++m;
        }
      }
      if (m == 0) {
        p.unresolved += field.mass[i];
      } else {
        p.energy += field.mass[i] * s2 / m;
      }
    }
  }
  return p;
}

// The mass-weighted P(v_x), P(v_y) of the pair's valid windows.
Pdf pair_pdf(const PairField& field, const std::vector<double>& u, const std::vector<double>& v, double time,
             int bins) {
  std::vector<double> vx, vy, w;
  for (std::size_t i = 0; i < u.size(); ++i) {
    if (field.flag[i] != flag_valid || field.mass[i] <= 0.0) continue;
    vx.push_back(u[i]);
    vy.push_back(v[i]);
    w.push_back(field.mass[i]);
  }
  Pdf p;
  p.time = time;
  histogram(vx, w, bins, p.vx, p.vx_edges);
  histogram(vy, w, bins, p.vy, p.vy_edges);
  return p;
}

// The time series over all pairs.
struct PivSeries {
  std::vector<double> times, energy, mass, unresolved, valid_frac;
  std::vector<Pdf> pdfs;
  double valid_sum = 0.0;
};

// --- stage 3: piv.h5, written as the pairs come (layout in piv_run.hpp) --------------------------------
class PivFile {
 public:
  PivFile(const fs::path& out, const std::string& frames, const Setup& st) : file_(out) {
    const Grid& g = st.engine->grid();
    h5::quiet_errors();
    h_ = h5::create_file(file_.temp_path());
    h5::write_attribute(h_.get(), "creator", std::string("granbench piv ") + gb::version);
    h5::write_attribute(h_.get(), "frames", frames);
    h5::write_attribute(
        h_.get(), "convention",
        std::string("physical axes: x right, y up (image rows grow downwards); v > 0 is up the image"));
    {
      h5::Handle grid = h5::create_group(h_.get(), "grid");
      std::vector<double> xs(static_cast<std::size_t>(g.cols)), ys(static_cast<std::size_t>(g.rows));
      for (int c = 0; c < g.cols; ++c)
        xs[static_cast<std::size_t>(c)] = st.info.origin_x_cm + g.centre_x(c) / st.px_per_cm;
      for (int r = 0; r < g.rows; ++r) {
        ys[static_cast<std::size_t>(r)] = st.info.origin_y_cm + (g.height - g.centre_y(r)) / st.px_per_cm;
      }
      const hsize_t nc = xs.size(), nr = ys.size();
      h5::write_dataset(grid.get(), "x", xs, std::span<const hsize_t>(&nc, 1));
      h5::write_dataset(grid.get(), "y", ys, std::span<const hsize_t>(&nr, 1));
      for (const char* name : {"x", "y"}) {
        h5::Handle d = h5::open_dataset(grid.get(), name);
        h5::write_attribute(d.get(), "unit", std::string("cm"));
      }
      h5::write_attribute(grid.get(), "window_px", static_cast<std::int64_t>(g.window));
      h5::write_attribute(grid.get(), "step_px", static_cast<std::int64_t>(g.step));
      h5::write_attribute(grid.get(), "px_per_cm", st.px_per_cm);
      h5::write_attribute(grid.get(), "disk_diameter_px", st.diameter);
      h5::write_attribute(grid.get(), "frame_width_px", static_cast<std::int64_t>(g.width));
      h5::write_attribute(grid.get(), "frame_height_px", static_cast<std::int64_t>(g.height));
    }
    fields_ = h5::create_group(h_.get(), "fields");
    const std::vector<hsize_t> dims{static_cast<hsize_t>(g.rows), static_cast<hsize_t>(g.cols)};
    constexpr unsigned kDeflate = 1;  // the fields are mostly empty plate: 25x smaller (docs/formats.md)
    u_ = h5::Appendable(fields_.get(), "u", H5T_NATIVE_DOUBLE, dims, 1, kDeflate);
    v_ = h5::Appendable(fields_.get(), "v", H5T_NATIVE_DOUBLE, dims, 1, kDeflate);
    m_ = h5::Appendable(fields_.get(), "mass", H5T_NATIVE_DOUBLE, dims, 1, kDeflate);
    f_ = h5::Appendable(fields_.get(), "flag", H5T_NATIVE_INT64, dims, 1, kDeflate);
    h5::write_attribute(u_.id(), "unit", std::string("cm/s"));
    h5::write_attribute(v_.id(), "unit", std::string("cm/s"));
    h5::write_attribute(m_.id(), "unit", std::string("px"));
    h5::write_attribute(f_.id(), "unit", std::string("1"));
    h5::write_attribute(
        f_.id(), "bits",
        std::string(
            "0 valid, 1 empty, 2 no_texture, 4 weak_peak, 8 border_peak, 16 outlier, 32 out_of_range"));
  }

  void append(const PairField& field, const std::vector<double>& u, const std::vector<double>& v) {
    u_.append(u.data());
    v_.append(v.data());
    m_.append(field.mass.data());
    f_.append(field.flag.data());
  }

  // /series and /pdf, then the file closed and renamed onto its target.
  void finish(const PivSeries& ps, double disk_area, int pdf_bins) {
    {
      h5::Handle series = h5::create_group(h_.get(), "series");
      const hsize_t np = ps.times.size();
      const std::span<const hsize_t> d1(&np, 1);
      auto put = [&](const char* name, const std::vector<double>& data, const char* unit) {
        h5::write_dataset(series.get(), name, data, d1);
        h5::Handle d = h5::open_dataset(series.get(), name);
        h5::write_attribute(d.get(), "unit", std::string(unit));
      };
      put("time", ps.times, "s");
      put("energy", ps.energy, "m_disk cm^2/s^2");
      put("mass", ps.mass, "px");
      put("mass_unresolved", ps.unresolved, "px");
      put("valid_fraction", ps.valid_frac, "1");
      h5::write_attribute(series.get(), "disk_area_px", disk_area);
    }
    if (!ps.pdfs.empty()) {
      h5::Handle pg = h5::create_group(h_.get(), "pdf");
      std::vector<double> pt, vx, vy, ex, ey;
      for (const Pdf& p : ps.pdfs) {
        pt.push_back(p.time);
        vx.insert(vx.end(), p.vx.begin(), p.vx.end());
        vy.insert(vy.end(), p.vy.begin(), p.vy.end());
        ex.insert(ex.end(), p.vx_edges.begin(), p.vx_edges.end());
        ey.insert(ey.end(), p.vy_edges.begin(), p.vy_edges.end());
      }
      const hsize_t nt = ps.pdfs.size(), nb = static_cast<hsize_t>(pdf_bins);
      const hsize_t d1[] = {nt}, d2[] = {nt, nb}, d3[] = {nt, nb + 1};
      h5::write_dataset(pg.get(), "time", pt, d1);
      h5::write_dataset(pg.get(), "vx", vx, d2);
      h5::write_dataset(pg.get(), "vy", vy, d2);
      h5::write_dataset(pg.get(), "vx_edges", ex, d3);
      h5::write_dataset(pg.get(), "vy_edges", ey, d3);
      h5::write_attribute(pg.get(), "unit",
                          std::string("P in s/cm over edges in cm/s; mass-weighted, valid windows"));
    }
    u_ = h5::Appendable();
    v_ = h5::Appendable();
    m_ = h5::Appendable();
    f_ = h5::Appendable();
    fields_.reset();
    h5::close_file(h_, file_.temp_path());
    file_.commit();
  }

 private:
  core::AtomicFile file_;
  h5::Handle h_, fields_;
  h5::Appendable u_, v_, m_, f_;
};

}  // namespace

// --- the stages in order -----------------------------------------------------------------------------------
PivRunSummary run_piv(const fs::path& frames, const fs::path& out, const PivRunOptions& o) {
  Setup st = set_up(frames, o);
  const std::string where = frames.string();
  const Grid& g = st.engine->grid();
  PivFile file(out, where, st);

  // E_T = 1/2 sum_w (m_w / m_disk) |u_w|^2, m_disk the white pixels of one disk (piv_run.hpp).
  const double disk_area = std::numbers::pi * 0.25 * st.diameter * st.diameter;
  PivSeries ps;
  ps.pdfs.resize(o.pdf_times.size());
  PairField field;
  cv::Mat frame = st.first;
  st.engine->push(frame, field);
  const std::size_t n = static_cast<std::size_t>(g.rows * g.cols);
  std::vector<double> u(n), v(n);
  for (std::size_t k = 0; k < st.n_pairs; ++k) {
    st.source->read(k + 1, frame);
    st.engine->push(frame, field);
    const double t0 = frame_time(st.timing, k, where), t1 = frame_time(st.timing, k + 1, where);
    if (!(t1 > t0)) {
      throw InputError(
          fmt::format("{}: frame times not increasing at {}", where, st.source->frame_name(k + 1)));
    }
    const PairSums p = pair_sums(field, g, 1.0 / (st.px_per_cm * (t1 - t0)), u, v);
    ps.times.push_back(0.5 * (t0 + t1));
    ps.energy.push_back(0.5 * p.energy / disk_area);
    ps.mass.push_back(p.mass);
    ps.unresolved.push_back(p.unresolved);
    ps.valid_frac.push_back(p.with_mass ? static_cast<double>(p.valid) / static_cast<double>(p.with_mass)
                                        : 0.0);
    ps.valid_sum += ps.valid_frac.back();
    file.append(field, u, v);
    for (std::size_t q = 0; q < st.pdf_pair.size(); ++q) {
      if (st.pdf_pair[q] == k) ps.pdfs[q] = pair_pdf(field, u, v, ps.times.back(), o.pdf_bins);
    }
    core::report(o.progress, static_cast<double>(k + 1), static_cast<double>(st.n_pairs));
  }
  file.finish(ps, disk_area, o.pdf_bins);

  PivRunSummary s;
  s.energy_csv = o.energy_csv.empty() ? out.parent_path() / "energy.csv" : o.energy_csv;
  std::string csv = "time,energy\n";
  for (std::size_t k = 0; k < ps.times.size(); ++k)
    csv += fmt::format("{:.9g},{:.9g}\n", ps.times[k], ps.energy[k]);
  core::write_text_atomically(s.energy_csv, csv);
  s.pairs = ps.times.size();
  s.window = g.window;
  s.step = g.step;
  s.rows = g.rows;
  s.cols = g.cols;
  s.threshold = st.engine->threshold();
  s.disk_diameter_px = st.diameter;
  s.px_per_cm = st.px_per_cm;
  s.valid_fraction = ps.times.empty() ? 0.0 : ps.valid_sum / static_cast<double>(ps.times.size());
  return s;
}

}  // namespace gb::piv
