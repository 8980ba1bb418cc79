// `sgcal plan-poses`: T platform poses chosen for the best-determined
// calibration (calib/pose_selection.h), written as a scene with that plan.
#pragma once

#include <CLI/CLI.hpp>

namespace sgcal {

void AddPlanPosesCommand(CLI::App& app);

}  // namespace sgcal
