// `sgcal run --expect BASELINE.json`: the figures of a run's report against
// an earlier report, for regression tests in a lab's CI.
#pragma once

#include <string>
#include <vector>

#include <nlohmann/json.hpp>

namespace sgcal {

struct ExpectOptions {
  double relative_tolerance = 0.10;       // a figure may be this much worse ...
  double absolute_tolerance_m = 1e-6;     // ... plus this (lengths)
  double absolute_tolerance_rad = 1e-6;   // ... plus this (angles)
  std::string Validate() const;
};

// Figures of `report` worse than in `baseline` beyond the tolerances, one line
// each (empty when none). Lower is better for errors; `legs_ok` may not drop.
// InputError (naming `baseline_file` and the field) when the baseline is not a
// usable sgcal-report.
std::vector<std::string> CompareWithBaseline(const nlohmann::json& report, const nlohmann::json& baseline,
                                             const std::string& baseline_file, const ExpectOptions& options);

// Reads and checks a baseline report (InputError on failure).
nlohmann::json LoadBaseline(const std::string& path);

}  // namespace sgcal
