// The immutable kinematic model of a 6-6 Stewart-Gough platform.
//
// Leg j (1..6) joins the base joint centre A_j (base CAD frame) to the
// effector joint centre B_j (effector CAD frame). Its length between joint
// centres is L_j = q_j + q0_j, with q_j the encoder reading, bounded by the
// stroke [q_min, q_max], and q0_j the encoder offset (paper section 2: the 30
// parameters A_j, B_j, q0_j, of which the identification frames fix 12).
//
// The leg is observed through a cylindrical section of radius R that spans
// distances [section_start, section_end] from A_j along the axis A_j B_j
// (the actuator body, fixed to the base joint). The rod and joints are only
// drawn, never measured.
#pragma once

#include <optional>
#include <string>

#include "scenes/geometry.h"

namespace sgcal {

// Shape of a leg as drawn and observed.
struct LegShape {
  double radius_m = 0.010;              // observed cylinder (actuator body)
  double section_start_m = 0.030;       // from A_j along the axis
  double section_end_m = 0.220;         // from A_j along the axis
  double rod_radius_m = 0.005;          // piston rod, from the body to B_j (drawn only)
  double joint_radius_m = 0.012;        // spherical joint balls (drawn only)
};

// Plates (drawn only; they carry no kinematic meaning).
struct PlateShape {
  double base_radius_m = 0.26;
  double base_thickness_m = 0.012;
  double effector_radius_m = 0.15;
  double effector_thickness_m = 0.010;
};

// Angle between a leg and its plate's normal (z of the base frame at A_j,
// z of the effector frame at B_j, pointing along A_j -> B_j), in radians.
struct JointLimits {
  double base_max_rad = 0.0;
  double effector_max_rad = 0.0;
};

// One field that failed validation, relative to the platform description.
struct ValidationError {
  std::string field;     // e.g. "stroke_m", "base_joints_m[2]"
  std::string expected;  // e.g. "q_min < q_max"
  std::string got;       // e.g. "[0.1, 0.05]"
  std::string Message() const;  // "field 'F': expected E, got G"
};

// Everything that defines a platform; plain data, validated by Platform::Create.
struct PlatformSpec {
  std::string name = "platform";
  PerLeg<Vec3> A_in_base{};
  PerLeg<Vec3> B_in_effector{};
  PerLeg<double> q0_m{};
  double q_min_m = 0.0;
  double q_max_m = 0.0;
  LegShape leg;
  PlateShape plates;
  std::optional<JointLimits> joint_limits;
  Iso3 T_base_effector_home = Iso3::Identity();

  // The first problem found, or nothing when the spec is usable. Checks finite
  // values, positive radii, q_min < q_max, an ordered observed section, three
  // non-collinear joints 1, 3, 5 on each plate (identification frames), and a
  // home pose inside the stroke, inside the joint limits and non-singular.
  // (The scene reader uses the field to point at the YAML line.)
  std::optional<ValidationError> FirstProblem() const;
  // Like every Options struct's: empty when usable, else "field 'F': expected E, got G".
  std::string Validate() const;
};

class Platform {
 public:
  // Validates the spec; throws InputError naming the field otherwise.
  static Platform Create(const PlatformSpec& spec);

  const PlatformSpec& spec() const { return spec_; }
  const std::string& name() const { return spec_.name; }
  const Vec3& A_in_base(int leg) const { return spec_.A_in_base[static_cast<size_t>(leg)]; }
  const Vec3& B_in_effector(int leg) const { return spec_.B_in_effector[static_cast<size_t>(leg)]; }
  double q0_m(int leg) const { return spec_.q0_m[static_cast<size_t>(leg)]; }
  double q_min_m() const { return spec_.q_min_m; }
  double q_max_m() const { return spec_.q_max_m; }
  const LegShape& leg() const { return spec_.leg; }
  const PlateShape& plates() const { return spec_.plates; }
  const std::optional<JointLimits>& joint_limits() const { return spec_.joint_limits; }
  const Iso3& T_base_effector_home() const { return spec_.T_base_effector_home; }
  // Mean distance of the effector joints from the effector origin: the length
  // that makes rotational and translational Jacobian columns comparable.
  double effector_scale_m() const { return effector_scale_m_; }

 private:
  friend struct PlatformSpec;  // Validate() checks the home pose with the kinematics
  explicit Platform(const PlatformSpec& spec);
  PlatformSpec spec_;
  double effector_scale_m_ = 1.0;
};

// Encoder readings against the platform's stroke: each within it, with a
// margin of 25 % of the stroke each side (the a priori model is known to a
// few millimetres). InputError naming the file and `field` otherwise.
void CheckEncoderReadings(const PerLeg<double>& encoder_readings_m, const Platform& platform, const std::string& file,
                          const std::string& field);

}  // namespace sgcal
