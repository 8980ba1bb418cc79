// `sgcal calibrate`: the 30 kinematic parameters from observations (calib/).
#pragma once

#include <CLI/CLI.hpp>

namespace sgcal {

void AddCalibrateCommand(CLI::App& app);

}  // namespace sgcal
