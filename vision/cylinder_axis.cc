#include "vision/cylinder_axis.h"

#include <cmath>

#include <Eigen/SVD>

namespace sgcal {

std::optional<CylinderAxis> AxisFromOutlines(const Vec3& h1_in, const Vec3& h2_in, double R) {
  const Vec3 h1 = h1_in.normalized(), h2 = h2_in.normalized();
  const Vec3 cross = h1.cross(h2);
  if (!(cross.norm() > 1e-12)) return std::nullopt;
  CylinderAxis axis;
  axis.u_camera = cross.normalized();
  Eigen::Matrix<double, 2, 3> H;
  H.row(0) = h1.transpose();
  H.row(1) = h2.transpose();
  const Eigen::Vector2d rhs(R, -R);
  Eigen::JacobiSVD<Eigen::Matrix<double, 2, 3>> svd(H, Eigen::ComputeFullU | Eigen::ComputeFullV);
  axis.M_svd = svd.solve(rhs);
  // y = 0: columns x and z of H.
  Eigen::Matrix2d Hxz;
  Hxz << H(0, 0), H(0, 2), H(1, 0), H(1, 2);
  const double det = Hxz.determinant();
  if (std::abs(det) > 1e-12) {
    const Eigen::Vector2d xz = Hxz.inverse() * rhs;
    axis.M_ls = Vec3(xz[0], 0.0, xz[1]);
  }
  return axis;
}

}  // namespace sgcal
