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
#include "calib/observations.h"
#include "calib/plate_from_distances.h"
#include "scenes/identification.h"
#include "scenes/scene.h"

namespace sgcal {

struct CalibrationOptions {
  std::string method = "paper";           // "paper" (sections 3.2-3.3) or "ml" (calib/bundle_adjustment.h)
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
  std::string method = "paper";
  AxisPoint axis_point = AxisPoint::kLs;
  std::vector<PlacementReport> placements;
  StepSummary base;       // eq. 9
  StepSummary offsets;    // eq. 11
  StepSummary effector;   // eq. 9 for the effector
  IdentificationParameters initial;     // a priori
  IdentificationParameters identified;
  std::optional<BundleAdjustmentSummary> ml;  // method "ml"
  double seconds = 0.0;
  std::string BriefReport() const;
  std::string FullReport() const;
};

// InputError when the data cannot satisfy the identifiability conditions
// (naming what is missing), RunError when a solve fails.
CalibrationSummary CalibratePaper(const std::vector<PlacementMeasurements>& measurements, const Platform& a_priori,
                                  const CalibrationOptions& options);

// Dispatches on options.method.
CalibrationSummary Calibrate(const std::vector<PlacementMeasurements>& measurements, const Platform& a_priori,
                             const CalibrationOptions& options);

// Observations against a scene: placements must exist and carry that
// placement's camera name. InputError naming the frame otherwise.
void CheckObservationsAgainstScene(const ObservationSet& set, const Scene& scene, const std::string& file);

// The result file of conventions.md ("sgcal-calibration").
nlohmann::json CalibrationResultJson(const CalibrationSummary& summary);

}  // namespace sgcal
