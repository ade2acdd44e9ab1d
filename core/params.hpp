// SPDX-License-Identifier: MIT
// A flat table of named numeric parameters read from a case file (the [model] section), with checked access:
// every read states what it accepts, and keys nobody read are reported as unknown.
#pragma once

#include <map>
#include <set>
#include <string>
#include <string_view>

namespace gb::core {

enum class Accept { finite, non_negative, positive };

class ParamTable {
 public:
  explicit ParamTable(std::string where = "parameters") : where_(std::move(where)) {}

  void set(const std::string& key, double value) { values_[key] = value; }

  // The value of `key`, or `fallback` when absent; throws InputError when it breaks `accept`.
  double get(const std::string& key, double fallback, Accept accept) const;

  // Throws InputError for a key that no get/require asked for, suggesting the closest known key.
  void reject_unknown() const;

  const std::map<std::string, double>& values() const { return values_; }

  // Equal values: where they were read and which were asked for are not part of the table's content.
  bool operator==(const ParamTable& other) const { return values_ == other.values_; }
  const std::string& where() const { return where_; }

 private:
  double checked(const std::string& key, double value, Accept accept) const;

  std::string where_;
  std::map<std::string, double> values_;
  mutable std::set<std::string, std::less<>> asked_;
};

}  // namespace gb::core
