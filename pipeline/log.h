// Logs and progress go to stderr; results and summaries go to stdout.
#pragma once

#include <functional>
#include <string>

#include <fmt/format.h>

namespace sgcal {

enum class LogLevel { kQuiet = 0, kInfo = 1, kDebug = 2 };

void SetLogLevel(LogLevel level);
LogLevel GetLogLevel();
void LogLine(LogLevel level, const std::string& line);

template <typename... Args>
void LogInfo(fmt::format_string<Args...> f, Args&&... args) {
  LogLine(LogLevel::kInfo, fmt::format(f, std::forward<Args>(args)...));
}
template <typename... Args>
void LogDebug(fmt::format_string<Args...> f, Args&&... args) {
  LogLine(LogLevel::kDebug, fmt::format(f, std::forward<Args>(args)...));
}

// A progress callback (done, total) that rewrites one stderr line
// "sgcal: <verb> done/total frames" at the info level; on a terminal only, so
// logs of scripted runs stay clean (the summary line is always printed).
std::function<void(int, int)> FrameProgress(const std::string& verb);

}  // namespace sgcal
