#include "calib/evaluation.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <optional>

#include "scenes/errors.h"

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
  // Only the kinematics matter here: drop what a far-off model could violate
  // (observed section, joint limits) so that any model can be evaluated.
  PlatformSpec spec = like.spec();
  spec.leg.section_start_m = 0.0;
  spec.leg.section_end_m = 1e-3;
  spec.joint_limits.reset();
  AccuracySummary s;
  std::optional<Platform> gt, id;
  try {
    const Platform relaxed = Platform::Create(spec);
    gt.emplace(PlatformFromParameters(ground_truth, relaxed, identity));
    id.emplace(PlatformFromParameters(model, relaxed, identity));
  } catch (const InputError&) {
    s.failed = static_cast<int>(readings.size());  // a model without a valid home pose
    return s;
  }
  ForwardKinematicsOptions fk;
  fk.check_stroke = false;        // both models must see the same readings
  fk.check_joint_limits = false;
  for (const PerLeg<double>& q : readings) {
    Iso3 T_gt, T_id;
    if (!ForwardKinematics(*gt, q, gt->T_base_effector_home(), fk, &T_gt).ok() ||
        !ForwardKinematics(*id, q, id->T_base_effector_home(), fk, &T_id).ok()) {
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

#include "scenes/pose_plan.h"

namespace sgcal {

std::vector<PerLeg<double>> RandomAccuracyReadings(const Platform& platform, std::uint64_t seed, int count) {
  PosePlan plan;
  plan.kind = PosePlan::Kind::kRandomWorkspace;
  std::vector<PerLeg<double>> out;
  for (std::uint64_t i = 0; static_cast<int>(out.size()) < count && i < 100000; ++i)
    if (const auto T = SampleWorkspacePose(platform, plan, seed, i)) out.push_back(InverseKinematics(platform, *T).encoder_m);
  return out;
}

}  // namespace sgcal
