// First-order covariance of a leg's two interpretation-plane normals (eq. 1-3)
// from the covariance of its axis (eq. 4-5).
//
// The two planes through the camera centre tangent to the cylinder of radius
// R about the axis (point M, unit direction u) have unit normals h_i with
// h_i . u = 0 and h_i . M = eps_i R (eq. 5, eps_1 = +1, eps_2 = -1). With
// m = M - (M.u) u (the axis point closest to the centre) and d = |m|:
//   h_i = eps_i R m / d^2 + s_i sqrt(1 - R^2 / d^2) (u x m) / d,
// s_i = +-1 picking the tangent plane the outline belongs to. Perturbing u and
// M by their (independent) covariances moves h_1, h_2 together; the 6x6
// covariance J diag(Cov u, Cov M) J^T is what the ml plane residuals of one
// leg observation are whitened with (calib/bundle_adjustment.h).
#pragma once

#include <array>
#include <optional>

#include <Eigen/Core>

#include "scenes/geometry.h"

namespace sgcal {

using Matrix6d = Eigen::Matrix<double, 6, 6>;

// The tangent-plane normals of the cylinder (u, M, R), with the sides of
// `reference` (usually the measured normals); nothing when the camera centre
// lies inside the cylinder.
std::optional<std::array<Vec3, 2>> TangentPlaneNormals(const Vec3& u, const Vec3& M, double radius_m,
                                                       const std::array<Vec3, 2>& reference);

// Cov([h_1; h_2]) from Cov(u), Cov(M) by central differences of
// TangentPlaneNormals; R = (h_1.M - h_2.M) / 2 from the normals themselves.
// Nothing when the geometry is degenerate or both covariances are zero.
std::optional<Matrix6d> OutlinePlaneCovariance(const Vec3& u, const Vec3& M, const std::array<Vec3, 2>& h,
                                               const Eigen::Matrix3d& u_covariance,
                                               const Eigen::Matrix3d& M_covariance);

}  // namespace sgcal
