// SPDX-License-Identifier: MIT
// Keywords: the one way an enum is read from text and named back (case files, command-line choices). A table
// of {name, value} pairs is the single list of valid names; a wrong name is answered with that list and the
// closest valid one.
#pragma once

#include <fmt/format.h>

#include <cstddef>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include "core/error.hpp"
#include "core/strings.hpp"

namespace gb::core {

template <class E>
struct Keyword {
  std::string_view name;
  E value;
};

template <class E, std::size_t N>
std::vector<std::string_view> keyword_names(const Keyword<E> (&keywords)[N]) {
  std::vector<std::string_view> names;
  for (const auto& k : keywords)
    names.push_back(k.name);
  return names;
}

// The value named `text`, or nothing.
template <class E, std::size_t N>
std::optional<E> find_keyword(const Keyword<E> (&keywords)[N], std::string_view text) {
  for (const auto& k : keywords)
    if (k.name == text) return k.value;
  return std::nullopt;
}

// The name of `value` ("?" for a value the table lacks: a bug of the table, never of the input).
template <class E, std::size_t N>
std::string_view keyword_name(const Keyword<E> (&keywords)[N], E value) {
  for (const auto& k : keywords)
    if (k.value == value) return k.name;
  return "?";
}

// "expected 'a', 'b' or 'c' (did you mean 'b'?)": what a message about the wrong name `text` goes on with.
template <class E, std::size_t N>
std::string keyword_expectation(const Keyword<E> (&keywords)[N], std::string_view text) {
  const auto names = keyword_names(keywords);
  return fmt::format("expected {}{}", quoted_list(names), did_you_mean(text, names));
}

// The value named `text`; throws InputError "WHAT = \"text\": expected 'a' or 'b' (did you mean 'a'?)".
template <class E, std::size_t N>
E parse_keyword(const Keyword<E> (&keywords)[N], std::string_view text, std::string_view what) {
  if (const auto v = find_keyword(keywords, text)) return *v;
  throw InputError(fmt::format("{} = \"{}\": {}", what, text, keyword_expectation(keywords, text)));
}

}  // namespace gb::core
