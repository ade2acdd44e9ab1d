// SPDX-License-Identifier: MIT
// A case and the case parsed back from its resolved_toml(): equal as whole structs (every field compared by
// the defaulted operator==, so a field added later is compared too), after the provenance that a re-parse
// cannot keep is set aside: the file read, the lines of targets and release clusters in it, the unit system
// the values were written in (the echo is reduced; the values are compared, already reduced), and the list
// of the other variants the file defines (the echo is the one variant that was run).
#pragma once

#include <gtest/gtest.h>

#include "core/case.hpp"

namespace gb::core::test {

inline Case without_provenance(Case c) {
  c.file.clear();
  c.variants.clear();
  c.units.system = Units::System::reduced;
  for (auto& t : c.targets) {
    t.line = 0;
    for (auto& [key, value] : t.keys)
      value.line = 0;
  }
  for (auto& r : c.initial.release)
    r.line = 0;
  return c;
}

inline void expect_equivalent(const Case& original, const Case& echoed) {
  const Case a = without_provenance(original), b = without_provenance(echoed);
  // section by section, so that a failure names the section
  EXPECT_EQ(a.name, b.name);
  EXPECT_EQ(a.description, b.description);
  EXPECT_EQ(a.variant, b.variant);
  EXPECT_EQ(a.variant_why, b.variant_why);
  EXPECT_TRUE(a.units == b.units);
  EXPECT_TRUE(a.box == b.box);
  EXPECT_TRUE(a.field == b.field);
  EXPECT_TRUE(a.initial == b.initial);
  EXPECT_TRUE(a.pairs == b.pairs);
  EXPECT_TRUE(a.model == b.model);
  EXPECT_TRUE(a.run == b.run);
  EXPECT_TRUE(a.film == b.film);
  EXPECT_TRUE(a.experiment == b.experiment);
  EXPECT_TRUE(a.targets == b.targets);
  EXPECT_TRUE(a == b);
}

}  // namespace gb::core::test
