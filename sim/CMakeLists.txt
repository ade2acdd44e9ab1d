# SPDX-License-Identifier: MIT
gb_add_module(sim
  SOURCES apparatus.cpp bench_scenes.cpp checkpoint.cpp collide.cpp contact/law_list.cpp neighbor/neighbor_list.cpp neighbor/skin.cpp field.cpp health.cpp pairs.cpp relax.cpp run.cpp scene.cpp simulation.cpp state.cpp
  DEPS gb::core OpenMP::OpenMP_CXX)
# IEEE results unchanged; lets the contact-force pass vectorise std::sqrt (sim/contact/force_loop.hpp).
target_compile_options(gb_sim PRIVATE -fno-math-errno)

# Where the integrators fail: the largest stable step of an elastic head-on collision per integrator, by
# bisection (docs/model.md, "Stability limits"). Not a test: `build/sim/bench_stability`.
if(GB_BUILD_BENCH)
  add_executable(bench_stability ${PROJECT_SOURCE_DIR}/bench/stability_limits.cpp)
  target_link_libraries(bench_stability PRIVATE gb::sim)
  gb_warnings(bench_stability)
endif()
