# SPDX-License-Identifier: MIT
# LAMMPS as an engine (engine/lammps.hpp): mapping, dump reader, importer, one collision in LAMMPS (skipped
# without lmp), a missing lmp through the command (exit 2).
gb_add_test(engine_tests SOURCES lammps_test.cpp LIBS gb::engine gb::sim gb::core fmt::fmt)
target_compile_definitions(engine_tests PRIVATE GB_EXE="$<TARGET_FILE:granbench>")
add_dependencies(engine_tests granbench)
# The engine cross-check target (against = "lammps"): the pipeline's second run, skipped and failed runs, the
# baseline; one small collision in LAMMPS (skipped without lmp).
gb_add_test(engine_cross_check_tests SOURCES cross_check_test.cpp
  LIBS gb::pipeline gb::compare gb::engine gb::sim gb::core fmt::fmt LABELS e2e)
# An experiment's model sides in LAMMPS (PipelineControl::side_engine), film included (label heavy).
if(GB_HEAVY_TESTS)
  gb_add_test(engine_experiment_sides_tests SOURCES experiment_sides_test.cpp
    LIBS gb::pipeline gb::compare gb::engine gb::core fmt::fmt nlohmann_json::nlohmann_json LABELS heavy)
endif()
