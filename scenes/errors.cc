#include "scenes/errors.h"

#include <cstdio>
#include <cstdlib>

#include <fmt/format.h>

namespace sgcal {

namespace {

// What was found, as a message shows it: at most 200 characters.
std::string Cut(const std::string& s) {
  return s.size() <= 200 ? s : s.substr(0, 160) + fmt::format("... ({} characters)", s.size());
}

}  // namespace

InputError::InputError(const std::string& file, const std::string& field,
                       const std::string& expected, const std::string& got)
    : std::runtime_error(Cut(file) + ": field '" + Cut(field) + "': expected " + expected + ", got " + Cut(got)) {}

void CheckFailed(const char* condition, const char* file, int line, const std::string& message) {
  std::fprintf(stderr, "sgcal: internal check failed at %s:%d: %s: %s\n", file, line, condition,
               message.c_str());
  std::abort();
}

std::string PortableNameProblem(const std::string& name) {
  if (name.empty()) return "an empty name";
  if (name.size() > 64) return fmt::format("a name of {} characters", name.size());
  if (name[0] == '.' || name[0] == '-') return fmt::format("'{}' (starts with '{}')", name, name[0]);
  for (const char c : name) {
    const bool ok = (c >= 'A' && c <= 'Z') || (c >= 'a' && c <= 'z') || (c >= '0' && c <= '9') || c == '.' || c == '_' || c == '-';
    if (!ok) {
      const unsigned char u = static_cast<unsigned char>(c);
      return u >= 0x20 && u < 0x7f ? fmt::format("'{}' (has '{}')", name, c) : fmt::format("a name with byte 0x{:02x}", u);
    }
  }
  return "";
}

}  // namespace sgcal
