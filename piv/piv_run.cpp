// SPDX-License-Identifier: MIT
#include "piv/piv_run.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <numbers>
#include <opencv2/core.hpp>
#include <string>

#include "core/atomic_file.hpp"
#include "core/error.hpp"
#include "core/h5.hpp"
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

}  // namespace

PivRunSummary run_piv(const fs::path& frames, const fs::path& out, const PivRunOptions& o) {
  auto source = open_frames(frames);
  const FrameInfo& info = source->info();
  const std::string where = frames.string();
  const FrameInfo timing = apply_camera_flags(info, o.px_per_cm, o.fps, where);
  const double px_per_cm = *timing.px_per_cm;
  if (!timing.fps && timing.times_s.empty()) {
    throw InputError(fmt::format("{}: the frame rate is unknown (no fps in the frames): pass --fps", where));
  }
  if (source->size() < 2)
    throw InputError(fmt::format("{}: {} frame(s); PIV needs at least 2", where, source->size()));
  if (o.pdf_bins < 3 || o.pdf_bins > 10000)
    throw InputError(fmt::format("piv: --pdf-bins {}: must be in [3, 10000]", o.pdf_bins));

  cv::Mat frame;
  source->read(0, frame);
  double diameter = 0.0;
  if (o.disk_diameter_px) {
    diameter = *o.disk_diameter_px;
  } else if (info.disk_diameter_px) {
    diameter = *info.disk_diameter_px;
  } else {
    const std::string name = source->frame_name(0);
    diameter = measure_disk_diameter(frame, o.threshold.value_or(-1), name.c_str());
  }
  if (!(diameter >= 2.0))
    throw InputError(fmt::format("{}: disk diameter {} px: must be >= 2 px", where, diameter));

  PivOptions po;
  po.window = o.window ? *o.window : std::max(4, static_cast<int>(std::lround(0.8 * diameter)));
  po.overlap = o.overlap;
  po.threshold = o.threshold;
  po.max_displacement = o.max_displacement ? *o.max_displacement : 1.25 * diameter;
  po.radius = std::max(4, static_cast<int>(std::ceil(0.25 * diameter)));
  po.correlator = o.correlator;
  std::unique_ptr<PivEngine> engine;
  try {
    engine = std::make_unique<PivEngine>(frame.cols, frame.rows, po);
  } catch (const InputError& e) {
    throw InputError(fmt::format("{}: {}", source->frame_name(0), e.what()));
  }
  const Grid& g = engine->grid();

  const std::size_t n_pairs =
      o.max_pairs > 0 ? std::min(o.max_pairs, source->size() - 1) : source->size() - 1;
  std::vector<std::size_t> pdf_pair;  // the pair nearest each requested time
  for (double t : o.pdf_times) {
    std::size_t best = 0;
    double best_d = 1e300;
    for (std::size_t k = 0; k < n_pairs; ++k) {
      const double tm = 0.5 * (frame_time(timing, k, where) + frame_time(timing, k + 1, where));
      if (std::abs(tm - t) < best_d) {
        best_d = std::abs(tm - t);
        best = k;
      }
    }
    pdf_pair.push_back(best);
  }

  h5::quiet_errors();
  core::AtomicFile file(out);
  h5::Handle h = h5::create_file(file.temp_path());
  h5::write_attribute(h.get(), "creator", std::string("granbench piv ") + gb::version);
  h5::write_attribute(h.get(), "frames", where);
  h5::write_attribute(
      h.get(), "convention",
      std::string("physical axes: x right, y up (image rows grow downwards); v > 0 is up the image"));
  {
    h5::Handle grid = h5::create_group(h.get(), "grid");
    std::vector<double> xs(static_cast<std::size_t>(g.cols)), ys(static_cast<std::size_t>(g.rows));
    for (int c = 0; c < g.cols; ++c)
      xs[static_cast<std::size_t>(c)] = info.origin_x_cm + g.centre_x(c) / px_per_cm;
    for (int r = 0; r < g.rows; ++r) {
      ys[static_cast<std::size_t>(r)] = info.origin_y_cm + (g.height - g.centre_y(r)) / px_per_cm;
    }
    const hsize_t nc = xs.size(), nr = ys.size();
    h5::write_dataset(grid.get(), "x", xs, std::span<const hsize_t>(&nc, 1));
    h5::write_dataset(grid.get(), "y", ys, std::span<const hsize_t>(&nr, 1));
    for (const char* name : {"x", "y"}) {
      h5::Handle d(H5Dopen2(grid.get(), name, H5P_DEFAULT), H5Dclose);
      h5::write_attribute(d.get(), "unit", std::string("cm"));
    }
    h5::write_attribute(grid.get(), "window_px", static_cast<std::int64_t>(g.window));
    h5::write_attribute(grid.get(), "step_px", static_cast<std::int64_t>(g.step));
    h5::write_attribute(grid.get(), "px_per_cm", px_per_cm);
    h5::write_attribute(grid.get(), "disk_diameter_px", diameter);
    h5::write_attribute(grid.get(), "frame_width_px", static_cast<std::int64_t>(g.width));
    h5::write_attribute(grid.get(), "frame_height_px", static_cast<std::int64_t>(g.height));
  }
  h5::Handle fields = h5::create_group(h.get(), "fields");
  const std::vector<hsize_t> dims{static_cast<hsize_t>(g.rows), static_cast<hsize_t>(g.cols)};
  h5::Appendable u_ds(fields.get(), "u", H5T_NATIVE_DOUBLE, dims, 1);
  h5::Appendable v_ds(fields.get(), "v", H5T_NATIVE_DOUBLE, dims, 1);
  h5::Appendable m_ds(fields.get(), "mass", H5T_NATIVE_DOUBLE, dims, 1);
  h5::Appendable f_ds(fields.get(), "flag", H5T_NATIVE_INT64, dims, 1);
  h5::write_attribute(u_ds.id(), "unit", std::string("cm/s"));
  h5::write_attribute(v_ds.id(), "unit", std::string("cm/s"));
  h5::write_attribute(m_ds.id(), "unit", std::string("px"));
  h5::write_attribute(f_ds.id(), "unit", std::string("1"));
  h5::write_attribute(f_ds.id(), "bits",
                      std::string("0 valid, 1 empty, 2 no_texture, 4 weak_peak, 8 border_peak, 16 outlier"));

  const double disk_area = std::numbers::pi * 0.25 * diameter * diameter;
  std::vector<double> times, energy, mass, unresolved, valid_frac, u, v;
  std::vector<Pdf> pdfs(o.pdf_times.size());
  PairField field;
  engine->push(frame, field);
  double valid_sum = 0.0;
  const std::size_t n = static_cast<std::size_t>(g.rows * g.cols);
  u.resize(n);
  v.resize(n);
  for (std::size_t k = 0; k < n_pairs; ++k) {
    source->read(k + 1, frame);
    engine->push(frame, field);
    const double t0 = frame_time(timing, k, where), t1 = frame_time(timing, k + 1, where);
    if (!(t1 > t0))
      throw InputError(fmt::format("{}: frame times not increasing at {}", where, source->frame_name(k + 1)));
    const double scale = 1.0 / (px_per_cm * (t1 - t0));
    std::size_t with_mass = 0, valid = 0;
    double m_total = 0.0, m_unres = 0.0, e = 0.0;
    for (std::size_t i = 0; i < n; ++i) {
      u[i] = field.dx[i] * scale;
      v[i] = -field.dy[i] * scale;  // image y down -> physical y up
    }
    for (int r = 0; r < g.rows; ++r) {
      for (int c = 0; c < g.cols; ++c) {
        const auto i = static_cast<std::size_t>(r * g.cols + c);
        m_total += field.mass[i];
        if (field.flag[i] != flag_empty) ++with_mass;
        if (field.flag[i] == flag_valid) {
          ++valid;
          e += field.mass[i] * (u[i] * u[i] + v[i] * v[i]);
          continue;
        }
        if (field.mass[i] <= 0.0) continue;
        // A flagged window with mass (no texture, weak or border peak, outlier) carries the mean kinetic
        // energy per unit mass of its valid 3 x 3 neighbours, <|u|^2>, not |<u>|^2: the square of the mean
        // vector drops the neighbours' velocity differences (measured on the collision validation: -4 % of
        // E_T in the compaction, tests/piv/collision_test.cpp). No vector is written for it in /fields.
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
          m_unres += field.mass[i];
        } else {
          e += field.mass[i] * s2 / m;
        }
      }
    }
    times.push_back(0.5 * (t0 + t1));
    energy.push_back(0.5 * e / disk_area);
    mass.push_back(m_total);
    unresolved.push_back(m_unres);
    valid_frac.push_back(with_mass ? static_cast<double>(valid) / static_cast<double>(with_mass) : 0.0);
    valid_sum += valid_frac.back();
    u_ds.append(u.data());
    v_ds.append(v.data());
    m_ds.append(field.mass.data());
    f_ds.append(field.flag.data());
    for (std::size_t p = 0; p < pdf_pair.size(); ++p) {
      if (pdf_pair[p] != k) continue;
      std::vector<double> vx, vy, w;
      for (std::size_t i = 0; i < n; ++i) {
        if (field.flag[i] != flag_valid || field.mass[i] <= 0.0) continue;
        vx.push_back(u[i]);
        vy.push_back(v[i]);
        w.push_back(field.mass[i]);
      }
      pdfs[p].time = times.back();
      histogram(vx, w, o.pdf_bins, pdfs[p].vx, pdfs[p].vx_edges);
      histogram(vy, w, o.pdf_bins, pdfs[p].vy, pdfs[p].vy_edges);
    }
  }
  {
    h5::Handle series = h5::create_group(h.get(), "series");
    const hsize_t np = times.size();
    const std::span<const hsize_t> d1(&np, 1);
    auto put = [&](const char* name, const std::vector<double>& data, const char* unit) {
      h5::write_dataset(series.get(), name, data, d1);
      h5::Handle d(H5Dopen2(series.get(), name, H5P_DEFAULT), H5Dclose);
      h5::write_attribute(d.get(), "unit", std::string(unit));
    };
    put("time", times, "s");
    put("energy", energy, "m_disk cm^2/s^2");
    put("mass", mass, "px");
    put("mass_unresolved", unresolved, "px");
    put("valid_fraction", valid_frac, "1");
    h5::write_attribute(series.get(), "disk_area_px", disk_area);
  }
  if (!pdfs.empty()) {
    h5::Handle pg = h5::create_group(h.get(), "pdf");
    std::vector<double> pt, vx, vy, ex, ey;
    for (const Pdf& p : pdfs) {
      pt.push_back(p.time);
      vx.insert(vx.end(), p.vx.begin(), p.vx.end());
      vy.insert(vy.end(), p.vy.begin(), p.vy.end());
      ex.insert(ex.end(), p.vx_edges.begin(), p.vx_edges.end());
      ey.insert(ey.end(), p.vy_edges.begin(), p.vy_edges.end());
    }
    const hsize_t nt = pdfs.size(), nb = static_cast<hsize_t>(o.pdf_bins);
    const hsize_t d1[] = {nt}, d2[] = {nt, nb}, d3[] = {nt, nb + 1};
    h5::write_dataset(pg.get(), "time", pt, d1);
    h5::write_dataset(pg.get(), "vx", vx, d2);
    h5::write_dataset(pg.get(), "vy", vy, d2);
    h5::write_dataset(pg.get(), "vx_edges", ex, d3);
    h5::write_dataset(pg.get(), "vy_edges", ey, d3);
    h5::write_attribute(pg.get(), "unit",
                        std::string("P in s/cm over edges in cm/s; mass-weighted, valid windows"));
  }
  u_ds = h5::Appendable();
  v_ds = h5::Appendable();
  m_ds = h5::Appendable();
  f_ds = h5::Appendable();
  fields.reset();
  h5::close_file(h, file.temp_path());
  file.commit();

  PivRunSummary s;
  s.energy_csv = o.energy_csv.empty() ? out.parent_path() / "energy.csv" : o.energy_csv;
  std::string csv = "time,energy\n";
  for (std::size_t k = 0; k < times.size(); ++k)
    csv += fmt::format("{:.9g},{:.9g}\n", times[k], energy[k]);
  core::write_text_atomically(s.energy_csv, csv);
  s.pairs = times.size();
  s.window = g.window;
  s.step = g.step;
  s.rows = g.rows;
  s.cols = g.cols;
  s.threshold = engine->threshold();
  s.disk_diameter_px = diameter;
  s.px_per_cm = px_per_cm;
  s.valid_fraction = times.empty() ? 0.0 : valid_sum / static_cast<double>(times.size());
  return s;
}

}  // namespace gb::piv
