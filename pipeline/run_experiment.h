// The run experiment (`sgcal run`): the whole pipeline on synthetic data with
// exact ground truth.
//
// The scene's platform is the ground truth; the a priori model is drawn from
// it as in the paper (each of the 30 parameters + uniform noise of half-width
// `perturbation_m`, seeded). Render the pose plan from every placement
// (`shots` per pose, encoder noise), detect the legs with the a priori model,
// calibrate with each method, then compare with the truth: gains (eq. 12),
// dX and dE before and after (eq. 13-14) over random poses. Writes into
// `out_dir` (a folder the caller owns):
//   dataset/           the rendered images, truth and manifest (render/dataset.h)
//   a_priori.yaml      the scene with the a priori platform (what detect and calibrate used)
//   observations.json  (vision/detect_dataset.h)
//   calibration.json   the first method's result; calibration_<method>.json the others'
//   report.json        conventions.md's report (no timings: same seed, same bytes)
#pragma once

#include <functional>
#include <optional>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "calib/solution_check.h"
#include "calib/evaluation.h"
#include "calib/paper_calibration.h"
#include "render/dataset.h"
#include "scenes/scene.h"
#include "vision/detect_dataset.h"

namespace sgcal {

struct RunExperimentOptions {
  std::vector<CalibrationMethod> methods = {CalibrationMethod::kMaximumLikelihood, CalibrationMethod::kPaper};
  DetectorKind detector = DetectorKind::kModelStep;
  bool width_rescue = DetectorOptions{}.width_rescue;  // DetectorOptions::width_rescue
  int edge_candidates = DetectorOptions{}.edge_candidates;  // DetectorOptions::edge_candidates
  double inside_reach_px = StepFitOptions{}.inside_half_width_px;  // StepFitOptions::inside_half_width_px
  double pair_width_px = DetectorOptions{}.pair_width_px;  // DetectorOptions::pair_width_px
  AxisPoint axis_point = AxisPoint::kLs;
  Shading shading = Shading::kPhotoreal;
  int shots = 3;
  // The renderer's one pass with exact coverage, then edge_samples point-sampled passes within 6 px of the
  // legs' outlines (RenderOptions::edge_samples): the accuracy of 12 passes everywhere (method ml dX
  // 0.044 vs 0.041 mm) in 25 s of rendering instead of 39 s. samples_per_pixel > 1 needs edge_samples = 0.
  int samples_per_pixel = 1;
  int edge_samples = 12;
  bool reflections = false;  // RenderOptions::reflections: the environment as a path tracer sees it
  int threads = 2;
  int accuracy_poses = 10;
  double perturbation_m = 2e-3;
  double encoder_noise_m = 3e-6;
  double joint_clearance_m = 0.0;  // rendered joint clearance (DatasetOptions::joint_clearance_m); 0: none
  bool overlays = false;  // Figure 4-style overlays into out_dir/overlays
  std::string scene_file;  // for messages only: where `scene` came from (empty: built in)
  std::string Validate() const;
};

struct RunMethodResult {
  CalibrationMethod method = CalibrationMethod::kPaper;
  bool ok = false;
  std::string error;                        // why the method failed (ok false)
  CalibrationSummary calibration;
  AccuracySummary before, after;
  SolutionCheck check;                      // the model against the data, no truth needed (calib/solution_check.h)
};

struct RunExperimentResult {
  nlohmann::json report;           // what report.json holds
  IdentificationParameters ground_truth;
  std::vector<RunMethodResult> methods;  // in the order asked for; at least one ok
  const RunMethodResult& First() const;  // the first that succeeded: the report's
  DatasetSummary rendered;
  DetectSummary detected;
  // detect_s: the detection after the last frame rendered (the frames before it are detected while the rest
  // render, pipeline/background_detection.h).
  double render_s = 0.0, detect_s = 0.0, calibrate_s = 0.0, total_s = 0.0;
  std::string BriefReport() const;  // dX, dE before -> after per method, legs measured, timings
};

// The a priori model that RunExperiment detects with: the truth's parameters
// plus the seeded uniform perturbation of `options`.
Scene DrawAPriori(const Scene& scene, const RunExperimentOptions& options);

// Empty when the a priori model's forward kinematics (as the detector runs
// it, vision/prediction.h) converges at the readings of every planned pose of
// `truth`; else which pose fails and why.
std::string APrioriForwardKinematicsProblem(const Scene& truth, const Platform& a_priori);

// Runs the experiment on `scene` (its seed drives everything) into out_dir.
// Before rendering, it fails fast on what would doom it: RunError when the a
// priori model's forward kinematics fails at a planned pose, InputError when
// on some camera no observed leg stands out of the sensor noise (photoreal,
// render/contrast_check.h; a warning on stderr for each leg under 5x).
// InputError for bad options, RunError when a step cannot succeed.
// Messages name files under `out_dir_in_messages` (default out_dir): the
// final folder when out_dir is its staging folder.
RunExperimentResult RunExperiment(const Scene& scene, const RunExperimentOptions& options, const std::string& out_dir,
                                  const std::string& out_dir_in_messages = "");

}  // namespace sgcal
