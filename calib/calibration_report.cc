#include "calib/calibration_report.h"

#include <cmath>

#include <fmt/format.h>

namespace sgcal {

std::string Table2Text(const IdentificationParameters& gt, const IdentificationParameters& ini,
                       const IdentificationParameters& id) {
  std::string s = fmt::format("{:<6} {:>13} {:>13} {:>13} {:>11} {:>9}\n", "param", "truth (mm)", "a priori (mm)",
                              "identified", "error (um)", "gain (%)");
  for (int i = 0; i < kNumParameters; ++i)
    s += fmt::format("{:<6} {:>13.4f} {:>13.4f} {:>13.4f} {:>11.2f} {:>9.1f}\n", ParameterNames()[static_cast<size_t>(i)],
                     gt[i] * 1e3, ini[i] * 1e3, id[i] * 1e3, (id[i] - gt[i]) * 1e6,
                     100.0 * CalibrationGain(id[i], ini[i], gt[i]));
  return s;
}

nlohmann::json ParametersReportJson(const IdentificationParameters& gt, const IdentificationParameters& ini,
                                    const IdentificationParameters& id) {
  nlohmann::json out = nlohmann::json::object();
  for (int i = 0; i < kNumParameters; ++i) {
    const double gain = CalibrationGain(id[i], ini[i], gt[i]);
    out[ParameterNames()[static_cast<size_t>(i)]] = {{"ground_truth", gt[i]},
                                                     {"initial", ini[i]},
                                                     {"identified", id[i]},
                                                     {"gain", std::isfinite(gain) ? nlohmann::json(gain) : nlohmann::json(nullptr)},
                                                     {"abs_error_m", std::abs(id[i] - gt[i])}};
  }
  return out;
}

nlohmann::json AccuracyJson(const AccuracySummary& before, const AccuracySummary& after) {
  // A model whose forward kinematics failed at every pose has no error to show: null, not 0.
  auto value = [](const AccuracySummary& s, double v) { return s.poses > 0 ? nlohmann::json(v) : nlohmann::json(nullptr); };
  return {{"poses", after.poses},
          {"failed_poses", after.failed + before.failed},
          {"position_error_before_m", value(before, before.mean_position_error_m)},
          {"position_error_after_m", value(after, after.mean_position_error_m)},
          {"orientation_error_before_rad", value(before, before.mean_orientation_error_rad)},
          {"orientation_error_after_rad", value(after, after.mean_orientation_error_rad)},
          {"max_position_error_before_m", value(before, before.max_position_error_m)},
          {"max_position_error_after_m", value(after, after.max_position_error_m)},
          {"max_orientation_error_before_rad", value(before, before.max_orientation_error_rad)},
          {"max_orientation_error_after_rad", value(after, after.max_orientation_error_rad)}};
}

nlohmann::json ParametersJson(const IdentificationParameters& p) {
  nlohmann::json out = nlohmann::json::object();
  for (int i = 0; i < kNumParameters; ++i) out[ParameterNames()[static_cast<size_t>(i)]] = p[i];
  return out;
}

}  // namespace sgcal
