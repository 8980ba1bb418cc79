// Exact image of a cylindrical leg (paper section 3.1.1; conventions.md).
//
// In the camera frame (centre C at the origin) let the leg axis pass through
// A with unit direction u, and let M0 = A - (A.u) u be its point nearest to C,
// at distance D > R. With e1 = M0 / D, e2 = u x e1, a = R / D, k = sqrt(1 - a^2)
// the two interpretation planes tangent to the cylinder have unit normals
//   h1 = a e1 + k e2,   h2 = -a e1 + k e2,
// so that h1.M = +R and h2.M = -R for every axis point M (eq. 5 with
// eps1 = +1, eps2 = -1) and h1 x h2 = 2ak u points along u (eq. 4).
// Outline line i is {M - eps_i R h_i + t u}; in pixels it is the line
// l_i ~ K^-T h_i, scaled to a^2 + b^2 = 1 with the sign of K^-T h_i.
#pragma once

#include <array>
#include <optional>

#include "scenes/camera.h"

namespace sgcal {

struct LegImage {
  std::array<Vec3, 2> h_camera;                  // unit normals h1, h2
  std::array<Eigen::Vector3d, 2> lines_px;       // (a, b, c), a^2 + b^2 = 1
  std::array<std::array<Vec2, 2>, 2> segments_px;  // per line, image of the observed section's ends
};

// Outlines of the cylinder of radius R on the axis through A_camera with
// direction u_camera, and the image of its section [s0, s1] along u from A.
// Nothing when the camera centre is inside the cylinder (D <= R) or an end
// of the section is not in front of the camera.
std::optional<LegImage> ProjectLeg(const PinholeIntrinsics& intrinsics, const Vec3& A_camera, const Vec3& u_camera,
                                   double radius_m, double section_start_m, double section_end_m);

}  // namespace sgcal
