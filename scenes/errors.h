// Error types and programmer-misuse checks.
//
// Data-dependent failures are exceptions carrying context:
//  - InputError: bad usage or bad input (exit code 2). The message names the
//    file, the field and what was expected versus what was found.
//  - RunError: a run that could not succeed (exit code 1), e.g. a solver that
//    did not converge or a pose outside the workspace.
// Programmer misuse (broken invariants) is caught by SGCAL_CHECK, which aborts
// with the failed condition, as glog's CHECK does.
#pragma once

#include <stdexcept>
#include <string>

namespace sgcal {

class InputError : public std::runtime_error {
 public:
  explicit InputError(const std::string& message) : std::runtime_error(message) {}
  // "<file>: field '<field>': expected <expected>, got <got>"
  InputError(const std::string& file, const std::string& field, const std::string& expected,
             const std::string& got);
};

class RunError : public std::runtime_error {
 public:
  explicit RunError(const std::string& message) : std::runtime_error(message) {}
};

// Names that become file or folder names (cameras, frame ids): 1 to 64
// characters of [A-Za-z0-9._-], not starting with '.' or '-'. So a name from
// input can never leave the folder it is written in ('/', '..'), hide a file,
// or carry bytes that are not UTF-8. Empty when `name` is portable, else what
// is wrong with it.
std::string PortableNameProblem(const std::string& name);
inline constexpr const char* kPortableNameRule =
    "a name of 1 to 64 characters of A-Z a-z 0-9 . _ - not starting with '.' or '-'";

[[noreturn]] void CheckFailed(const char* condition, const char* file, int line,
                              const std::string& message);

}  // namespace sgcal

#define SGCAL_CHECK(cond, msg)                                 \
  do {                                                         \
    if (!(cond)) ::sgcal::CheckFailed(#cond, __FILE__, __LINE__, (msg)); \
  } while (false)
