# SPDX-License-Identifier: MIT
gb_add_test(core_tests
  SOURCES case_test.cpp case_apparatus_test.cpp case_experiment_test.cpp initial_conditions_test.cpp trajectory_test.cpp units_test.cpp
  LIBS gb::core)
