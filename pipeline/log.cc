#include "pipeline/log.h"

#include <atomic>
#include <cstdio>

namespace sgcal {
namespace {
std::atomic<int> g_level{static_cast<int>(LogLevel::kInfo)};
}

void SetLogLevel(LogLevel level) { g_level = static_cast<int>(level); }
LogLevel GetLogLevel() { return static_cast<LogLevel>(g_level.load()); }

void LogLine(LogLevel level, const std::string& line) {
  if (static_cast<int>(level) > g_level.load()) return;
  std::fprintf(stderr, "sgcal: %s\n", line.c_str());
}

}  // namespace sgcal
