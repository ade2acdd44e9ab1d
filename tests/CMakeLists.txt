# SPDX-License-Identifier: MIT
# Tests mirror the sources: tests/<module>/<file>_test.cpp. Labels: unit (fast), regression, validation, e2e.
add_subdirectory(core)
add_subdirectory(sim)
if(TARGET granbench)
  add_subdirectory(app)
endif()
add_subdirectory(piv)
add_subdirectory(fits)
add_subdirectory(compare)
if(TARGET gb_report)
  add_subdirectory(report)
endif()
