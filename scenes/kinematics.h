// Inverse and forward kinematics of the 6-6 Stewart-Gough platform.
//
// Inverse (closed form): for a pose T_base_effector = (R, p),
//   l_j = p + R B_j - A_j,  L_j = |l_j|,  u_j = l_j / L_j,  q_j = L_j - q0_j.
//
// Kinematic Jacobian: with the pose perturbed as p <- p + dp and
// R <- exp([dw]x) R (dw in the base frame, about the effector origin),
//   dL_j = u_j . dp + ((R B_j) x u_j) . dw,
// so row j of J (6x6, leg rates from the twist [dp; dw]) is
//   [u_j^T, ((R B_j) x u_j)^T].
//
// Forward (numerical): Newton on L(T) = q + q0 with the multiplicative SO(3)
// update above, the step scaled down when it exceeds a trust length, and a
// backtracking line search on the residual. When Newton from the given start
// fails, optional continuation walks the leg lengths from the start's to the
// target's in sub-steps, each solved by Newton from the previous one. The
// result is either converged to the tolerance or a clear failure status;
// never a silently wrong pose.
#pragma once

#include <string>

#include "scenes/platform.h"

namespace sgcal {

struct LegState {
  PerLeg<double> length_m{};   // joint centre to joint centre
  PerLeg<double> encoder_m{};  // length_m - q0_m
  PerLeg<Vec3> u_in_base{};    // unit direction from A_j to B_j
};

LegState InverseKinematics(const Platform& platform, const Iso3& T_base_effector);

// Rows as in the header comment; twist is [dp (m); dw (rad)] in the base frame.
Mat6 KinematicJacobian(const Platform& platform, const Iso3& T_base_effector);

// Reciprocal condition number of J with the rotational columns scaled by the
// platform's effector_scale_m (so both halves are lengths); 0 when singular.
double JacobianRcond(const Platform& platform, const Iso3& T_base_effector);

// Why a pose is not acceptable; empty when it is.
struct PoseCheck {
  bool in_stroke = true;
  bool within_joint_limits = true;
  std::string reason;  // first violation, with leg, value and bound
  bool ok() const { return in_stroke && within_joint_limits; }
};

// Checks encoder readings against [q_min + margin, q_max - margin] and the
// joint angles against the platform's limits (if it has any).
PoseCheck CheckPose(const Platform& platform, const Iso3& T_base_effector, double margin_m = 0.0);

// Base- and effector-side joint angles (rad) of each leg: angle between u_j and
// the base z axis, and between u_j and the effector z axis.
void JointAngles(const Platform& platform, const Iso3& T_base_effector,
                 PerLeg<double>* base_angle_rad, PerLeg<double>* effector_angle_rad);

struct ForwardKinematicsOptions {
  double tolerance_m = 1e-12;     // converged when the last step moved p by less,
  double tolerance_rad = 1e-12;   //   and R by less, and |L - target| < tolerance_m
  int max_iterations = 30;        // Newton iterations per solve (per sub-step)
  double max_step_m = 0.05;       // trust length for one step's translation
  double max_step_rad = 0.5;      // trust angle for one step's rotation
  double min_rcond = 1e-10;       // below this the Jacobian counts as singular
  bool check_stroke = true;       // refuse targets outside [q_min, q_max]
  bool check_joint_limits = true; // refuse solutions outside the joint limits
  int continuation_steps = 8;     // sub-steps when Newton from the start fails (0: off)

  // Empty when usable, else what is wrong ("max_iterations: expected >= 1, got 0").
  std::string Validate() const;
};

enum class ForwardKinematicsStatus {
  kConverged,
  kNoConvergence,       // iteration cap reached or the line search stalled
  kSingularJacobian,    // rcond below min_rcond on the way
  kOutsideStroke,       // a target encoder reading outside [q_min, q_max]
  kOutsideJointLimits,  // converged, but to a pose the joints cannot reach
  kInvalidInput,        // non-finite readings or start pose
};

const char* ToString(ForwardKinematicsStatus status);

struct ForwardKinematicsSummary {
  ForwardKinematicsStatus status = ForwardKinematicsStatus::kNoConvergence;
  int iterations = 0;            // Newton iterations, all sub-steps together
  int continuation_steps = 0;    // 0 when plain Newton sufficed
  double max_length_error_m = 0; // max_j |L_j(T) - (q_j + q0_j)| at the end
  double last_step_m = 0;
  double last_step_rad = 0;
  double rcond = 0;              // of the Jacobian at the last iterate
  std::string message;           // what went wrong, with values; empty when converged

  bool ok() const { return status == ForwardKinematicsStatus::kConverged; }
  std::string BriefReport() const;
  std::string FullReport() const;
};

// Solves for T_base_effector given encoder readings, starting from T_start.
// On success *T_base_effector holds the pose; otherwise it is left unchanged.
ForwardKinematicsSummary ForwardKinematics(const Platform& platform,
                                           const PerLeg<double>& encoder_m, const Iso3& T_start,
                                           const ForwardKinematicsOptions& options,
                                           Iso3* T_base_effector);

}  // namespace sgcal
