// The known, still open findings of the JSON readers (README.md), for the
// targets' SGCAL_FUZZ_SKIP_KNOWN=1 mode (fuzz_util.h): whether an exception
// that escaped a reader is one of them.
#pragma once

#include <cstddef>
#include <cstdint>

#include <nlohmann/json.hpp>

namespace sgcal::fuzz {

// 316: ShortJson (io/json_file.cc) cuts a long string value inside a UTF-8
//   sequence and dumps it with the strict error handler: json::type_error 316.
//   dump() is the only source of 316 and ShortJson the only dump on these paths.
//   Reproducers: crashes/{observations,dataset}/shortjson_cuts_utf8_type_error_316.json.
// 302: ReadJsonFile with a format (the manifest) reads j.value("format", "") of
//   an object whose "format" is not a string: json::type_error 302. Recognised
//   by the input itself, so that any other 302 still escapes.
//   Reproducer: crashes/dataset/format_not_a_string_type_error_302.json.
inline bool IsKnownJsonFinding(const nlohmann::json::type_error& e, const std::uint8_t* data, std::size_t size) {
  if (e.id == 316) return true;
  if (e.id != 302) return false;
  const nlohmann::json j = nlohmann::json::parse(data, data + size, nullptr, /*allow_exceptions=*/false);
  return j.is_object() && j.contains("format") && !j["format"].is_string();
}

}  // namespace sgcal::fuzz
