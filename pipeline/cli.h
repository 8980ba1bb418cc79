// The `sgcal` command line: sub-commands, --help on each, and the exit codes
// of conventions.md (0 success, 2 bad usage or input, 1 a run that failed).
#pragma once

namespace sgcal {

inline constexpr int kExitOk = 0;
inline constexpr int kExitRunFailed = 1;
inline constexpr int kExitBadInput = 2;

int RunCli(int argc, char** argv);

}  // namespace sgcal
