// What hides or crowds a leg's outline lines (paper section 3.1: each leg must
// image as two clean straight edges), from the platform's solids
// (scenes/platform_solids.h) at one pose, by casting rays from the camera
// centre.
//
// - HiddenByOtherPart: the exact test the ground truth uses (render/
//   ground_truth.h): a point of a leg's outline is hidden when the ray from
//   the camera centre to it meets any solid not of that leg first.
// - ClassifyOutline: what the detector can expect along each predicted outline
//   line, from the a priori model. At samples along the observed section, rays
//   are cast through the ideal (pinhole) image at offsets of -W..+W px across
//   the line (1 px apart; W = the search band plus a margin for the model's
//   error), and each ray is labelled with the first solid it meets. A sample is
//   kHidden when the pixel just inside the outline is not the leg's own,
//   kCluttered when another part's silhouette lies within W px of the outline
//   (the labels change again inside or outside it), else kClear.
#pragma once

#include <array>
#include <cstdint>
#include <limits>
#include <vector>

#include "scenes/camera.h"
#include "scenes/leg_projection.h"
#include "scenes/platform_solids.h"

namespace sgcal {

// A solid in the camera frame.
struct CameraSolid {
  Solid::Kind kind = Solid::Kind::kCylinder;
  Vec3 p = Vec3::Zero();  // cylinder start or sphere centre
  Vec3 u = Vec3::Zero();  // cylinder or box axis (unit)
  double length_m = 0.0, radius_m = 0.0;  // box: radius_m is the half size along v
  std::int32_t leg = 0;   // owning leg (1..6) or 0
  Vec3 v = Vec3::Zero();  // box: side direction (unit, normal to u)
  double half_depth_m = 0.0;  // box: half size along u x v
};

// The platform's solids at T_base_effector, then `extra` (base frame, e.g. a scene's distractors).
std::vector<CameraSolid> SolidsInCamera(const Platform& platform, const Iso3& T_base_effector,
                                        const Iso3& T_camera_base, const std::vector<Solid>& extra = {});

// Smallest t > 0 where the ray t d (from the camera centre) meets the solid; infinity for none.
double RayDistance(const CameraSolid& solid, const Vec3& d);

// True when a solid not of leg `leg` (1..6) lies on the segment from the camera centre to P.
bool HiddenByOtherPart(const std::vector<CameraSolid>& solids, const Vec3& P_camera, int leg);

enum class OutlineSample : std::uint8_t { kClear, kHidden, kCluttered };

struct OutlineClassOptions {
  int samples_per_line = 96;
  double half_width_px = 8.0;  // W
};

// Per outline line of `image` (ProjectLeg of leg `leg` with `intrinsics`' K; distortion ignored: the
// ideal image), `samples_per_line` samples at (s + 0.5) / n of its segment.
std::array<std::vector<OutlineSample>, 2> ClassifyOutline(const std::vector<CameraSolid>& solids,
                                                          const PinholeIntrinsics& intrinsics, int leg,
                                                          const LegImage& image, const OutlineClassOptions& options = {});

}  // namespace sgcal
