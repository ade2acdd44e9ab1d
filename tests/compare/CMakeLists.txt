# SPDX-License-Identifier: MIT
gb_add_test(compare_tests
  SOURCES metric_test.cpp metrics_energy_test.cpp metrics_velocity_test.cpp metrics_conservation_test.cpp
          run_data_test.cpp score_test.cpp experiment_test.cpp
  LIBS gb::compare gb::core gb::fits)
