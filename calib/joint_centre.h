// A joint centre from the axes of its leg over T poses (paper eq. 6).
//
// The centre A lies on every measured axis (M_k, u_k):
//   (A - M_k) x u_k = 0   <=>   [u_k]x A = u_k x M_k,   k = 1..T
// 3T equations, rank 2 each; the least-squares solution comes from the SVD
// of the stacked 3T x 3 matrix. Its residual for pose k is the distance from
// A to axis k, d_k = |u_k x (A - M_k)|.
//
// Joint-clearance check (section 3.2.1): the axis noise predicts the spread
// of d_k. With the measured covariances of u_k and M_k, the axis crosses the
// plane through A normal to u_k with the 2-D covariance
//   S_k = P_k (C_M + t_k^2 C_u) P_k,   P_k = I - u_k u_k^T,  t_k = u_k.(A - M_k),
// so E[d_k^2] = trace S_k. The ratio
//   r = sqrt( sum d_k^2 / sum trace S_k * 2T / (2T - 3) )
// is ~1 for a joint without clearance; a joint that moves by more than the
// noise between poses makes it grow. Without covariances r is not computed.
#pragma once

#include <string>
#include <vector>

#include <Eigen/Core>

#include "calib/measurements.h"

namespace sgcal {

struct JointCentreOptions {
  // An axis whose distance to the fitted centre exceeds this many times the
  // larger of its predicted sigma and the robust spread of all of them is an
  // outlier: reported, and left out of a refit. 0 keeps everything.
  double outlier_threshold = 5.0;
  // Clearance verdict thresholds on the ratio r.
  double clearance_warn_ratio = 2.0;
  double clearance_fail_ratio = 4.0;
  // TestJointClearance's false-alarm rate: a joint is reported with clearance when its statistic is beyond
  // the (1 - alpha) quantile of chi^2 under the noise model.
  double clearance_alpha = 0.05;
  std::string Validate() const;
};

// Eq. 6's joint-clearance check: the ratio r of the distance RMS to what the
// axis noise predicts, against the options' thresholds.
enum class ClearanceVerdict { kNoClearance, kPossibleClearance, kClearance, kNoiseUnknown };
const char* ToString(ClearanceVerdict v);  // "no clearance", "possible clearance", "clearance", "noise unknown"

struct JointCentreFit {
  int leg = 0;                      // 1..6
  Vec3 centre = Vec3::Zero();       // in the camera frame of the placement
  int poses_used = 0;
  std::vector<int> outlier_poses;   // pose indices left out
  std::vector<double> distance_m;   // d_k for the poses used, in their order
  double rms_m = 0.0;               // sqrt(mean d_k^2)
  double expected_rms_m = 0.0;      // sqrt(mean trace S_k); 0 when no covariance
  double noise_ratio = 0.0;         // r above; 0 when no covariance
  double condition = 0.0;           // sigma_max / sigma_min of the stacked matrix
  ClearanceVerdict verdict = ClearanceVerdict::kNoiseUnknown;
  // sum_k d_k^2 / (trace S_k / 2): chi^2 on 2T - 3 degrees of freedom without clearance (each d_k is a
  // 2-D normal of covariance S_k, taken isotropic; 3 for the fitted centre); 0 and 0 without covariances.
  double chi2 = 0.0;
  int dof = 0;
};

// The joint-clearance test of one base joint A_j over every placement that fits it (eq. 6): the sum of
// the fits' chi2 against chi^2 on the sum of their dof. A joint that moves from pose to pose by more
// than the axis noise can hide makes it large; p_value < alpha reports clearance (a false alarm with
// probability alpha when there is none and the noise model holds).
struct JointClearanceTest {
  int leg = 0;          // 1..6
  int placements = 0;   // fits combined
  double chi2 = 0.0;
  int dof = 0;
  double p_value = 1.0;
  bool clearance = false;
};

// One test per leg with at least one fit that has covariances; nothing for the others.
std::vector<JointClearanceTest> TestJointClearance(const std::vector<JointCentreFit>& fits, double alpha);

// `axes[k]` with `pose_indices[k]` (for reporting). Needs at least 2 poses
// with non-parallel axes; throws RunError when the system is singular.
JointCentreFit FitJointCentre(int leg, const std::vector<AxisMeasurement>& axes, const std::vector<int>& pose_indices,
                              const JointCentreOptions& options = {});

}  // namespace sgcal
