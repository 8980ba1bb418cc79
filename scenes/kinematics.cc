#include "scenes/kinematics.h"

#include <algorithm>
#include <cmath>

#include <Eigen/LU>
#include <fmt/format.h>

#include "scenes/errors.h"

namespace sgcal {
namespace {

// Leg lengths only (the hot path of forward kinematics).
Vec6 LegLengths(const Platform& platform, const Iso3& T) {
  Vec6 L;
  for (int j = 0; j < 6; ++j) L[j] = (T * platform.B_in_effector(j) - platform.A_in_base(j)).norm();
  return L;
}

// p <- p + dp, R <- exp([dw]x) R.
Iso3 ApplyTwist(const Iso3& T, const Vec6& twist) {
  Iso3 out = T;
  out.translation() += twist.head<3>();
  out.linear() = ExpSO3(twist.tail<3>()) * T.linear();
  return out;
}

// Jacobian with rotational columns scaled by 1/scale (rows: u^T, ((R B) x u)^T / scale),
// and the leg lengths, in one pass.
void ScaledJacobianAndLengths(const Platform& platform, const Iso3& T, double scale, Mat6* J,
                              Vec6* L) {
  const Mat3& R = T.linear();
  for (int j = 0; j < 6; ++j) {
    const Vec3 RB = R * platform.B_in_effector(j);
    const Vec3 l = T.translation() + RB - platform.A_in_base(j);
    const double len = l.norm();
    const Vec3 u = l / len;
    (*L)[j] = len;
    J->block<1, 3>(j, 0) = u.transpose();
    J->block<1, 3>(j, 3) = RB.cross(u).transpose() / scale;
  }
}

struct NewtonResult {
  ForwardKinematicsStatus status;
  std::string message;
};

NewtonResult SolveNewton(const Platform& platform, const Vec6& L_target, const ForwardKinematicsOptions& o,
                         Iso3* T, ForwardKinematicsSummary* s) {
  const double scale = platform.effector_scale_m();
  Mat6 J;
  Vec6 L;
  for (int it = 0; it < o.max_iterations; ++it) {
    ScaledJacobianAndLengths(platform, *T, scale, &J, &L);
    const Vec6 r = L - L_target;
    s->max_length_error_m = r.cwiseAbs().maxCoeff();
    Eigen::PartialPivLU<Mat6> lu(J);
    s->rcond = lu.rcond();
    if (!(s->rcond >= o.min_rcond)) {
      return {ForwardKinematicsStatus::kSingularJacobian,
              fmt::format("Jacobian singular at iteration {} (rcond {:.3g} < min_rcond {:.3g})", it,
                          s->rcond, o.min_rcond)};
    }
    Vec6 step = -lu.solve(r);
    step.tail<3>() /= scale;
    // Trust region on each half of the twist.
    const double dp = step.head<3>().norm(), dw = step.tail<3>().norm();
    const double shrink = std::min({1.0, o.max_step_m / std::max(dp, 1e-300),
                                    o.max_step_rad / std::max(dw, 1e-300)});
    step *= shrink;
    // Backtracking: accept the first step that does not increase the residual.
    const double r_norm = r.norm();
    double alpha = 1.0;
    Iso3 T_new = ApplyTwist(*T, step);
    Vec6 residual_new = LegLengths(platform, T_new) - L_target;
    int halvings = 0;
    while (residual_new.norm() > r_norm && residual_new.norm() > 1e-3 * o.tolerance_m && halvings < 30) {
      alpha *= 0.5;
      ++halvings;
      T_new = ApplyTwist(*T, alpha * step);
      residual_new = LegLengths(platform, T_new) - L_target;
    }
    ++s->iterations;
    if (halvings == 30) {
      return {ForwardKinematicsStatus::kNoConvergence,
              fmt::format("line search stalled at iteration {} (residual {:.3g} m)", it, r_norm)};
    }
    *T = T_new;
    s->last_step_m = alpha * step.head<3>().norm();
    s->last_step_rad = alpha * step.tail<3>().norm();
    const double max_err = residual_new.cwiseAbs().maxCoeff();  // of the accepted pose
    s->max_length_error_m = max_err;
    if (s->last_step_m < o.tolerance_m && s->last_step_rad < o.tolerance_rad &&
        max_err < o.tolerance_m) {
      return {ForwardKinematicsStatus::kConverged, ""};
    }
  }
  return {ForwardKinematicsStatus::kNoConvergence,
          fmt::format("no convergence in {} iterations (last step {:.3g} m, {:.3g} rad; leg length "
                      "error {:.3g} m)",
                      o.max_iterations, s->last_step_m, s->last_step_rad, s->max_length_error_m)};
}

}  // namespace

LegState InverseKinematics(const Platform& platform, const Iso3& T_base_effector) {
  LegState state;
  for (int j = 0; j < 6; ++j) {
    const Vec3 l = T_base_effector * platform.B_in_effector(j) - platform.A_in_base(j);
    const double len = l.norm();
    const auto k = static_cast<size_t>(j);
    state.length_m[k] = len;
    state.encoder_m[k] = len - platform.q0_m(j);
    state.u_in_base[k] = l / len;
  }
  return state;
}

Mat6 KinematicJacobian(const Platform& platform, const Iso3& T_base_effector) {
  Mat6 J;
  Vec6 L;
  ScaledJacobianAndLengths(platform, T_base_effector, 1.0, &J, &L);
  return J;
}

double JacobianRcond(const Platform& platform, const Iso3& T_base_effector) {
  Mat6 J;
  Vec6 L;
  ScaledJacobianAndLengths(platform, T_base_effector, platform.effector_scale_m(), &J, &L);
  if (!J.allFinite()) return 0.0;
  return Eigen::PartialPivLU<Mat6>(J).rcond();
}

void JointAngles(const Platform& platform, const Iso3& T, PerLeg<double>* base_angle_rad,
                 PerLeg<double>* effector_angle_rad) {
  const LegState legs = InverseKinematics(platform, T);
  const Vec3 z_effector = T.linear().col(2);
  for (size_t j = 0; j < 6; ++j) {
    const Vec3& u = legs.u_in_base[j];
    (*base_angle_rad)[j] = std::acos(std::clamp(u.z(), -1.0, 1.0));
    (*effector_angle_rad)[j] = std::acos(std::clamp(u.dot(z_effector), -1.0, 1.0));
  }
}

PoseCheck CheckPose(const Platform& platform, const Iso3& T, double margin_m) {
  PoseCheck check;
  if (!AllFinite(T)) {
    check.in_stroke = false;
    check.reason = "pose has non-finite entries";
    return check;
  }
  const LegState legs = InverseKinematics(platform, T);
  const double lo = platform.q_min_m() + margin_m, hi = platform.q_max_m() - margin_m;
  for (size_t j = 0; j < 6; ++j) {
    const double q = legs.encoder_m[j];
    if (!(q >= lo && q <= hi)) {
      check.in_stroke = false;
      check.reason = fmt::format("leg {}: encoder reading {:.6f} m outside the stroke [{:.6f}, {:.6f}] m", j + 1,
                                 q, lo, hi);
      return check;
    }
  }
  if (const auto& lim = platform.joint_limits()) {
    PerLeg<double> base{}, eff{};
    JointAngles(platform, T, &base, &eff);
    for (size_t j = 0; j < 6; ++j) {
      if (base[j] > lim->base_max_rad || eff[j] > lim->effector_max_rad) {
        check.within_joint_limits = false;
        check.reason = fmt::format(
            "leg {}: joint angles {:.4f} rad (base), {:.4f} rad (effector) beyond the limits "
            "{:.4f}, {:.4f} rad",
            j + 1, base[j], eff[j], lim->base_max_rad, lim->effector_max_rad);
        return check;
      }
    }
  }
  return check;
}

std::string ForwardKinematicsOptions::Validate() const {
  auto positive = [](double v) { return std::isfinite(v) && v > 0.0; };
  if (!positive(tolerance_m)) return fmt::format("tolerance_m: expected > 0, got {}", tolerance_m);
  if (!positive(tolerance_rad)) return fmt::format("tolerance_rad: expected > 0, got {}", tolerance_rad);
  if (max_iterations < 1) return fmt::format("max_iterations: expected >= 1, got {}", max_iterations);
  if (!positive(max_step_m)) return fmt::format("max_step_m: expected > 0, got {}", max_step_m);
  if (!positive(max_step_rad)) return fmt::format("max_step_rad: expected > 0, got {}", max_step_rad);
  if (!(min_rcond >= 0.0 && min_rcond < 1.0)) return fmt::format("min_rcond: expected in [0, 1), got {}", min_rcond);
  if (continuation_steps < 0) return fmt::format("continuation_steps: expected >= 0, got {}", continuation_steps);
  return "";
}

const char* ToString(ForwardKinematicsStatus status) {
  switch (status) {
    case ForwardKinematicsStatus::kConverged: return "converged";
    case ForwardKinematicsStatus::kNoConvergence: return "no_convergence";
    case ForwardKinematicsStatus::kSingularJacobian: return "singular_jacobian";
    case ForwardKinematicsStatus::kOutsideStroke: return "outside_stroke";
    case ForwardKinematicsStatus::kOutsideJointLimits: return "outside_joint_limits";
    case ForwardKinematicsStatus::kInvalidInput: return "invalid_input";
  }
  return "unknown";
}

std::string ForwardKinematicsSummary::BriefReport() const {
  return fmt::format("forward kinematics: {} after {} iterations{}, leg length error {:.3g} m{}{}",
                     ToString(status), iterations,
                     continuation_steps ? fmt::format(" ({} continuation steps)", continuation_steps) : "",
                     max_length_error_m, message.empty() ? "" : ": ", message);
}

std::string ForwardKinematicsSummary::FullReport() const {
  return fmt::format(
      "Forward kinematics summary\n"
      "  status                 {}\n"
      "  iterations             {}\n"
      "  continuation steps     {}\n"
      "  max leg length error   {:.3e} m\n"
      "  last step              {:.3e} m, {:.3e} rad\n"
      "  Jacobian rcond         {:.3e}\n"
      "  message                {}\n",
      ToString(status), iterations, continuation_steps, max_length_error_m, last_step_m,
      last_step_rad, rcond, message.empty() ? "-" : message);
}

ForwardKinematicsSummary ForwardKinematics(const Platform& platform, const PerLeg<double>& encoder_m,
                                           const Iso3& T_start, const ForwardKinematicsOptions& options,
                                           Iso3* T_base_effector) {
  SGCAL_CHECK(T_base_effector != nullptr, "output pose pointer is null");
  const std::string invalid_options = options.Validate();
  SGCAL_CHECK(invalid_options.empty(), "ForwardKinematicsOptions::" + invalid_options);
  ForwardKinematicsSummary s;
  Vec6 L_target;
  for (int j = 0; j < 6; ++j) {
    const double q = encoder_m[static_cast<size_t>(j)];
    if (!std::isfinite(q)) {
      s.status = ForwardKinematicsStatus::kInvalidInput;
      s.message = fmt::format("leg {}: encoder reading is not finite ({})", j + 1, q);
      return s;
    }
    if (options.check_stroke && (q < platform.q_min_m() || q > platform.q_max_m())) {
      s.status = ForwardKinematicsStatus::kOutsideStroke;
      s.message = fmt::format("leg {}: encoder reading {:.6f} m outside the stroke [{:.6f}, {:.6f}] m",
                              j + 1, q, platform.q_min_m(), platform.q_max_m());
      return s;
    }
    L_target[j] = q + platform.q0_m(j);
  }
  if (!AllFinite(T_start)) {
    s.status = ForwardKinematicsStatus::kInvalidInput;
    s.message = "start pose has non-finite entries";
    return s;
  }

  Iso3 T = T_start;
  NewtonResult result = SolveNewton(platform, L_target, options, &T, &s);
  if (!(result.status == ForwardKinematicsStatus::kConverged) && options.continuation_steps > 0) {
    // Walk the leg lengths from the start pose's to the target in sub-steps.
    const Vec6 L_start = LegLengths(platform, T_start);
    T = T_start;
    const int n = options.continuation_steps;
    s.continuation_steps = n;
    for (int k = 1; k <= n; ++k) {
      const Vec6 L_k = L_start + (static_cast<double>(k) / n) * (L_target - L_start);
      result = SolveNewton(platform, L_k, options, &T, &s);
      if (result.status != ForwardKinematicsStatus::kConverged) {
        result.message = fmt::format("continuation step {}/{}: {}", k, n, result.message);
        break;
      }
    }
  }
  s.status = result.status;
  s.message = result.message;
  if (s.ok() && options.check_joint_limits) {
    const PoseCheck check = CheckPose(platform, T);
    if (!check.within_joint_limits) {
      s.status = ForwardKinematicsStatus::kOutsideJointLimits;
      s.message = check.reason;
    }
  }
  if (s.ok()) *T_base_effector = T;
  return s;
}

}  // namespace sgcal
