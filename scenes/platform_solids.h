// The platform's solid parts at one pose, as simple primitives (cylinders and
// spheres), in the base frame: the one list of what the renderer draws
// (render/scene_mesh.h) and of what can hide a leg's outline
// (scenes/outline_visibility.h), for the ground truth and for the detector's
// prediction alike, so that the three cannot disagree. The floor is not a
// solid.
//
// Per leg: the observed body [section_start, section_end] of radius R (closed
// ends), an adapter of radius 0.6 R from the base joint to the body, the
// piston rod from the body to the effector joint, the two joint balls; then
// the base and effector plates.
#pragma once

#include <cstdint>
#include <vector>

#include "scenes/platform.h"

namespace sgcal {

// Which part a solid is; render/scene_mesh.h's material slots use these values.
enum SolidPart : std::int32_t {
  kPartLegBody = 0,
  kPartLegRod = 1,
  kPartJoint = 2,  // joint balls and the adapters
  kPartBasePlate = 3,
  kPartEffectorPlate = 4,
};

struct Solid {
  // A box (only among a scene's distractors) spans from_base -> to_base along
  // its axis, +- radius_m along side_base (unit, normal to the axis) and
  // +- half_depth_m along axis x side.
  enum class Kind { kCylinder, kSphere, kBox };
  Kind kind = Kind::kCylinder;
  Vec3 from_base = Vec3::Zero();  // cylinder or box start, or sphere centre
  Vec3 to_base = Vec3::Zero();    // cylinder or box end
  double radius_m = 0.0;          // box: half width along side_base
  std::int32_t material = 0;      // SolidPart
  std::int32_t leg = 0;           // 1..6 for the legs' cylinders, 0 otherwise
  bool caps = false;              // closed ends (cylinders)
  Vec3 side_base = Vec3::UnitX();  // box
  double half_depth_m = 0.0;       // box
};

std::vector<Solid> PlatformSolids(const Platform& platform, const Iso3& T_base_effector);

}  // namespace sgcal
