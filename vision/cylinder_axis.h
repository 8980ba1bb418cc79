// The leg axis from its two outline lines (paper section 3.1.2-3.1.3).
//
// Given the unit interpretation-plane normals h1, h2 (ordered so that
// h1.M = +R and h2.M = -R on the axis, conventions.md):
//   u = normalize(h1 x h2)                               (eq. 4)
//   [h1^T; h2^T] M = [+R; -R]                            (eq. 5)
// The 2x3 system has a one-dimensional kernel (along u), so
//   M_svd: its minimum-norm solution, the axis point closest to the camera
//          centre (pseudo-inverse by SVD);
//   M_ls:  the solution with y = 0, M = (x, 0, z), when the axis crosses the
//          camera's y = 0 plane (the 2x2 system in x, z is regular).
#pragma once

#include <optional>

#include "scenes/geometry.h"

namespace sgcal {

struct CylinderAxis {
  Vec3 u_camera;                 // eq. 4
  Vec3 M_svd;                    // closest axis point to the camera centre
  std::optional<Vec3> M_ls;      // axis point with y = 0, if it exists
};

// Nothing when h1 and h2 are parallel (the axis goes through the camera centre).
std::optional<CylinderAxis> AxisFromOutlines(const Vec3& h1, const Vec3& h2, double radius_m);

}  // namespace sgcal
