// Plots made by the scripts in scripts/ (matplotlib, Debian's python3-matplotlib).
#pragma once

#include <string>
#include <vector>

namespace sgcal {

// Runs scripts/<script> with /usr/bin/python3 and the arguments as an
// argument vector (posix_spawn, no shell; its output goes to stderr); false
// (and a log line) when Python or matplotlib is missing or it fails.
bool RunPlotScript(const std::string& script, const std::vector<std::string>& args);

}  // namespace sgcal
