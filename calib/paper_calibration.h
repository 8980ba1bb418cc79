// The paper's identification (sections 3.2-3.3), end to end:
//   1. per placement alpha and observed leg j: A_j in camera frame alpha (eq. 6),
//      with the joint-clearance check;
//   2. the base joints in the base identification frame from the distances
//      |A_j - A_g| of every placement (eq. 7-9);
//   3. the encoder offsets q0_j (eq. 10-11), then the effector joints in the
//      effector identification frame from the mean distances |B_j - B_g|
//      (eq. 6-9 again).
// Input: observations grouped per pose (shots averaged) and the a priori
// platform, which gives the starting values and the side of each plate's
// mirror ambiguity. Output: the 30 parameters of Table 2.
#pragma once

#include <optional>

#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "calib/bundle_adjustment.h"
#include "calib/encoder_offsets.h"
#include "calib/joint_centre.h"
#include "calib/measurements.h"
#include "calib/plate_from_distances.h"
#include "scenes/identification.h"
#include "scenes/scene.h"

namespace sgcal {

// The identification methods: the paper's two steps through the leg axes
// (sections 3.2-3.3), or maximum likelihood on the outline planes
// (calib/bundle_adjustment.h).
enum class CalibrationMethod { kPaper, kMaximumLikelihood };
const char* ToString(CalibrationMethod m);                             // "paper", "ml"
std::optional<CalibrationMethod> ParseCalibrationMethod(const std::string& name);  // nothing for another word

struct CalibrationOptions {
  CalibrationMethod method = CalibrationMethod::kPaper;
  BundleAdjustmentOptions ml;
  AxisPoint axis_point = AxisPoint::kLs;  // which point of eq. 5 feeds eq. 6 (Table 1: LS is the better one)
  int min_poses_per_leg = 3;              // a leg seen at fewer poses of a placement is left out of Q_alpha
  JointCentreOptions joint_centre;
  SolverOptions solver;
  std::string Validate() const;  // empty when usable
};

struct PlacementReport {
  int placement = 0;
  std::string camera;
  int poses = 0;
  std::vector<int> legs;                  // Q_alpha
  std::vector<int> legs_left_out;         // seen too rarely
  std::vector<JointCentreFit> joints;     // eq. 6 per leg of Q_alpha
};

struct CalibrationSummary {
  CalibrationMethod method = CalibrationMethod::kPaper;
  AxisPoint axis_point = AxisPoint::kLs;
  std::vector<PlacementReport> placements;
  StepSummary base;       // eq. 9
  StepSummary offsets;    // eq. 11
  StepSummary effector;   // eq. 9 for the effector
  IdentificationParameters initial;     // a priori
  IdentificationParameters identified;
  std::optional<BundleAdjustmentSummary> ml;  // method "ml"
  // The joint-clearance test of every base joint (calib/joint_centre.h), from eq. 6's fits: for method ml
  // too, whose `placements` then hold those fits alone.
  std::vector<JointClearanceTest> clearance;
  double seconds = 0.0;
  std::string BriefReport() const;
  std::string FullReport() const;
  std::string ClearanceReport() const;  // one line, empty without a test
};

// InputError when the data cannot satisfy the identifiability conditions
// (naming what is missing), RunError when a solve fails.
CalibrationSummary CalibratePaper(const std::vector<PlacementMeasurements>& measurements, const Platform& a_priori,
                                  const CalibrationOptions& options);

// Dispatches on options.method.
CalibrationSummary Calibrate(const std::vector<PlacementMeasurements>& measurements, const Platform& a_priori,
                             const CalibrationOptions& options);
// The same, with `source_name` (the observations file) named in the
// identifiability refusals.
CalibrationSummary Calibrate(const std::vector<PlacementMeasurements>& measurements, const Platform& a_priori,
                             const CalibrationOptions& options, const std::string& source_name);

// The result file of conventions.md ("sgcal-calibration").
nlohmann::json CalibrationResultJson(const CalibrationSummary& summary);

}  // namespace sgcal
