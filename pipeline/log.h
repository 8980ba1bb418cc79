// Logs and progress go to stderr; results and summaries go to stdout.
#pragma once

#include <functional>
#include <string>
#include <vector>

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

// While one lives, every info-level line logged (whatever the log level) is
// also kept, e.g. for the failure.txt of a run that failed (run_command.cc).
class LogCapture {
 public:
  LogCapture();
  ~LogCapture();
  LogCapture(const LogCapture&) = delete;
  LogCapture& operator=(const LogCapture&) = delete;
  std::vector<std::string> lines() const;

 private:
  std::vector<std::string> lines_;
};

// A progress callback (done, total) that rewrites one stderr line
// "sgcal: <verb> done/total <unit>" at the info level: on a terminal rewritten
// in place; otherwise one line per tenth of the total, so that logs of
// scripted runs stay short.
std::function<void(int, int)> FrameProgress(const std::string& verb, const std::string& unit = "frames");

}  // namespace sgcal
