// SPDX-License-Identifier: MIT
// One parameter of a contact law, as the law declares it: the one place of its key, default, range, unit and
// description. The case reader (Law::from_params), `granbench collide`'s options and the bench scenes all read
// the law's table, so a default is written once.
#pragma once

#include <string_view>

#include "core/params.hpp"

namespace gb::sim::contact {

struct LawParameter {
  std::string_view key;   // [model] key and `collide --KEY`
  double fallback;        // the default (for the paper's law: the paper's value)
  core::Accept accept;    // the range the case reader enforces
  std::string_view unit;  // reduced units
  std::string_view help;  // one line for --help and the docs
};

}  // namespace gb::sim::contact
