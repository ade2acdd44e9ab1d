# SPDX-License-Identifier: MIT
gb_add_test(sim_tests
  SOURCES contact/hertz_viscoelastic_test.cpp collision_test.cpp neighbor_test.cpp walls_test.cpp scene_test.cpp
          determinism_test.cpp pairs_test.cpp field_test.cpp apparatus_test.cpp relax_test.cpp
  LIBS gb::sim)

# The fast paths of Simulation::advance: batching, fused kicks, cell order, OpenMP threads (docs/performance.md).
gb_add_test(sim_threads_tests SOURCES threads_test.cpp LIBS gb::sim)

# run.integrator and run.dt = "adaptive" (docs/model.md, "Methods").
gb_add_test(sim_methods_tests SOURCES methods_test.cpp LIBS gb::sim)

# The neighbour list's skin chosen from the scene (run.skin = "auto", sim/neighbor/skin.hpp).
gb_add_test(sim_skin_tests SOURCES skin_test.cpp LIBS gb::sim)

# run.onset = "exact" (sim/contact/onset.hpp; docs/model.md, "The contact's onset").
gb_add_test(sim_onset_tests SOURCES onset_test.cpp LIBS gb::sim)
