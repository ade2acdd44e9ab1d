# SPDX-License-Identifier: MIT
# gb::pipeline: a case through the chain it asks for (simulate, film, PIV, score), and suites of cases run in
# parallel processes. The one layer that sees sim, piv and compare together.
gb_add_module(pipeline
  SOURCES pipeline.cpp suite.cpp process.cpp film.cpp experiment.cpp sweep.cpp
  DEPS gb::core gb::compare
  PRIVATE_DEPS gb::sim gb::piv gb::engine fmt::fmt nlohmann_json::nlohmann_json PkgConfig::TOMLPP)
gb_light_optimization(gb_pipeline)
