// `sgcal run`: the whole pipeline on synthetic data with exact ground truth.
//
// The scene's platform is the ground truth; the a priori model is drawn from
// it as in the paper (each of the 30 parameters + uniform noise of half-width
// 2 mm, seeded). Render the pose plan from every placement (3 shots per pose,
// encoder noise 3 um), detect the legs with the a priori model, calibrate,
// then compare with the truth: gains (eq. 12), dX and dE before and after
// (eq. 13-14) over ten random poses. Writes into OUT:
//   dataset/           the rendered images, truth and manifest (sgcal render)
//   a_priori.yaml      the scene with the a priori platform (what detect and calibrate used)
//   observations.json  (sgcal detect), calibration.json (sgcal calibrate)
//   report.json        conventions.md's report, figure5.png the paper's Figure 5
// `--expect BASELINE.json` compares the figures with an earlier report.
#pragma once

#include <string>
#include <vector>

#include <CLI/CLI.hpp>
#include <nlohmann/json.hpp>

namespace sgcal {

void AddRunCommand(CLI::App& app);

struct ExpectOptions {
  double relative_tolerance = 0.10;   // a figure may be this much worse ...
  double absolute_tolerance_m = 1e-6;     // ... plus this (lengths)
  double absolute_tolerance_rad = 1e-6;   // ... plus this (angles)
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
