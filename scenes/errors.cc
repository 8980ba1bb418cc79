#include "scenes/errors.h"

#include <cstdio>
#include <cstdlib>

namespace sgcal {

InputError::InputError(const std::string& file, const std::string& field,
                       const std::string& expected, const std::string& got)
    : std::runtime_error(file + ": field '" + field + "': expected " + expected + ", got " + got) {}

void CheckFailed(const char* condition, const char* file, int line, const std::string& message) {
  std::fprintf(stderr, "sgcal: internal check failed at %s:%d: %s: %s\n", file, line, condition,
               message.c_str());
  std::abort();
}

}  // namespace sgcal
