# SPDX-License-Identifier: MIT
# One file per subcommand; a new subcommand adds its file and its module here and one line in main.cpp.
set(GB_APP_SOURCES main.cpp cmd_run.cpp cmd_collide.cpp cmd_render.cpp cmd_piv.cpp cmd_detect.cpp cmd_bench.cpp cmd_fit.cpp cmd_compare.cpp cmd_report.cpp interrupt.cpp)
set(GB_APP_LIBS gb::core gb::sim gb::piv gb::fits gb::compare gb::pipeline gb::report)

add_executable(granbench ${GB_APP_SOURCES})
target_link_libraries(granbench PRIVATE ${GB_APP_LIBS} CLI11::CLI11 nlohmann_json::nlohmann_json fmt::fmt)
# CLI11 and nlohmann/json are header-only and large: compiled once for all the subcommands' files.
target_precompile_headers(granbench PRIVATE <CLI/CLI.hpp> <fmt/format.h> <nlohmann/json.hpp> <filesystem> <string>
                          <vector>)
gb_warnings(granbench)
gb_sanitize(granbench)
