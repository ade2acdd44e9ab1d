# SPDX-License-Identifier: MIT
# End-to-end tests of the granbench command: exit codes and messages.
gb_add_test(cli_tests SOURCES cli_test.cpp LIBS gb::core fmt::fmt nlohmann_json::nlohmann_json LABELS e2e)
target_compile_definitions(cli_tests PRIVATE GB_EXE="$<TARGET_FILE:granbench>")
add_dependencies(cli_tests granbench)
gb_add_test(gate_tests SOURCES gate_test.cpp LIBS gb::core fmt::fmt nlohmann_json::nlohmann_json LABELS e2e)
target_compile_definitions(gate_tests PRIVATE GB_EXE="$<TARGET_FILE:granbench>")
add_dependencies(gate_tests granbench)
gb_add_test(experiment_tests SOURCES experiment_test.cpp LIBS gb::core fmt::fmt nlohmann_json::nlohmann_json
  LABELS e2e)
target_compile_definitions(experiment_tests PRIVATE GB_EXE="$<TARGET_FILE:granbench>")
add_dependencies(experiment_tests granbench)
