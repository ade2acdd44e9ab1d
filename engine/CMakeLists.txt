# SPDX-License-Identifier: MIT
# gb::engine: other engines for a case (LAMMPS, docs/lammps.md): export, run, import into the native formats.
gb_add_module(engine
  SOURCES lammps.cpp lammps_pairs.cpp
  DEPS gb::core
  PRIVATE_DEPS gb::sim fmt::fmt nlohmann_json::nlohmann_json)
gb_light_optimization(gb_engine)
