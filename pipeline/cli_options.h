// Helpers the sub-commands share to turn option text into typed values.
#pragma once

#include <array>
#include <optional>
#include <sstream>
#include <string>
#include <string_view>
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

// The flags that set a DetectorOptions field, one table for every command that has them (detect, run,
// evaluate-detector), so that a value the detector refuses is reported under the flag the user typed. `field`
// is the path DetectorOptions::Validate() names ("step." before StepFitOptions' fields).
struct DetectorFlag {
  std::string_view field, flag;
};
inline constexpr std::array<DetectorFlag, 6> kDetectorFlags = {{
    {"edge_candidates", "--edge-candidates"},
    {"model_error_scale", "--model-error-scale"},
    {"pair_width_px", "--pair-width-px"},
    {"reach_error_scale", "--reach-error-scale"},
    {"step.inside_half_width_px", "--inside-reach-px"},
    {"step.profile_consistency_sd", "--profile-consistency"},
}};

// `message`, a Validate() message that names a detector field (after any prefix such as "run: detector: "), led
// by the flag that sets it: "--inside-reach-px: run: detector: step.inside_half_width_px: expected ...". A field
// counts as a whole name followed by ':'; the first one in the message wins; unchanged when it names none.
inline std::string NameDetectorFlag(const std::string& message) {
  size_t first = std::string::npos;
  std::string_view flag;
  for (const DetectorFlag& f : kDetectorFlags) {
    // The field as a whole name: at the start or after a space, and followed by ':'.
    for (size_t at = message.find(f.field); at != std::string::npos; at = message.find(f.field, at + 1)) {
      const size_t end = at + f.field.size();
      if ((at == 0 || message[at - 1] == ' ') && end < message.size() && message[end] == ':') {
        if (at < first) first = at, flag = f.flag;
        break;
      }
    }
  }
  return flag.empty() ? message : fmt::format("{}: {}", flag, message);
}

}  // namespace sgcal
