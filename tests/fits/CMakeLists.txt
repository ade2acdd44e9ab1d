# SPDX-License-Identifier: MIT
# Tests of gb::fits (GoogleTest, label unit). GSL is linked for the seeded synthetic inputs.
# One executable: GoogleTest's headers are then compiled once for the six files (a unity build with a
# precompiled header), not six times.
gb_add_test(fits_tests
  SOURCES bootstrap_test.cpp power_law_test.cpp regime_test.cpp series_csv_test.cpp tail_test.cpp window_test.cpp
  LIBS gb::fits GSL::gsl)

# End-to-end tests of `granbench fit`, when the command is built.
if(TARGET granbench)
  gb_add_test(fits_cmd_fit_test SOURCES cmd_fit_test.cpp LIBS nlohmann_json::nlohmann_json fmt::fmt GSL::gsl)
  target_include_directories(fits_cmd_fit_test PRIVATE ${PROJECT_SOURCE_DIR})
  target_compile_definitions(fits_cmd_fit_test PRIVATE GB_EXE="$<TARGET_FILE:granbench>")
  add_dependencies(fits_cmd_fit_test granbench)
endif()

# The benchmark, as a CTest case with label bench (one repetition; docs/fits.md has the measured figures).
if(TARGET bench_fits)
  add_test(NAME BENCH:fits COMMAND bench_fits --benchmark_filter=LogLog --benchmark_repetitions=1)
  set_tests_properties(BENCH:fits PROPERTIES LABELS bench)
endif()
