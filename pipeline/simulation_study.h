// The simulation study (`sgcal simulate`): the paper's protocol of section
// 4.3 (calib/simulation.h) for each reading of Table 1's angle unit and each
// method asked for, gathered into conventions.md's `sgcal-simulation` file,
// with the table printed beside the paper's Table 2.
#pragma once

#include <cstdint>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "calib/simulation.h"

namespace sgcal {

struct SimulationStudyOptions {
  std::vector<AngleReading> readings = {AngleReading::kDegrees, AngleReading::kRadians};
  std::vector<CalibrationMethod> methods = {CalibrationMethod::kPaper};  // the first fills each reading's fields
  SimulationOptions simulation;  // its reading and calibration.method are set per run
  // Folder (that the caller owns) for each trial's injected observations, true and a priori scenes
  // (READING/trial_NNN/), first method only; "" for none.
  std::string observations_dir;
  std::string Validate() const;
};

struct SimulationStudyResult {
  nlohmann::json simulation;                 // what simulation.json holds
  std::vector<ReadingSummary> first_method;  // per reading
  std::string table;                         // Table 2 beside ours, dX and dE (stdout)
};

// InputError for bad options, RunError when every trial of a reading fails.
SimulationStudyResult RunSimulationStudy(const Scene& scene, std::uint64_t seed, const SimulationStudyOptions& options);

}  // namespace sgcal
