// Plots made by the scripts in scripts/ (matplotlib, Debian's python3-matplotlib).
#pragma once

#include <sys/types.h>

#include <string>
#include <vector>

namespace sgcal {

// Runs scripts/<script> with /usr/bin/python3 and the arguments as an
// argument vector (posix_spawn, no shell; its output goes to stderr); false
// (and a log line) when Python or matplotlib is missing or it fails.
bool RunPlotScript(const std::string& script, const std::vector<std::string>& args);

// The same script started early, so that Python and matplotlib load (~0.5 s)
// while other work runs; the script is passed --when-told first and waits
// for the line "go" on its stdin (a socket to this process) before it reads
// its input. Go() tells it and waits for it, with RunPlotScript's result and
// log lines. Destroyed without Go() (the run failed before its input
// existed): the script is told nothing, sees the end of its input, exits
// without writing, and is waited for.
class PendingPlot {
 public:
  PendingPlot(const std::string& script, const std::vector<std::string>& args);
  ~PendingPlot();
  PendingPlot(const PendingPlot&) = delete;
  PendingPlot& operator=(const PendingPlot&) = delete;
  bool Go();

 private:
  std::string script_;
  std::vector<std::string> args_;
  bool run_at_go_ = false;  // no socket: Go() runs the script as RunPlotScript does
  pid_t pid_ = -1;          // -1: not running (Python or the script missing, spawn failed, or done)
  int socket_ = -1;
};

}  // namespace sgcal
