#include "scenes/platform_solids.h"

#include "scenes/kinematics.h"

namespace sgcal {

std::vector<Solid> PlatformSolids(const Platform& platform, const Iso3& T) {
  std::vector<Solid> out;
  const LegShape& leg = platform.leg();
  const LegState legs = InverseKinematics(platform, T);
  auto cylinder = [&out](const Vec3& from, const Vec3& to, double radius, std::int32_t material, std::int32_t id,
                         bool caps) {
    out.push_back({Solid::Kind::kCylinder, from, to, radius, material, id, caps, Vec3::UnitX(), 0.0});
  };
  auto sphere = [&out](const Vec3& centre, double radius) {
    out.push_back({Solid::Kind::kSphere, centre, centre, radius, kPartJoint, 0, false, Vec3::UnitX(), 0.0});
  };
  for (int j = 0; j < 6; ++j) {
    const auto k = static_cast<size_t>(j);
    const Vec3& A = platform.A_in_base(j);
    const Vec3& u = legs.u_in_base[k];
    const double L = legs.length_m[k];
    const std::int32_t id = j + 1;
    cylinder(A + leg.section_start_m * u, A + leg.section_end_m * u, leg.radius_m, kPartLegBody, id, true);
    if (leg.section_start_m > 0.5 * leg.joint_radius_m)
      cylinder(A + 0.5 * leg.joint_radius_m * u, A + leg.section_start_m * u, 0.6 * leg.radius_m, kPartJoint, id, false);
    if (L - 0.5 * leg.joint_radius_m > leg.section_end_m)
      cylinder(A + leg.section_end_m * u, A + (L - 0.5 * leg.joint_radius_m) * u, leg.rod_radius_m, kPartLegRod, id,
               false);
    sphere(A, leg.joint_radius_m);
    sphere(T * platform.B_in_effector(j), leg.joint_radius_m);
  }
  const PlateShape& plates = platform.plates();
  const double base_top = -leg.joint_radius_m;
  cylinder(Vec3(0, 0, base_top - plates.base_thickness_m), Vec3(0, 0, base_top), plates.base_radius_m,
           kPartBasePlate, 0, true);
  cylinder(T * Vec3(0, 0, leg.joint_radius_m), T * Vec3(0, 0, leg.joint_radius_m + plates.effector_thickness_m),
           plates.effector_radius_m, kPartEffectorPlate, 0, true);
  return out;
}

}  // namespace sgcal
