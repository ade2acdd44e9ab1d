# SPDX-License-Identifier: MIT
# libFuzzer targets (clang, -DGB_FUZZ=ON, with GB_SANITIZE=ON for ASan + UBSan): `make fuzz` builds them in
# build-fuzz/ and runs each for a bounded time, seeded with the bundled cases and fuzz/seeds/.
function(gb_add_fuzzer name)
  cmake_parse_arguments(F "" "" "SOURCES;LIBS" ${ARGN})
  add_executable(${name} ${F_SOURCES})
  target_link_libraries(${name} PRIVATE ${F_LIBS})
  target_compile_options(${name} PRIVATE -fsanitize=fuzzer)
  target_link_options(${name} PRIVATE -fsanitize=fuzzer)
  gb_warnings(${name})
  gb_sanitize(${name})
endfunction()

gb_add_fuzzer(fuzz_case SOURCES fuzz_case.cpp LIBS gb::core)
gb_add_fuzzer(fuzz_initial_csv SOURCES fuzz_initial_csv.cpp LIBS gb::core)
gb_add_fuzzer(fuzz_frames SOURCES fuzz_frames.cpp LIBS gb::core gb::piv ${OpenCV_LIBS})
target_include_directories(fuzz_frames SYSTEM PRIVATE ${OpenCV_INCLUDE_DIRS})
