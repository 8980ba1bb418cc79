// `sgcal calibrate`: the 30 kinematic parameters from observations (calib/).
#pragma once

#include <string>

#include <CLI/CLI.hpp>

#include "calib/paper_calibration.h"

namespace sgcal {

void AddCalibrateCommand(CLI::App& app);

// Loads, checks against the scene and calibrates; shared with `sgcal run`.
CalibrationSummary CalibrateObservationsFile(const std::string& observations_file, const Scene& a_priori_scene,
                                             const CalibrationOptions& options);

}  // namespace sgcal
