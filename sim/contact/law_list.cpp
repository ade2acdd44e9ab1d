// SPDX-License-Identifier: MIT
#include "sim/contact/law_list.hpp"

#include <optional>

#include "core/error.hpp"
#include "core/strings.hpp"

namespace gb::sim::contact {

namespace {
[[noreturn]] void unknown_law(std::string_view where, std::string_view law) {
  throw InputError(fmt::format("{}.law = \"{}\": unknown contact law{}; expected {}", where, law,
                               core::did_you_mean(law, Laws::names), core::quoted_list(Laws::names)));
}

template <class... Ls>
AnyLawParams make_from(LawList<Ls...>, const core::ModelSpec& model) {
  std::optional<AnyLawParams> made;
  ((model.law == Ls::name ? (made = Ls::from_params(model.params), true) : false) || ...);
  if (!made) unknown_law(model.params.where(), model.law);
  model.params.reject_unknown();
  return *made;
}

template <class... Ls>
std::span<const LawParameter> parameters_of(LawList<Ls...>, std::string_view law) {
  std::span<const LawParameter> found;
  bool known = false;
  ((law == Ls::name ? (found = Ls::parameters, known = true) : false) || ...);
  if (!known) unknown_law("model", law);
  return found;
}
}  // namespace

AnyLawParams make_law(const core::ModelSpec& model) {
  return make_from(Laws{}, model);
}

std::span<const LawParameter> law_parameters(std::string_view law) {
  return parameters_of(Laws{}, law);
}

std::string_view law_name(const AnyLawParams& law) {
  return std::visit([](const auto& p) { return std::decay_t<decltype(p)>::Law::name; }, law);
}

}  // namespace gb::sim::contact
