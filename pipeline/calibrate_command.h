// `sgcal calibrate`: the 30 kinematic parameters from observations (calib/).
#pragma once

#include <string>
#include <vector>

#include <CLI/CLI.hpp>

#include "calib/paper_calibration.h"

namespace sgcal {

void AddCalibrateCommand(CLI::App& app);

// Loads an observations file, checks it against the scene and groups it per
// pose (shots averaged); shared with `sgcal run`, which calibrates it with
// several methods.
std::vector<PlacementMeasurements> LoadMeasurements(const std::string& observations_file, const Scene& a_priori_scene,
                                                    AxisPoint axis_point);

// Calibrate(), with the observations file named in identifiability refusals.
CalibrationSummary CalibrateMeasurements(const std::vector<PlacementMeasurements>& measurements,
                                         const std::string& observations_file, const Scene& a_priori_scene,
                                         const CalibrationOptions& options);

}  // namespace sgcal
