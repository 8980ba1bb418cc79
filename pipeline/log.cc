#include "pipeline/log.h"

#include "scenes/errors.h"

#include <unistd.h>

#include <atomic>
#include <algorithm>
#include <cstdio>
#include <mutex>

namespace sgcal {
namespace {
std::atomic<int> g_level{static_cast<int>(LogLevel::kInfo)};
std::mutex g_capture_mutex;
std::vector<std::string>* g_capture = nullptr;  // guarded by g_capture_mutex
}  // namespace

LogCapture::LogCapture() {
  std::lock_guard<std::mutex> lock(g_capture_mutex);
  SGCAL_CHECK(g_capture == nullptr, "one LogCapture at a time");
  g_capture = &lines_;
}

LogCapture::~LogCapture() {
  std::lock_guard<std::mutex> lock(g_capture_mutex);
  g_capture = nullptr;
}

std::vector<std::string> LogCapture::lines() const {
  std::lock_guard<std::mutex> lock(g_capture_mutex);
  return lines_;
}

void SetLogLevel(LogLevel level) { g_level = static_cast<int>(level); }
LogLevel GetLogLevel() { return static_cast<LogLevel>(g_level.load()); }

void LogLine(LogLevel level, const std::string& line) {
  {
    std::lock_guard<std::mutex> lock(g_capture_mutex);
    if (g_capture != nullptr && level != LogLevel::kDebug) g_capture->push_back(line);
  }
  if (static_cast<int>(level) > g_level.load()) return;
  std::fprintf(stderr, "sgcal: %s\n", line.c_str());
}

std::function<void(int, int)> FrameProgress(const std::string& verb, const std::string& unit) {
  const bool terminal = isatty(fileno(stderr)) != 0;
  return [verb, unit, terminal](int done, int total) {
    if (GetLogLevel() < LogLevel::kInfo) return;
    if (terminal) {
      std::fprintf(stderr, "\rsgcal: %s %d/%d %s", verb.c_str(), done, total, unit.c_str());
      if (done == total) std::fputc('\n', stderr);
    } else if (done == total || done % std::max(1, total / 10) == 0) {
      std::fprintf(stderr, "sgcal: %s %d/%d %s\n", verb.c_str(), done, total, unit.c_str());
    }
  };
}

}  // namespace sgcal
