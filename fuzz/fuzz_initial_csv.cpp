// SPDX-License-Identifier: MIT
// The initial-conditions CSV reader (core::read_initial_csv), in both unit systems.
#include "core/error.hpp"
#include "core/initial_conditions.hpp"
#include "fuzz/fuzz_input.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const auto file = gb::fuzz::write_input("initial.csv", data, size);
  for (const auto system : {gb::core::Units::System::reduced, gb::core::Units::System::physical}) {
    try {
      gb::core::Units u;
      u.system = system;
      (void)gb::core::read_initial_csv(file, u);
    } catch (const gb::Error&) {
    }
  }
  return 0;
}
