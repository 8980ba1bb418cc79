#include "calib/evaluation.h"

#include <algorithm>
#include <cmath>
#include <limits>

namespace sgcal {

double CalibrationGain(double identified, double initial, double ground_truth) {
  const double before = std::abs(initial - ground_truth);
  const double after = std::abs(identified - ground_truth);
  if (before == 0.0) return after == 0.0 ? 1.0 : -std::numeric_limits<double>::infinity();
  return 1.0 - after / before;
}

AccuracySummary EvaluateAccuracy(const IdentificationParameters& ground_truth, const IdentificationParameters& model,
                                 const Platform& like, const std::vector<PerLeg<double>>& readings) {
  const IdentificationFrames identity;
  const Platform gt = PlatformFromParameters(ground_truth, like, identity);
  const Platform id = PlatformFromParameters(model, like, identity);
  ForwardKinematicsOptions fk;
  fk.check_stroke = false;        // both models must see the same readings
  fk.check_joint_limits = false;
  AccuracySummary s;
  for (const PerLeg<double>& q : readings) {
    Iso3 T_gt, T_id;
    if (!ForwardKinematics(gt, q, gt.T_base_effector_home(), fk, &T_gt).ok() ||
        !ForwardKinematics(id, q, id.T_base_effector_home(), fk, &T_id).ok()) {
      ++s.failed;
      continue;
    }
    const double dx = (T_gt.translation() - T_id.translation()).norm();
    const double de = RpyFromRotation(T_gt.linear().transpose() * T_id.linear()).norm();
    ++s.poses;
    s.mean_position_error_m += dx;
    s.mean_orientation_error_rad += de;
    s.max_position_error_m = std::max(s.max_position_error_m, dx);
    s.max_orientation_error_rad = std::max(s.max_orientation_error_rad, de);
  }
  if (s.poses > 0) {
    s.mean_position_error_m /= s.poses;
    s.mean_orientation_error_rad /= s.poses;
  }
  return s;
}

}  // namespace sgcal
