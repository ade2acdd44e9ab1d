# SPDX-License-Identifier: MIT
# gb::fits: power laws, offset power laws, tails and their error bars (GSL). Knows nothing of granular physics.
gb_add_module(fits
  SOURCES bootstrap.cpp power_law.cpp regime.cpp series.cpp series_csv.cpp tail.cpp window.cpp
  DEPS gb::core
  PRIVATE_DEPS GSL::gsl)

# Benchmark: a fit with 1000 bootstrap resamples of a 10,000-point series (docs/fits.md).
if(GB_BUILD_BENCH)
  find_package(benchmark QUIET)
endif()
if(GB_BUILD_BENCH AND TARGET benchmark::benchmark)
  add_executable(bench_fits ${PROJECT_SOURCE_DIR}/bench/fits_bench.cpp)
  target_link_libraries(bench_fits PRIVATE gb::fits GSL::gsl benchmark::benchmark)
  gb_warnings(bench_fits)
endif()

# Under the sanitizers the fits' bootstraps (thousands of resamples) dominate the unit tests' time: at -O1 they
# run several times faster (Tail.BootstrapAgreesWithFisherAndSystematicsAreCombined: 23 s -> 3 s), for ~9 s more
# compile time.
if(GB_SANITIZE)
  target_compile_options(gb_fits PRIVATE -O1)
endif()
