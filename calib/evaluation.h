// How good a set of kinematic parameters is (paper section 4.3.1).
//
// Calibration gain per parameter (eq. 12):
//   CG_i = 1 - |xi_id,i - xi_gt,i| / |xi_ini,i - xi_gt,i|
// (1 is perfect, 0 no better than the a priori value, < 0 worse).
//
// End-effector errors over a set of encoder readings (eq. 13-14): forward
// kinematics with the true and with the model parameters, both platforms in
// their identification frames (A1 and B1 at the origins), gives poses
// T_gt and T_id; then
//   dX = |A1B1(gt) - A1B1(id)| = |t_gt - t_id|,
//   dE = |(dpsi, dtheta, dphi)|, the roll-pitch-yaw angles of R_gt^T R_id.
#pragma once

#include <cstdint>
#include <vector>

#include "scenes/identification.h"
#include "scenes/kinematics.h"

namespace sgcal {

double CalibrationGain(double identified, double initial, double ground_truth);

struct AccuracySummary {
  int poses = 0;                         // readings where both FK solves converged
  int failed = 0;                        // readings where one of them did not
  double mean_position_error_m = 0.0;    // eq. 13, mean over poses
  double max_position_error_m = 0.0;
  double mean_orientation_error_rad = 0.0;  // eq. 14, mean over poses
  double max_orientation_error_rad = 0.0;
};

// Both parameter sets are turned into platforms in identification frames,
// with stroke and shapes from `like`.
AccuracySummary EvaluateAccuracy(const IdentificationParameters& ground_truth,
                                 const IdentificationParameters& model, const Platform& like,
                                 const std::vector<PerLeg<double>>& encoder_readings_m);

}  // namespace sgcal

namespace sgcal {

// Encoder readings of `count` random poses of `platform`'s workspace (the
// random_workspace box around home, seeded), for eq. 13-14.
std::vector<PerLeg<double>> RandomAccuracyReadings(const Platform& platform, std::uint64_t seed, int count);

}  // namespace sgcal
