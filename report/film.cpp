// SPDX-License-Identifier: MIT
// Fig. 5 of Burton, Lu & Nagel, PRE 88, 062204 (2013): one frame of the collision, the disks coloured by
// their speed and the PIV vectors over them, at a time inside the front (half of t_jam since the impact); and
// the collision as a short animated GIF, coloured by speed, that plays in any browser. The disks are the
// simulation's frames (trajectory.h5, through compare::load_run); the PIV vectors are piv.h5's valid windows
// at their positions (compare::PivField, docs/piv.md).
#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <optional>
#include <string>

#include "compare/inputs.hpp"
#include "core/error.hpp"
#include "core/h5.hpp"
#include "report/figure_files.hpp"
#include "report/figures.hpp"

namespace gb::report {

namespace fs = std::filesystem;
using namespace detail;

PivVectors piv_vectors(const compare::PivData& piv, double time_s) {
  if (piv.fields.empty()) throw InputError("the PIV holds no frame pair");
  std::size_t k = 0;
  for (std::size_t i = 1; i < piv.fields.size(); ++i) {
    if (std::abs(piv.fields[i].t - time_s) < std::abs(piv.fields[k].t - time_s)) k = i;
  }
  const compare::PivField& f = piv.fields[k];
  if (f.x.size() != f.u.size()) throw InputError("piv.h5 has no /grid: the windows' positions are unknown");
  PivVectors p;
  p.pair = k;
  p.t = f.t;
  p.step = piv.grid_step;
  p.x = f.x;
  p.y = f.y;
  p.u = f.u;
  p.v = f.v;
  p.col = f.col;
  p.row = f.row;
  return p;
}

PivVectors read_piv_vectors(const fs::path& file, double time_s) {
  return piv_vectors(compare::read_piv(file, 0.0), time_s);
}

namespace {

std::size_t nearest_frame(const compare::SimData& sim, double t) {
  std::size_t best = 0;
  for (std::size_t i = 1; i < sim.frames.size(); ++i) {
    if (std::abs(sim.frames[i].t - t) < std::abs(sim.frames[best].t - t)) best = i;
  }
  return best;
}

struct View {
  double x0 = 0.0, x1 = 0.0, y0 = 0.0, y1 = 0.0;  // plot units (cm or sigma)
  double cmax = 1.0;                              // top of the colour scale, |v|/v0
};

// The disks of a frame in plot units: x, y, r scaled by `length` (cm per sigma, or 1), |v| / v0.
struct Disks {
  std::vector<double> x, y, r, speed;
};

Disks disks_of(const compare::SimData& sim, const compare::SimFrame& f, double length, double v0) {
  Disks d;
  for (std::size_t i = 0; i < f.x.size(); ++i) {
    d.x.push_back(f.x[i] * length);
    d.y.push_back(f.y[i] * length);
    d.r.push_back((i < sim.radius.size() ? sim.radius[i] : 0.5) * length);
    d.speed.push_back(std::hypot(f.vx[i], f.vy[i]) / v0);
  }
  return d;
}

std::string view_commands(const View& v) {
  return fmt::format(
      "set size ratio -1\nset xrange [{}:{}]\nset yrange [{}:{}]\nset cbrange [0:{}]\n"
      "set palette defined (0 '#6baed6', 0.35 '#c6e2b4', 0.65 '#fdc98a', 1 '#d9480f')\n"
      "set cblabel '|v| / v_0'\nset style fill solid 1.0 noborder\n",
      g(v.x0), g(v.x1), g(v.y0), g(v.y1), g(v.cmax));
}

}  // namespace

void film_figures(const compare::RunData& run, core::Units::System units, double t_jam,
                  const fs::path& report_dir, const std::string& subdir, CaseFigures& out) {
  if (!run.sim || run.sim->frames.empty()) {
    if (run.piv)
      out.notes.push_back("Fig. 5: the trajectory has no frames (run.frame_interval = 0): no disks");
    return;
  }
  const auto& sim = *run.sim;
  const bool physical = units == core::Units::System::physical;
  const double length = physical ? run.resolved.units.sigma_cm : 1.0;  // plot units per sigma
  const double tau = physical ? run.resolved.units.tau_s() : 1.0;      // target time units per tau
  const std::string lu = physical ? "cm" : "σ", tu = time_unit(units);
  const double v0 = compare::reference_speed(run);  // sigma/tau
  const double t_impact =
      compare::energy_curve(run, plot_spec(core::Units::System::reduced, core::TargetSource::simulation))
          .t_impact;  // tau, the simulation's clock

  // The animation's frames: all of them, or every k-th so that at most 40 are shown.
  const std::size_t stride = (sim.frames.size() + 39) / 40;
  std::vector<std::size_t> chosen;
  for (std::size_t i = 0; i < sim.frames.size(); i += stride)
    chosen.push_back(i);
  // One view for the frame and the animation: the disks' extent over the animation (and its last frame),
  // with a margin of 2 disk diameters, and one colour scale, |v|/v0 up to the largest speed shown (in
  // quarters).
  View view{1e300, -1e300, 1e300, -1e300, 1.0};
  double vmax = 0.0;
  for (const std::size_t k : chosen) {
    const Disks d = disks_of(sim, sim.frames[k], length, v0);
    for (std::size_t i = 0; i < d.x.size(); ++i) {
      view.x0 = std::min(view.x0, d.x[i] - d.r[i]);
      view.x1 = std::max(view.x1, d.x[i] + d.r[i]);
      view.y0 = std::min(view.y0, d.y[i] - d.r[i]);
      view.y1 = std::max(view.y1, d.y[i] + d.r[i]);
      vmax = std::max(vmax, d.speed[i]);
    }
  }
  if (!(view.x1 > view.x0)) {
    out.notes.push_back("Fig. 5: the frames hold no disk");
    return;
  }
  const double margin = 2.0 * length;
  view.x0 -= margin;
  view.x1 += margin;
  view.y0 -= margin;
  view.y1 += margin;
  view.cmax = std::max(1.0, std::ceil(vmax * 4.0) / 4.0);
  const double aspect = (view.y1 - view.y0) / (view.x1 - view.x0);

  // --- Fig. 5: the frame inside the front
  {
    double wanted = std::isfinite(t_jam) && t_jam > 0.0 ? t_impact + 0.5 * t_jam / tau : std::nan("");
    std::string when = "half of t_jam since the impact";
    if (!std::isfinite(wanted)) {
      wanted = 0.5 * (std::max(t_impact, sim.frames.front().t) + sim.frames.back().t);
      when = "no t_jam in the data: half-way through the frames after the impact";
    }
    std::optional<PivVectors> piv;
    std::string piv_note;
    if (run.piv) {
      try {
        piv = piv_vectors(*run.piv, wanted * run.resolved.units.tau_s());
        wanted = piv->t / run.resolved.units.tau_s();  // the frame nearest the pair's midpoint
      } catch (const Error& e) {
        piv_note = fmt::format("PIV vectors not drawn: {}", e.what());
      }
    }
    const std::size_t k = nearest_frame(sim, wanted);
    const auto& frame = sim.frames[k];
    FigureFiles f(report_dir, subdir, "frame");
    const int width = 800;
    const double t_show = (frame.t - t_impact) * tau;
    f.figure.title =
        fmt::format("The collision at t = {} {} since the impact, coloured by speed (paper Fig. 5)",
                    format_number(t_show), tu);
    const Disks d = disks_of(sim, frame, length, v0);
    // This frame's own extent (the animation's holds the disks flying apart later), margin 2 diameters.
    View here = view;
    here.x0 = here.y0 = 1e300;
    here.x1 = here.y1 = -1e300;
    for (std::size_t i = 0; i < d.x.size(); ++i) {
      here.x0 = std::min(here.x0, d.x[i] - d.r[i] - margin);
      here.x1 = std::max(here.x1, d.x[i] + d.r[i] + margin);
      here.y0 = std::min(here.y0, d.y[i] - d.r[i] - margin);
      here.y1 = std::max(here.y1, d.y[i] + d.r[i] + margin);
    }
    const double here_aspect = (here.y1 - here.y0) / (here.x1 - here.x0);
    f.size = fmt::format("{},{}", width,
                         static_cast<int>(std::clamp(here_aspect, 0.3, 1.4) * (width - 160) + 120));
    const auto disks = f.csv("disks", {{fmt::format("x_{}", physical ? "cm" : "sigma"), d.x},
                                       {fmt::format("y_{}", physical ? "cm" : "sigma"), d.y},
                                       {"radius", d.r},
                                       {"speed_over_v0", d.speed}});
    std::string plots = fmt::format("'{}' skip 1 using 1:2:3:4 with circles lc palette notitle", disks);
    std::string caption = fmt::format("Frame {} of the trajectory ({}, {} disks); {}. ", k, when, d.x.size(),
                                      "Disks coloured by |v| / v0, v0 = the clusters' speed");
    if (piv) {
      // PIV in cm and cm/s; plot units are cm (physical) or sigma. An arrow of `arrow` plot units is v0.
      const double v0_cm_s = v0 * run.resolved.units.sound_speed_cm_s;
      const double arrow = 2.0 * piv->step / (physical ? 1.0 : run.resolved.units.sigma_cm);
      std::vector<double> x, y, u, v, col, row;
      for (std::size_t i = 0; i < piv->x.size(); ++i) {
        x.push_back(piv->x[i] / (physical ? 1.0 : run.resolved.units.sigma_cm));
        y.push_back(piv->y[i] / (physical ? 1.0 : run.resolved.units.sigma_cm));
        u.push_back(piv->u[i] / v0_cm_s);
        v.push_back(piv->v[i] / v0_cm_s);
        col.push_back(static_cast<double>(piv->col[i]));
        row.push_back(static_cast<double>(piv->row[i]));
      }
      const auto vectors = f.csv("piv", {{fmt::format("x_{}", physical ? "cm" : "sigma"), x},
                                         {fmt::format("y_{}", physical ? "cm" : "sigma"), y},
                                         {"u_over_v0", u},
                                         {"v_over_v0", v},
                                         {"grid_col", col},
                                         {"grid_row", row}});
      // Every other window in x and y (the windows overlap by half: all of them would cover the disks).
      plots += fmt::format(
          ", '{}' skip 1 using 1:2:(int($5) % 2 == 0 && int($6) % 2 == 0 ? $3 * {} : 1/0):($4 * {}) with "
          "vectors head filled size {},20 lw 1.2 lc rgb 'black' title 'PIV (an arrow of {} {} = v_0)'",
          vectors, g(arrow), g(arrow), g(0.25 * arrow), format_number(arrow), lu);
      caption += fmt::format(
          "PIV pair {} (midpoint {} {} since the impact; the frame shown is the nearest, {} {}): {} valid "
          "windows (mass > 0, not flagged), every other one in x and y drawn; an arrow {} {} long is v0.",
          piv->pair, format_number((piv->t / run.resolved.units.tau_s() - t_impact) * tau), tu,
          format_number(t_show), tu, x.size(), format_number(arrow), lu);
    } else if (!piv_note.empty()) {
      caption += piv_note + ".";
    } else {
      caption += "No PIV (the case is not filmed): disks only.";
    }
    f.figure.caption = caption;
    out.figures.push_back(
        f.finish(fmt::format("{}set xlabel 'x ({})'\nset ylabel 'y ({})'\nset key top right "
                             "opaque\nplot {}\n",
                             view_commands(here), lu, lu, plots)));
  }

  // --- the animation
  if (chosen.size() < 2) {
    out.notes.push_back("animation: the trajectory holds one frame");
    return;
  }
  FigureFiles f(report_dir, subdir, "animation", "gif");
  const int width = 480;
  f.size = fmt::format("{},{}", width, static_cast<int>(std::clamp(aspect, 0.35, 1.4) * (width - 90) + 60));
  f.figure.title = "The collision, coloured by speed (animation)";
  std::vector<double> t, x, y, r, speed;
  std::vector<std::size_t> blocks;
  std::string times;
  for (const std::size_t k : chosen) {
    const Disks d = disks_of(sim, sim.frames[k], length, v0);
    const double since = (sim.frames[k].t - t_impact) * tau;
    for (std::size_t i = 0; i < d.x.size(); ++i) {
      t.push_back(since);
      x.push_back(d.x[i]);
      y.push_back(d.y[i]);
      r.push_back(d.r[i]);
      speed.push_back(d.speed[i]);
    }
    blocks.push_back(d.x.size());
    times += (times.empty() ? "" : ", ") + g(since);
  }
  const auto data = f.csv("disks",
                          {{fmt::format("t_since_impact_{}", physical ? "s" : "tau"), t},
                           {fmt::format("x_{}", physical ? "cm" : "sigma"), x},
                           {fmt::format("y_{}", physical ? "cm" : "sigma"), y},
                           {"radius", r},
                           {"speed_over_v0", speed}},
                          blocks);
  f.figure.caption = fmt::format(
      "{} of the trajectory's {} frames (every {}), from {} to {} {} since the impact, 0.12 s each; "
      "coloured by |v| / v0. One data block per frame in the CSV (gnuplot index).",
      chosen.size(), sim.frames.size(), stride, format_number(t.front()), format_number(t.back()), tu);
  out.figures.push_back(f.finish(
      fmt::format("{}unset grid\nset xlabel 'x ({})'\nset ylabel 'y ({})'\nunset key\narray T[{}] = [{}]\n"
                  "do for [i = 1:{}] {{\n  set title sprintf('t = %.3g {} since the impact', T[i])\n"
                  "  plot '{}' index (i - 1) skip 1 using 2:3:4:5 with circles lc palette\n}}\n",
                  view_commands(view), lu, lu, chosen.size(), times, chosen.size(), tu, data),
      12));
}

}  // namespace gb::report
