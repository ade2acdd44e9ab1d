// SPDX-License-Identifier: MIT
// Detection on realistic film: two close-packed clusters of 70 touching disks each (triangular lattice,
// spacing 2 r (1 + 1e-3)) on the paper's camera (1200 x 1200 px, 12.5 px/cm, 100 frames/s, r = 0.8 cm =
// 10 px), ~50 cm/s towards each other, each disk spinning at up to 10 rad/s, rendered with the worst
// imperfections (tests/piv/film.hpp: brightness 0.3-1, opacity 0.6-1, texture 0.3, plate 30 + 40 ramp,
// vignette 0.2, noise 4 grey levels, 500 us exposure); the true state known. Seeded. ~2-4 s each: `heavy`.
#include <gtest/gtest.h>

#include <chrono>
#include <cstdio>

#include "tests/piv/film.hpp"

namespace gb::piv {
namespace {
using test::Disks;

constexpr double radius = 0.8, fps = 100.0;

// Two clusters of n disks, ~50 cm/s towards each other; their centres `apart` cm apart.
std::vector<test::RigidCluster> approach(std::size_t n, double apart, std::uint32_t seed) {
  test::RigidCluster l = test::hex_cluster(n, radius, 0.3, seed);
  l.cx = 48.0 - 0.5 * apart, l.cy = 49.0, l.vx = 50.0, l.vy = 3.0;
  test::RigidCluster r = test::hex_cluster(n, radius, -0.2, seed + 1);
  r.cx = 48.0 + 0.5 * apart, r.cy = 47.0, r.vx = -49.0, r.vy = -2.0;
  return {l, r};
}

std::vector<cv::Mat> film(const std::vector<test::RigidCluster>& cs, std::size_t frames,
                          const Imperfections& imp) {
  std::vector<cv::Mat> out;
  const Camera cam = test::paper_camera();
  for (std::size_t k = 0; k < frames; ++k)
    out.push_back(test::draw(test::scene_at(cs, radius, static_cast<double>(k) / fps), cam, imp, k));
  return out;
}

void print(const char* what, const test::Score& s) {
  std::printf(
      "%s: %zu disks, found %zu, missed %zu, spurious %zu (split %zu), merged %zu; centre rms %.4f r max "
      "%.4f r; radius max %.4f; velocity rms %.4f max %.4f; actual/estimated: centre %.2f velocity %.2f\n",
      what, s.truth, s.found, s.missed, s.spurious, s.split, s.merged, s.centre_rms, s.centre_max,
      s.radius_max, s.velocity_rms, s.velocity_max, s.centre_ratio, s.velocity_ratio);
}

// Every pair overlapping by more than max_overlap_sigma is listed, and the largest overlap is the largest.
void expect_overlaps_listed(const DetectResult& r) {
  std::size_t over = 0;
  double largest = -1e300;
  for (std::size_t i = 0; i < r.x_cm.size(); ++i) {
    for (std::size_t j = i + 1; j < r.x_cm.size(); ++j) {
      const double ov =
          r.radius_cm[i] + r.radius_cm[j] - std::hypot(r.x_cm[i] - r.x_cm[j], r.y_cm[i] - r.y_cm[j]);
      largest = std::max(largest, ov);
      over += ov > r.max_overlap_sigma * r.sigma_cm;
    }
  }
  EXPECT_EQ(r.overlaps.size(), over);
  EXPECT_DOUBLE_EQ(r.largest_overlap_cm, largest);
}

void expect_good(const test::Score& s) {
  EXPECT_EQ(s.missed, 0u);
  EXPECT_EQ(s.spurious, 0u);
  EXPECT_EQ(s.split, 0u);
  EXPECT_EQ(s.merged, 0u);
  EXPECT_LT(s.centre_rms, 0.01);    // r; measured 0.0038-0.0045
  EXPECT_LT(s.centre_max, 0.03);    // r; measured 0.011-0.015
  EXPECT_LT(s.radius_max, 0.03);    // measured 1.2-1.3 %
  EXPECT_LT(s.velocity_max, 0.01);  // the brief's 2 %; measured 0.2-0.3 %
  // the error estimates against the actual errors (RMS over the disks)
  EXPECT_GT(s.centre_ratio, 0.5);  // measured 1.32-1.34
  EXPECT_LT(s.centre_ratio, 2.0);
  EXPECT_GT(s.velocity_ratio, 0.5);  // measured 1.10-1.11
  EXPECT_LT(s.velocity_ratio, 2.0);
}

TEST(DetectFilm, TwoClustersOfTouchingDisksOnTheWorstFilm) {
  const auto cs = approach(70, 36.0, 11u);
  const auto t0 = std::chrono::steady_clock::now();
  test::MemoryFrames frames(film(cs, 7, test::worst_film(3)), 12.5, fps);
  const auto t1 = std::chrono::steady_clock::now();
  DetectOptions o;
  o.frames = 4;
  const DetectResult r = detect_initial_conditions(frames, o);
  const auto t2 = std::chrono::steady_clock::now();
  const test::Score s = test::score(test::scene_at(cs, radius, 0.0), r, radius);
  print("worst film, frame 0 (frames 0..4)", s);
  std::printf(
      "render %.1f ms/frame, detect %.1f ms/frame; noise %.2f, edge width %.3f px, overlaps %zu, largest "
      "%.4f sigma\n",
      std::chrono::duration<double, std::milli>(t1 - t0).count() / 7,
      std::chrono::duration<double, std::milli>(t2 - t1).count() / 5, r.noise_grey, r.edge_width_px,
      r.overlaps.size(), r.largest_overlap_cm / r.sigma_cm);
  EXPECT_EQ(r.x_cm.size(), 140u);
  expect_good(s);
  EXPECT_EQ(r.unlinked, 0u);
  EXPECT_NEAR(r.noise_grey, 4.0, 0.2);
  // touching disks measured touching: no pair overlaps by more than 0.05 sigma (measured 0.017)
  EXPECT_TRUE(r.overlaps.empty());
  expect_overlaps_listed(r);

  // the state at frame 6 from the frames before it (2..6)
  o.frame = 6;
  const DetectResult r6 = detect_initial_conditions(frames, o);
  EXPECT_EQ(r6.frame, 6u);
  EXPECT_EQ(r6.first_frame, 2u);
  EXPECT_EQ(r6.last_frame, 6u);
  EXPECT_DOUBLE_EQ(r6.time_s, 0.06);
  const test::Score s6 = test::score(test::scene_at(cs, radius, 0.06), r6, radius);
  print("worst film, frame 6 (frames 2..6)", s6);
  expect_good(s6);
}

// Two clusters approach and stop at contact; a disk that left the left cluster flies ahead and touches the
// right cluster first, another drifts away from the right one. The impact is the clusters' contact.
TEST(DetectFilm, ImpactFrameOfTwoApproachingClusters) {
  auto cs = approach(70, 36.0, 23u);
  // move the right cluster so that the contact falls half-way between frames 6 and 7
  const double t_c0 = test::contact_time(cs[0], cs[1], radius);
  cs[1].cx += (6.5 / fps - t_c0) * (cs[0].vx - cs[1].vx);
  const double t_c = test::contact_time(cs[0], cs[1], radius);
  ASSERT_NEAR(t_c * fps, 6.5, 0.05);
  cs[0].t_stop = cs[1].t_stop = t_c;
  // the stray ahead of the left cluster: 5 r beyond its rightmost disk and 3 r above it (out of its way),
  // at its speed
  test::RigidCluster ahead;
  std::size_t front = 0;
  for (std::size_t i = 0; i < cs[0].dx.size(); ++i)
    if (cs[0].dx[i] > cs[0].dx[front]) front = i;
  ahead.cx = cs[0].cx + cs[0].dx[front] + 5.0 * radius, ahead.cy = cs[0].cy + cs[0].dy[front] + 3.0 * radius;
  ahead.vx = cs[0].vx, ahead.vy = cs[0].vy;
  ahead.dx = {0.0}, ahead.dy = {0.0}, ahead.spin = {4.0};
  test::RigidCluster single = ahead;  // contact_time's geometry for one disk
  ahead.t_stop = test::contact_time(single, cs[1], radius);
  ASSERT_LT(ahead.t_stop, t_c - 1.5 / fps);  // it touches the right cluster frames before the clusters do
  test::RigidCluster away;
  away.cx = cs[1].cx, away.cy = cs[1].cy - 12.0;
  away.vx = cs[1].vx, away.vy = -60.0;
  away.dx = {0.0}, away.dy = {0.0}, away.spin = {-3.0};
  cs.push_back(ahead);
  cs.push_back(away);

  test::MemoryFrames frames(film(cs, 10, test::worst_film(5)), 12.5, fps);
  const auto t0 = std::chrono::steady_clock::now();
  const ImpactFrame im = find_impact_frame(frames, {});
  const auto t1 = std::chrono::steady_clock::now();
  ASSERT_TRUE(im.contact.has_value());
  std::printf("impact: true contact at %.3f frames; found frame %zu (last before %zu), gaps", t_c * fps,
              *im.contact, im.last_before.value_or(0));
  for (const double g : im.gap_r)
    std::printf(" %.3f", g);
  std::printf(" r; %.1f ms/frame\n", std::chrono::duration<double, std::milli>(t1 - t0).count() /
                                         static_cast<double>(im.gap_r.size()));
  EXPECT_EQ(*im.contact, 7u);
  EXPECT_EQ(im.last_before, 6u);
  EXPECT_EQ(im.cluster_disks[0], 70u);
  EXPECT_EQ(im.cluster_disks[1], 70u);
  EXPECT_EQ(im.others, 2u);
  // the gaps before contact, from the true state: min over the pairs of the two clusters |d| - 2 r
  ASSERT_EQ(im.gap_r.size(), 8u);
  for (std::size_t k = 0; k < 7; ++k) {
    const Disks d = test::scene_at(cs, radius, static_cast<double>(k) / fps);
    double gap = 1e300;
    for (std::size_t i = 0; i < 70; ++i)
      for (std::size_t j = 70; j < 140; ++j)
        gap = std::min(gap, std::hypot(d.x[i] - d.x[j], d.y[i] - d.y[j]) - 2.0 * radius);
    EXPECT_NEAR(im.gap_r[k], gap / radius, 0.03) << "frame " << k;
  }

  // the state just before impact, from the frames before it
  DetectOptions o;
  o.frames = 4;
  o.frame = *im.last_before;
  const DetectResult r = detect_initial_conditions(frames, o);
  const test::Score s = test::score(test::scene_at(cs, radius, 0.06), r, radius);
  print("worst film, the last frame before impact, all disks", s);
  EXPECT_EQ(s.missed, 0u);
  EXPECT_EQ(s.spurious, 0u);
  EXPECT_EQ(s.merged, 0u);
  // the stray ahead stopped at its own contact (frame ~3.3): its line over frames 2..6 is not its state;
  // the others are scored in full
  cs.erase(cs.begin() + 2);
  const test::Score others = test::score(test::scene_at(cs, radius, 0.06), r, radius);
  print("worst film, the last frame before impact, all but the stray that hit", others);
  EXPECT_EQ(others.missed, 0u);
  EXPECT_LT(others.centre_max, 0.03);
  EXPECT_LT(others.velocity_max, 0.01);
  EXPECT_GT(others.centre_ratio, 0.5);  // measured 1.52
  EXPECT_LT(others.centre_ratio, 2.0);
  EXPECT_GT(others.velocity_ratio, 0.5);  // measured 1.41
  EXPECT_LT(others.velocity_ratio, 2.0);
}

}  // namespace
}  // namespace gb::piv
