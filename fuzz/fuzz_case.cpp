// SPDX-License-Identifier: MIT
// The case parser (core::load_case: every table, variants, the [[target]] tables' common keys) and the echo
// of the resolved case. Any gb::Error is a correct answer to bad input; anything else (a crash, a sanitizer
// report, another exception) is a finding. (compare::check_targets, the metrics' own keys, is not linked:
// compare/metric.cpp captures structured bindings in lambdas, which Debian's clang 14 does not compile.)
#include "core/case.hpp"
#include "core/error.hpp"
#include "fuzz/fuzz_input.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const auto file = gb::fuzz::write_input("case/case.toml", data, size);
  for (const char* variant : {"full", "ci"}) {
    try {
      gb::core::CaseOptions o;
      o.variant = variant;
      o.fallback_to_full = true;
      const auto c = gb::core::load_case(file, o);
      (void)c.resolved_toml();
    } catch (const gb::Error&) {
    }
  }
  return 0;
}
