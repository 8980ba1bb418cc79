#include "scenes/leg_projection.h"

#include <cmath>

namespace sgcal {

std::optional<LegImage> ProjectLeg(const PinholeIntrinsics& intrinsics, const Vec3& A, const Vec3& u_in,
                                   double R, double s0, double s1) {
  const Vec3 u = u_in.normalized();
  const Vec3 M0 = A - A.dot(u) * u;
  const double D = M0.norm();
  if (!(D > R)) return std::nullopt;
  const Vec3 e1 = M0 / D;
  const Vec3 e2 = u.cross(e1);
  const double a = R / D, k = std::sqrt((1.0 - a) * (1.0 + a));
  LegImage img;
  img.h_camera = {a * e1 + k * e2, -a * e1 + k * e2};
  const Eigen::Matrix3d K_inv_T = intrinsics.K().inverse().transpose();
  const double eps[2] = {+1.0, -1.0};
  for (size_t i = 0; i < 2; ++i) {
    const Eigen::Vector3d l = K_inv_T * img.h_camera[i];
    img.lines_px[i] = l / l.head<2>().norm();
    for (size_t e = 0; e < 2; ++e) {
      const Vec3 P = A + (e == 0 ? s0 : s1) * u - eps[i] * R * img.h_camera[i];
      if (!(P.z() > 0.0)) return std::nullopt;
      const Vec3 x = intrinsics.K() * (P / P.z());
      img.segments_px[i][e] = x.head<2>();
    }
  }
  return img;
}

}  // namespace sgcal
