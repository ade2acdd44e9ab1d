# SPDX-License-Identifier: MIT
# gb::piv tests. They draw frames with OpenCV types, so they link OpenCV next to gb::piv.
gb_add_test(piv_tests
  SOURCES piv_test.cpp detect_test.cpp range_test.cpp
  LIBS gb::piv gb::core ${OpenCV_LIBS} nlohmann_json::nlohmann_json fmt::fmt)
# Detection on the paper's camera with the worst film (1200 x 1200 px frames): ~1 s per test.
if(GB_HEAVY_TESTS)
  gb_add_test(piv_detect_film_tests SOURCES detect_film_test.cpp LIBS gb::piv gb::core ${OpenCV_LIBS} fmt::fmt
              LABELS heavy)
endif()
# End-to-end tests of the command, when it is built.
if(TARGET granbench)
  gb_add_test(piv_cli_tests SOURCES cli_test.cpp LIBS gb::core fmt::fmt LABELS e2e)
  target_compile_definitions(piv_cli_tests PRIVATE GB_EXE="$<TARGET_FILE:granbench>")
  add_dependencies(piv_cli_tests granbench)
  gb_add_test(piv_detect_cli_tests SOURCES detect_cli_test.cpp
              LIBS gb::piv gb::core ${OpenCV_LIBS} nlohmann_json::nlohmann_json fmt::fmt LABELS e2e)
  target_compile_definitions(piv_detect_cli_tests PRIVATE GB_EXE="$<TARGET_FILE:granbench>")
  add_dependencies(piv_detect_cli_tests granbench)
  # The E_T validation on two simulated collisions (the default case's geometry, 0.3 s; small clusters):
  # ~4 s (run + render + piv), so it runs in `make test`.
  gb_add_test(piv_collision_tests SOURCES collision_test.cpp LIBS gb::core fmt::fmt LABELS validation e2e)
  target_compile_definitions(piv_collision_tests PRIVATE GB_EXE="$<TARGET_FILE:granbench>"
                                                         GB_PIV_DATA="${CMAKE_CURRENT_SOURCE_DIR}/data")
  add_dependencies(piv_collision_tests granbench)
endif()
# File-local names shared with piv_test.cpp: compiled outside the unity build.
set_source_files_properties(detect_test.cpp range_test.cpp PROPERTIES SKIP_UNITY_BUILD_INCLUSION ON)
