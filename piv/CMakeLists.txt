# SPDX-License-Identifier: MIT
# gb::piv: frame sources and sinks, the renderer, PIV, disk detection. OpenCV stays private: the headers
# forward-declare cv::Mat, so users of gb::piv that touch frames link OpenCV themselves.
gb_add_module(piv
  SOURCES frames.cpp render.cpp correlate.cpp piv.cpp piv_run.cpp detect.cpp
  DEPS gb::core
  PRIVATE_DEPS ${OpenCV_LIBS} Eigen3::Eigen nlohmann_json::nlohmann_json fmt::fmt)
# The integer correlation loop vectorises better at -O2 than at -O3 with GCC (measured: 1.5 us vs 6 us per
# 16 px window at radius 4), so that one file is built at -O2.
set_source_files_properties(correlate.cpp PROPERTIES COMPILE_OPTIONS "-O2")
# PivEngine::Impl holds file-local types, which GCC rejects (-Wsubobject-linkage) in an included file: compiled
# outside the unity build.
set_source_files_properties(piv.cpp PROPERTIES SKIP_UNITY_BUILD_INCLUSION ON)

if(GB_BUILD_BENCH)
  find_package(benchmark QUIET)
endif()
if(GB_BUILD_BENCH AND TARGET benchmark::benchmark)
  add_executable(bench_piv ${PROJECT_SOURCE_DIR}/bench/piv_bench.cpp)
  target_link_libraries(bench_piv PRIVATE gb::piv ${OpenCV_LIBS} benchmark::benchmark)
  gb_warnings(bench_piv)
endif()
