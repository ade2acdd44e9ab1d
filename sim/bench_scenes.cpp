// SPDX-License-Identifier: MIT
#include "sim/bench_scenes.hpp"

#include <algorithm>
#include <cmath>
#include <random>

#include "core/error.hpp"
#include "sim/scene.hpp"
#include "sim/simulation.hpp"

namespace gb::sim {

BenchScene parse_bench_scene(std::string_view name) {
  return core::parse_keyword(bench_scenes, name, "scene");
}

std::string_view bench_scene_name(BenchScene s) {
  return core::keyword_name(bench_scenes, s);
}

namespace {

core::InitialConditions approach_disks(std::size_t n, core::BoxSpec& box) {
  core::ClusterSpec c;
  c.shape = core::ClusterShape::circle;
  c.n = static_cast<int>(n / 2);
  c.packing = core::Packing::hex_expanded;
  c.phi0 = bench_phi0;
  c.v0 = bench_speed;
  c.gap = 0.0;
  // First pass in a nominal box to measure the pair, then the box is four times its extent.
  SceneReport rep;
  core::BoxSpec probe{1.0, 1.0, core::Walls::specular};
  auto ic = generate_clusters(c, probe, &rep);
  const double w = 4.0 * 2.0 * rep.cluster_width, h = 4.0 * rep.cluster_height;
  box = core::BoxSpec{w, h, core::Walls::specular};
  const double ox = 0.5 * w - 0.5, oy = 0.5 * h - 0.5;  // generate_clusters centred the pair on (0.5, 0.5)
  for (std::size_t i = 0; i < ic.size(); ++i) {
    ic.x[i] += ox;
    ic.y[i] += oy;
  }
  return ic;
}

core::InitialConditions jammed_disks(std::size_t n, std::uint64_t seed, core::BoxSpec& box) {
  const double d = bench_jammed_spacing, row = d * std::sqrt(3.0) / 2.0;
  const auto cols = std::max<std::size_t>(
      1, static_cast<std::size_t>(std::llround(std::sqrt(0.866 * static_cast<double>(n)))));
  const std::size_t rows = (n + cols - 1) / cols;
  box = core::BoxSpec{2.0 + static_cast<double>(cols - 1) * d + 0.5 * d,
                      2.0 + static_cast<double>(rows - 1) * row, core::Walls::specular};
  std::mt19937_64 rng(seed);
  const auto uniform = [&rng] { return static_cast<double>(rng() >> 11) * 0x1.0p-53; };  // [0, 1), portable
  core::InitialConditions ic;
  std::vector<double> vx(n), vy(n);
  double mx = 0.0, my = 0.0;
  for (std::size_t i = 0; i < n; ++i) {
    const double phi =
        2.0 * M_PI * uniform();  // random direction, unit speed; then zero mean, r.m.s. bench_speed
    vx[i] = std::cos(phi);
    vy[i] = std::sin(phi);
    mx += vx[i];
    my += vy[i];
  }
  mx /= static_cast<double>(n);
  my /= static_cast<double>(n);
  double s2 = 0.0;
  for (std::size_t i = 0; i < n; ++i) {
    vx[i] -= mx;
    vy[i] -= my;
    s2 += vx[i] * vx[i] + vy[i] * vy[i];
  }
  const double scale = bench_speed / std::sqrt(s2 / static_cast<double>(n));
  for (std::size_t i = 0; i < n; ++i) {
    const std::size_t r = i / cols, c = i % cols;
    const double x = 1.0 + static_cast<double>(c) * d + (r % 2 != 0 ? 0.5 * d : 0.0);
    const double y = 1.0 + static_cast<double>(r) * row;
    ic.push_back(static_cast<std::int64_t>(i), x, y, scale * vx[i], scale * vy[i], 0.0, 1.0);
  }
  return ic;
}

}  // namespace

BenchSetup make_bench_scene(BenchScene scene, std::size_t n, std::uint64_t seed) {
  if (n < 2) throw InputError(fmt::format("bench scene: n = {}: the bench needs at least 2 disks", n));
  BenchSetup b;
  core::BoxSpec box;
  b.ic = scene == BenchScene::approach ? approach_disks(n, box) : jammed_disks(n, seed, box);
  b.box = Box{box.width, box.height, true};
  b.law = contact::make_law(core::ModelSpec{});  // the default law with its own defaults: the paper's model
  b.dt = auto_time_step(b.law, State::from_initial(b.ic), core::default_steps_per_contact,
                        core::default_friction_dt_fraction);
  return b;
}

}  // namespace gb::sim
