// SPDX-License-Identifier: MIT
#include "core/params.hpp"

#include <cmath>
#include <vector>

#include "core/error.hpp"
#include "core/strings.hpp"

namespace gb::core {

double ParamTable::checked(const std::string& key, double value, Accept accept) const {
  if (!std::isfinite(value))
    throw InputError(fmt::format("{}.{} = {}: must be a finite number", where_, key, value));
  if (accept == Accept::non_negative && value < 0.0) {
    throw InputError(fmt::format("{}.{} = {}: must be >= 0", where_, key, value));
  }
  if (accept == Accept::positive && value <= 0.0) {
    throw InputError(fmt::format("{}.{} = {}: must be > 0", where_, key, value));
  }
  return value;
}

double ParamTable::get(const std::string& key, double fallback, Accept accept) const {
  asked_.insert(key);
  const auto it = values_.find(key);
  return checked(key, it == values_.end() ? fallback : it->second, accept);
}

void ParamTable::reject_unknown() const {
  std::vector<std::string_view> known(asked_.begin(), asked_.end());
  for (const auto& [key, value] : values_) {
    if (!asked_.contains(key)) {
      throw InputError(fmt::format("{}.{}: unknown key{}; known keys: {}", where_, key,
                                   did_you_mean(key, known), quoted_list(known)));
    }
  }
}

}  // namespace gb::core
