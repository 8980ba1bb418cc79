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
// `--expect BASELINE.json` compares the figures with an earlier report
// (pipeline/baseline.h). The work itself is RunExperiment (pipeline/run_experiment.h).
#pragma once

#include <CLI/CLI.hpp>

namespace sgcal {

void AddRunCommand(CLI::App& app);

}  // namespace sgcal
