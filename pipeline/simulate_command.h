// `sgcal simulate`: the paper's simulation study (section 4.3), noise injected
// on the measured axes (calib/simulation.h), both readings of Table 1.
#pragma once

#include <CLI/CLI.hpp>

namespace sgcal {

void AddSimulateCommand(CLI::App& app);

}  // namespace sgcal
