// Helpers the sub-commands share to turn option text into typed values.
#pragma once

#include <optional>
#include <sstream>
#include <string>
#include <vector>

#include <fmt/format.h>

#include "scenes/errors.h"

namespace sgcal {

// "a,b,c" -> {"a", "b", "c"} (empty items dropped).
inline std::vector<std::string> SplitList(const std::string& s) {
  std::vector<std::string> out;
  std::stringstream ss(s);
  for (std::string item; std::getline(ss, item, ',');)
    if (!item.empty()) out.push_back(item);
  return out;
}

// A comma-separated list of enum names, each parsed by `parse` (returning
// std::optional<E>); InputError "OPTION: expected EXPECTED, got 'X'" otherwise.
template <typename Parse>
auto ParseEnumList(const std::string& text, const std::string& option, const std::string& expected, Parse parse) {
  using E = typename decltype(parse(std::string()))::value_type;
  std::vector<E> out;
  for (const std::string& item : SplitList(text)) {
    const std::optional<E> v = parse(item);
    if (!v) throw InputError(fmt::format("{}: expected {}, got '{}'", option, expected, item));
    out.push_back(*v);
  }
  if (out.empty()) throw InputError(fmt::format("{}: expected {}, got an empty list", option, expected));
  return out;
}

}  // namespace sgcal
