// `sgcal compare`: a calibration result against a ground-truth scene
// (gains eq. 12, dX and dE eq. 13-14), for results of sgcal or of other tools.
#pragma once

#include <CLI/CLI.hpp>

namespace sgcal {

void AddCompareCommand(CLI::App& app);

}  // namespace sgcal
