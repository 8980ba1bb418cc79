// Tables and JSON pieces shared by `sgcal calibrate`, `run` and `simulate`:
// the paper's Table 2 layout (ground truth, a priori, identified, gain per
// parameter, eq. 12) and the accuracy block of conventions.md (eq. 13-14).
#pragma once

#include <string>

#include <nlohmann/json.hpp>

#include "calib/evaluation.h"
#include "scenes/identification.h"

namespace sgcal {

// Fixed-width text table, mm and %, one row per parameter.
std::string Table2Text(const IdentificationParameters& ground_truth, const IdentificationParameters& initial,
                       const IdentificationParameters& identified);

// {"x_A2": {"ground_truth", "initial", "identified", "gain", "abs_error_m"}, ...} in metres.
nlohmann::json ParametersReportJson(const IdentificationParameters& ground_truth, const IdentificationParameters& initial,
                                    const IdentificationParameters& identified);

// {"poses", "position_error_before_m", "position_error_after_m", "orientation_error_before_rad", ...};
// the figures of a summary with no pose (forward kinematics failed at every one) are null.
nlohmann::json AccuracyJson(const AccuracySummary& before, const AccuracySummary& after);

// The 30 values as {"x_A2": v, ...}.
nlohmann::json ParametersJson(const IdentificationParameters& p);

}  // namespace sgcal
