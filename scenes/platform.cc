#include "scenes/platform.h"

#include <algorithm>
#include <cmath>

#include <fmt/format.h>

#include "scenes/errors.h"
#include "scenes/kinematics.h"

namespace sgcal {
namespace {

std::string Str(const Vec3& v) { return fmt::format("[{:.6g}, {:.6g}, {:.6g}]", v.x(), v.y(), v.z()); }

// Area-like measure of how far from collinear three points are (m), relative to their spread.
bool Collinear(const Vec3& p1, const Vec3& p3, const Vec3& p5) {
  const Vec3 a = p3 - p1, b = p5 - p1;
  const double scale = std::max(a.norm(), b.norm());
  return !(scale > 0.0) || a.cross(b).norm() < 1e-6 * scale * scale;
}

}  // namespace

std::string ValidationError::Message() const {
  return fmt::format("field '{}': expected {}, got {}", field, expected, got);
}

std::string PlatformSpec::Validate() const {
  const std::optional<ValidationError> e = FirstProblem();
  return e ? e->Message() : "";
}

std::optional<ValidationError> PlatformSpec::FirstProblem() const {
  for (size_t j = 0; j < 6; ++j) {
    if (!A_in_base[j].allFinite())
      return ValidationError{fmt::format("base_joints_m[{}]", j), "three finite numbers", Str(A_in_base[j])};
    if (!B_in_effector[j].allFinite())
      return ValidationError{fmt::format("effector_joints_m[{}]", j), "three finite numbers",
                             Str(B_in_effector[j])};
    if (!std::isfinite(q0_m[j]))
      return ValidationError{fmt::format("encoder_offsets_m[{}]", j), "a finite number", fmt::format("{}", q0_m[j])};
  }
  for (size_t j = 0; j < 6; ++j) {
    for (size_t g = j + 1; g < 6; ++g) {
      if ((A_in_base[j] - A_in_base[g]).norm() < 1e-6)
        return ValidationError{fmt::format("base_joints_m[{}]", g),
                               fmt::format("a joint distinct from joint {}", j + 1), Str(A_in_base[g])};
      if ((B_in_effector[j] - B_in_effector[g]).norm() < 1e-6)
        return ValidationError{fmt::format("effector_joints_m[{}]", g),
                               fmt::format("a joint distinct from joint {}", j + 1), Str(B_in_effector[g])};
    }
  }
  if (Collinear(A_in_base[0], A_in_base[2], A_in_base[4]))
    return ValidationError{"base_joints_m", "joints 1, 3, 5 not collinear (they define the identification frame)",
                           "collinear joints"};
  if (Collinear(B_in_effector[0], B_in_effector[2], B_in_effector[4]))
    return ValidationError{"effector_joints_m",
                           "joints 1, 3, 5 not collinear (they define the identification frame)",
                           "collinear joints"};
  if (!(std::isfinite(q_min_m) && std::isfinite(q_max_m) && q_min_m < q_max_m))
    return ValidationError{"stroke_m", "[q_min, q_max] with q_min < q_max",
                           fmt::format("[{}, {}]", q_min_m, q_max_m)};
  auto positive = [](double v) { return std::isfinite(v) && v > 0.0; };
  if (!positive(leg.radius_m))
    return ValidationError{"leg.radius_m", "a positive radius", fmt::format("{}", leg.radius_m)};
  if (!positive(leg.rod_radius_m))
    return ValidationError{"leg.rod_radius_m", "a positive radius", fmt::format("{}", leg.rod_radius_m)};
  if (!positive(leg.joint_radius_m))
    return ValidationError{"leg.joint_radius_m", "a positive radius", fmt::format("{}", leg.joint_radius_m)};
  if (!(std::isfinite(leg.section_start_m) && std::isfinite(leg.section_end_m) && leg.section_start_m >= 0.0 &&
        leg.section_start_m < leg.section_end_m))
    return ValidationError{"leg.observed_section_m", "[start, end] with 0 <= start < end",
                           fmt::format("[{}, {}]", leg.section_start_m, leg.section_end_m)};
  const double shortest_leg = q_min_m + *std::min_element(q0_m.begin(), q0_m.end());
  if (!(leg.section_end_m < shortest_leg))
    return ValidationError{"leg.observed_section_m",
                           fmt::format("an end below the shortest leg length q_min + q0 = {:.6g} m", shortest_leg),
                           fmt::format("{}", leg.section_end_m)};
  if (!positive(plates.base_radius_m))
    return ValidationError{"plates.base_radius_m", "a positive radius", fmt::format("{}", plates.base_radius_m)};
  if (!positive(plates.effector_radius_m))
    return ValidationError{"plates.effector_radius_m", "a positive radius",
                           fmt::format("{}", plates.effector_radius_m)};
  if (!positive(plates.base_thickness_m))
    return ValidationError{"plates.base_thickness_m", "a positive thickness",
                           fmt::format("{}", plates.base_thickness_m)};
  if (!positive(plates.effector_thickness_m))
    return ValidationError{"plates.effector_thickness_m", "a positive thickness",
                           fmt::format("{}", plates.effector_thickness_m)};
  if (joint_limits) {
    auto angle_ok = [](double a) { return std::isfinite(a) && a > 0.0 && a <= M_PI; };
    if (!angle_ok(joint_limits->base_max_rad))
      return ValidationError{"joint_limits_rad.base", "an angle in (0, pi]", fmt::format("{}", joint_limits->base_max_rad)};
    if (!angle_ok(joint_limits->effector_max_rad))
      return ValidationError{"joint_limits_rad.effector", "an angle in (0, pi]",
                             fmt::format("{}", joint_limits->effector_max_rad)};
  }
  const Mat3& R = T_base_effector_home.linear();
  if (!T_base_effector_home.matrix().allFinite() ||
      (R.transpose() * R - Mat3::Identity()).norm() > 1e-9 || R.determinant() < 0.0)
    return ValidationError{"home_pose", "a rigid transform (orthonormal rotation, det +1)", "a non-rigid matrix"};

  const Platform p(*this);
  const PoseCheck check = CheckPose(p, T_base_effector_home);
  if (!check.ok()) return ValidationError{"home_pose", "a pose inside the stroke and joint limits", check.reason};
  const double rcond = JacobianRcond(p, T_base_effector_home);
  if (rcond < 1e-6)
    return ValidationError{"home_pose", "a non-singular pose (Jacobian rcond >= 1e-6)",
                           fmt::format("rcond {:.3g}", rcond)};
  return std::nullopt;
}

Platform::Platform(const PlatformSpec& spec) : spec_(spec) {
  double sum = 0.0;
  for (const Vec3& b : spec_.B_in_effector) sum += b.norm();
  effector_scale_m_ = sum > 0.0 ? sum / 6.0 : 1.0;
}

Platform Platform::Create(const PlatformSpec& spec) {
  if (const auto error = spec.FirstProblem()) {
    throw InputError("platform", error->field, error->expected, error->got);
  }
  return Platform(spec);
}

void CheckEncoderReadings(const PerLeg<double>& q, const Platform& platform, const std::string& file,
                          const std::string& field) {
  // The a priori stroke is known to a few millimetres; a reading far outside it is a unit or file error.
  const double stroke = platform.q_max_m() - platform.q_min_m();
  const double lo = platform.q_min_m() - 0.25 * stroke, hi = platform.q_max_m() + 0.25 * stroke;
  for (size_t j = 0; j < 6; ++j)
    if (!(q[j] >= lo && q[j] <= hi))
      throw InputError(file, fmt::format("{}[{}]", field, j),
                       fmt::format("a reading within the stroke [{:.4g}, {:.4g}] m (25 % margin: [{:.4g}, {:.4g}] m)",
                                   platform.q_min_m(), platform.q_max_m(), lo, hi),
                       fmt::format("{:.6g} m", q[j]));
}

}  // namespace sgcal
