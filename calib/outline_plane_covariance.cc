#include "calib/outline_plane_covariance.h"

#include <cmath>

namespace sgcal {

std::optional<std::array<Vec3, 2>> TangentPlaneNormals(const Vec3& u_in, const Vec3& M, double radius_m,
                                                       const std::array<Vec3, 2>& reference) {
  const Vec3 u = u_in.normalized();
  const Vec3 m = M - M.dot(u) * u;
  const double d = m.norm();
  if (!(d > radius_m) || !(radius_m > 0.0)) return std::nullopt;
  const Vec3 w = u.cross(m) / d;
  const double c = std::sqrt(1.0 - radius_m * radius_m / (d * d));
  std::array<Vec3, 2> h;
  for (int i = 0; i < 2; ++i) {
    const double eps = i == 0 ? 1.0 : -1.0;
    const double s = reference[static_cast<size_t>(i)].dot(w) >= 0.0 ? 1.0 : -1.0;
    h[static_cast<size_t>(i)] = eps * radius_m * m / (d * d) + s * c * w;
  }
  return h;
}

std::optional<Matrix6d> OutlinePlaneCovariance(const Vec3& u, const Vec3& M, const std::array<Vec3, 2>& h,
                                               const Eigen::Matrix3d& u_covariance,
                                               const Eigen::Matrix3d& M_covariance) {
  if (u_covariance.isZero(0.0) && M_covariance.isZero(0.0)) return std::nullopt;
  const double R = 0.5 * (h[0].dot(M) - h[1].dot(M));
  if (!(R > 0.0)) return std::nullopt;
  // Columns: d[h1; h2] / d[u; M] by central differences (u renormalised inside).
  Eigen::Matrix<double, 6, 6> J;
  const double step_u = 1e-6, step_M = 1e-6 * std::max(M.norm(), 1e-3);
  for (int k = 0; k < 6; ++k) {
    Vec3 du = Vec3::Zero(), dM = Vec3::Zero();
    double step;
    if (k < 3) {
      du[k] = step = step_u;
    } else {
      dM[k - 3] = step = step_M;
    }
    const auto hp = TangentPlaneNormals(u + du, M + dM, R, h);
    const auto hm = TangentPlaneNormals(u - du, M - dM, R, h);
    if (!hp || !hm) return std::nullopt;
    for (int i = 0; i < 2; ++i)
      J.block<3, 1>(3 * i, k) = ((*hp)[static_cast<size_t>(i)] - (*hm)[static_cast<size_t>(i)]) / (2.0 * step);
  }
  Matrix6d C = Matrix6d::Zero();
  C.topLeftCorner<3, 3>() = u_covariance;
  C.bottomRightCorner<3, 3>() = M_covariance;
  const Matrix6d out = J * C * J.transpose();
  if (!out.allFinite()) return std::nullopt;
  return out;
}

}  // namespace sgcal
