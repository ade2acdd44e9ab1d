// SPDX-License-Identifier: MIT
// End-to-end: `granbench detect` with --impact, --frame before-impact and --report on the worst film of two
// small clusters (2 x 19 touching disks, 480 x 480 px, 12.5 px/cm, 100 frames/s) written as a PNG folder;
// and its bad inputs, which exit 2 naming the flag or the frames.
#include <gmock/gmock.h>
#include <gtest/gtest.h>
#include <unistd.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <string>

#include "core/initial_conditions.hpp"
#include "tests/common/run_cli.hpp"
#include "tests/piv/film.hpp"

namespace {
namespace fs = std::filesystem;
using gb::test::granbench;
using gb::test::quoted;
using testing::HasSubstr;
namespace pt = gb::piv::test;

constexpr double r_cm = 0.8, fps = 100.0;

class DetectCli : public testing::Test {
 protected:
  void SetUp() override {
    dir_ = fs::temp_directory_path() / ("gb_detect_cli_" + std::to_string(::getpid()) + "_" +
                                        testing::UnitTest::GetInstance()->current_test_info()->name());
    fs::remove_all(dir_);
    fs::create_directories(dir_);
  }
  void TearDown() override { fs::remove_all(dir_); }
  fs::path dir_;
};

TEST_F(DetectCli, TheStateJustBeforeImpactWithItsReport) {
  pt::RigidCluster l = pt::hex_cluster(19, r_cm, 0.4, 61u), r = pt::hex_cluster(19, r_cm, -0.1, 62u);
  l.cx = 10.2, l.cy = 19.6, l.vx = 51.0, l.vy = 2.0;
  r.cx = 28.2, r.cy = 18.8, r.vx = -48.0, r.vy = -1.0;
  const double t0 = pt::contact_time(l, r, r_cm);
  r.cx += (5.5 / fps - t0) * (l.vx - r.vx);  // contact half-way between frames 5 and 6
  const double tc = pt::contact_time(l, r, r_cm);
  l.t_stop = r.t_stop = tc;
  const std::vector<pt::RigidCluster> cs = {l, r};
  gb::piv::Camera cam = pt::paper_camera();
  cam.width = cam.height = 480;
  gb::piv::FrameInfo info;
  info.px_per_cm = 12.5;
  info.fps = fps;
  const fs::path frames = dir_ / "frames";
  {
    gb::piv::FrameSink sink(frames, gb::piv::SinkKind::png_folder, 480, 480, info);
    for (std::size_t k = 0; k < 9; ++k) {
      const double t = static_cast<double>(k) / fps;
      sink.write(pt::draw(pt::scene_at(cs, r_cm, t), cam, pt::worst_film(17), k), t);
    }
    sink.finish();
  }
  const fs::path csv = dir_ / "initial.csv", json = dir_ / "detect.json";
  auto res = granbench(quoted("detect", frames.string(), "--out", csv.string(), "--frames", "4", "--frame",
                              "before-impact", "--report", json.string()));
  ASSERT_EQ(res.status, 0) << res.output;
  EXPECT_THAT(res.output, HasSubstr("touch in frame 6"));
  EXPECT_THAT(res.output, HasSubstr("38 disks at frame 5"));
  // the CSV keeps its format (docs/formats.md)
  std::ifstream in(csv);
  std::string line;
  std::getline(in, line);
  EXPECT_THAT(line, HasSubstr("units"));
  std::getline(in, line);
  EXPECT_EQ(line, "id,x,y,vx,vy,omega,radius");
  gb::core::Units units;
  units.system = gb::core::Units::System::physical;
  const auto ic = gb::core::read_initial_csv(csv, units);
  ASSERT_EQ(ic.size(), 38u);
  // every true disk at frame 5 found, its position within 0.03 r and its velocity within 1 %
  const pt::Disks truth = pt::scene_at(cs, r_cm, 0.05);
  for (std::size_t i = 0; i < truth.size(); ++i) {
    double best = 1e300;
    std::size_t b = 0;
    for (std::size_t j = 0; j < ic.size(); ++j) {
      const double d = std::hypot(ic.x[j] * r_cm - truth.x[i], ic.y[j] * r_cm - truth.y[i]);
      if (d < best) best = d, b = j;
    }
    EXPECT_LT(best, 0.03 * r_cm) << "disk " << i;
    const double v = std::hypot(truth.vx[i], truth.vy[i]);
    EXPECT_LT(std::hypot(ic.vx[b] * 3.0e5 - truth.vx[i], ic.vy[b] * 3.0e5 - truth.vy[i]), 0.01 * v);
  }
  const nlohmann::json j = nlohmann::json::parse(std::ifstream(json));
  EXPECT_EQ(j["frame"], 5);
  EXPECT_EQ(j["velocity_frames"][0], 1);
  EXPECT_EQ(j["velocity_frames"][1], 5);
  EXPECT_EQ(j["counts"]["found"], 38);
  EXPECT_EQ(j["impact"]["contact"], 6);
  EXPECT_EQ(j["impact"]["last_before"], 5);
  EXPECT_EQ(j["overlaps"]["count"], 0);
  EXPECT_GT(j["centre_uncertainty_rms"]["sigma"].get<double>(), 0.0);
  EXPECT_LT(j["centre_uncertainty_rms"]["sigma"].get<double>(), 0.01);

  // bad inputs: exit 2 naming the flag (CLI11's parse), the option (the library's checks) and the frames
  res = granbench(quoted("detect", frames.string(), "--out", csv.string(), "--frame", "five"));
  EXPECT_EQ(res.status, 2) << res.output;
  EXPECT_THAT(res.output, HasSubstr("--frame 'five'"));
  res = granbench(quoted("detect", frames.string(), "--out", csv.string(), "--frame", "2", "--frames", "4"));
  EXPECT_EQ(res.status, 2) << res.output;
  EXPECT_THAT(res.output, HasSubstr(frames.string()));
  EXPECT_THAT(res.output, HasSubstr("frame = 2 with frames = 4"));
  res = granbench(quoted("detect", frames.string(), "--out", csv.string(), "--frame", "40"));
  EXPECT_EQ(res.status, 2) << res.output;
  EXPECT_THAT(res.output, HasSubstr("9 frames"));
}

}  // namespace
