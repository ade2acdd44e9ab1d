// SPDX-License-Identifier: MIT
// The frame readers: a folder's frames.json (the camera metadata) and its image frames (OpenCV's decoders
// behind piv::open_frames). The input's first byte picks what the rest is: frames.json beside a valid frame,
// or a frame (PNG, PGM, BMP, TIFF by its signature) beside a valid frames.json.
#include <opencv2/core/mat.hpp>

#include "core/error.hpp"
#include "fuzz/fuzz_input.hpp"
#include "piv/frames.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  if (size < 1) return 0;
  const auto dir = gb::fuzz::work_dir() / "frames";
  std::filesystem::remove_all(dir);
  std::filesystem::create_directories(dir);
  const std::string pgm = "P5\n8 4\n255\n" + std::string(32, '\x80');
  const std::string json = R"({"px_per_cm": 12.5, "fps": 100.0, "times_s": [0.0, 0.01]})";
  const bool metadata = data[0] % 2 == 0;
  const auto* body = data + 1;
  const std::size_t n = size - 1;
  if (metadata) {
    gb::fuzz::write_input("frames/frames.json", body, n);
    gb::fuzz::write_input("frames/frame_0.pgm", reinterpret_cast<const std::uint8_t*>(pgm.data()),
                          pgm.size());
    gb::fuzz::write_input("frames/frame_1.pgm", reinterpret_cast<const std::uint8_t*>(pgm.data()),
                          pgm.size());
  } else {
    static const char* const ext[] = {".png", ".pgm", ".bmp", ".tif"};
    gb::fuzz::write_input("frames/frames.json", reinterpret_cast<const std::uint8_t*>(json.data()),
                          json.size());
    gb::fuzz::write_input("frames/frame_0.pgm", reinterpret_cast<const std::uint8_t*>(pgm.data()),
                          pgm.size());
    gb::fuzz::write_input(std::string("frames/frame_1") + ext[(data[0] / 2) % 4], body, n);
  }
  try {
    auto source = gb::piv::open_frames(dir);
    cv::Mat frame;
    for (std::size_t k = 0; k < source->size(); ++k)
      source->read(k, frame);
    (void)gb::piv::frame_time(source->info(), 0, dir.string());
  } catch (const gb::Error&) {
  }
  return 0;
}
