// Encoder offsets q0_j from the invariance of effector-joint distances
// (paper section 3.3, eq. 10-11).
//
// With the base joint centres A_j known in each camera frame (eq. 6), the
// effector joint of leg j at pose k lies at
//   B_jk = A_j + (q_jk + q0_j) u_jk                                    (eq. 10)
// in that camera frame. The effector is rigid, so |B_jk - B_gk| must not
// change from one pose to the next:
//   C2 = sum_alpha sum_k sum_{(j,g) in Q_alpha, g>j}
//          ( |B_j,k+1 - B_g,k+1| - |B_jk - B_gk| )^2                   (eq. 11)
// minimised over the six q0_j with Ceres from the a priori offsets ("k+1"
// is the next pose at which both legs were measured). The mean distances
// |B_j - B_g| then place the effector joints as eq. 7-9 place the base's.
#pragma once

#include <optional>
#include <vector>

#include "calib/measurements.h"
#include "calib/plate_from_distances.h"

namespace sgcal {

// One placement's data for eq. 10-11.
struct OffsetPlacementData {
  int placement = 0;
  PerLeg<std::optional<Vec3>> A_camera{};  // base joint centres from eq. 6 (legs of Q_alpha)
  std::vector<PoseMeasurement> poses;      // sorted by pose index
};

// Templated residual of eq. 11 for one pair of legs and two poses.
struct DistanceChangeResidual {
  struct Leg {
    Vec3 A, u0, u1;     // A_j, u at pose k and at pose k+1
    double q0 = 0.0, q1 = 0.0;  // encoder readings at pose k and k+1
  };
  DistanceChangeResidual(int j, int g, const Leg& lj, const Leg& lg) : j_(j), g_(g), lj_(lj), lg_(lg) {}
  template <typename T>
  bool operator()(const T* q0, T* residual) const {
    const T oj = q0[j_ - 1], og = q0[g_ - 1];
    T d0 = T(0.0), d1 = T(0.0);
    for (int i = 0; i < 3; ++i) {
      const T bj0 = lj_.A[i] + (lj_.q0 + oj) * lj_.u0[i], bg0 = lg_.A[i] + (lg_.q0 + og) * lg_.u0[i];
      const T bj1 = lj_.A[i] + (lj_.q1 + oj) * lj_.u1[i], bg1 = lg_.A[i] + (lg_.q1 + og) * lg_.u1[i];
      d0 += (bj0 - bg0) * (bj0 - bg0);
      d1 += (bj1 - bg1) * (bj1 - bg1);
    }
    residual[0] = sqrt(d1) - sqrt(d0);
    return true;
  }
  static ceres::CostFunction* Create(int j, int g, const Leg& lj, const Leg& lg);

 private:
  int j_, g_;
  Leg lj_, lg_;
};

struct OffsetsResult {
  PerLeg<double> q0_m{};
  // Mean |B_j - B_g| per placement and pair, for the effector step.
  std::vector<PairDistance> effector_distances;
  // B_jk per placement and pose (eq. 10), for the handedness of the effector plate.
  std::vector<JointView> effector_views;
  StepSummary summary;
};

// Throws InputError when a leg's offset is not constrained (never in a
// measured pair at two poses), RunError when the solve does not converge.
OffsetsResult SolveEncoderOffsets(const std::vector<OffsetPlacementData>& placements, const PerLeg<double>& q0_initial,
                                  const SolverOptions& options);

}  // namespace sgcal
