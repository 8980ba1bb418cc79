#include "scenes/geometry.h"

#include <algorithm>
#include <cmath>

#include <Eigen/SVD>

namespace sgcal {

Mat3 Skew(const Vec3& w) {
  Mat3 S;
  S << 0.0, -w.z(), w.y(),  //
      w.z(), 0.0, -w.x(),   //
      -w.y(), w.x(), 0.0;
  return S;
}

Mat3 ExpSO3(const Vec3& w) {
  const double theta2 = w.squaredNorm();
  const Mat3 W = Skew(w);
  double a, b;  // R = I + a W + b W^2
  if (theta2 < 1e-12) {
    // Taylor series to O(theta^4): exact in double for theta < 1e-6.
    a = 1.0 - theta2 / 6.0;
    b = 0.5 - theta2 / 24.0;
  } else {
    const double theta = std::sqrt(theta2);
    a = std::sin(theta) / theta;
    b = (1.0 - std::cos(theta)) / theta2;
  }
  return Mat3::Identity() + a * W + b * W * W;
}

Vec3 LogSO3(const Mat3& R) {
  const double cos_theta = std::clamp((R.trace() - 1.0) * 0.5, -1.0, 1.0);
  const Vec3 v(R(2, 1) - R(1, 2), R(0, 2) - R(2, 0), R(1, 0) - R(0, 1));  // 2 sin(theta) axis
  const double sin_theta = 0.5 * v.norm();
  const double theta = std::atan2(sin_theta, cos_theta);
  if (theta < 1e-6) {
    return 0.5 * (1.0 + theta * theta / 6.0) * v;  // theta / (2 sin theta) ~ 1/2 (1 + theta^2/6)
  }
  if (M_PI - theta > 1e-4) {
    return theta / (2.0 * sin_theta) * v;
  }
  // Near pi: axis from the symmetric part, R + R^T = 2 I cos + 2 (1-cos) a a^T.
  const Mat3 S = (R + R.transpose()) * 0.5 - cos_theta * Mat3::Identity();
  int k;
  S.diagonal().maxCoeff(&k);
  Vec3 axis = S.col(k) / std::sqrt(std::max(S(k, k), 1e-300));
  axis.normalize();
  if (axis.dot(v) < 0.0) axis = -axis;
  return theta * axis;
}

Mat3 RotationFromRpy(const Vec3& rpy_rad) {
  return (Eigen::AngleAxisd(rpy_rad.z(), Vec3::UnitZ()) *
          Eigen::AngleAxisd(rpy_rad.y(), Vec3::UnitY()) *
          Eigen::AngleAxisd(rpy_rad.x(), Vec3::UnitX()))
      .toRotationMatrix();
}

Vec3 RpyFromRotation(const Mat3& R) {
  const double pitch = std::asin(std::clamp(-R(2, 0), -1.0, 1.0));
  const double roll = std::atan2(R(2, 1), R(2, 2));
  const double yaw = std::atan2(R(1, 0), R(0, 0));
  return {roll, pitch, yaw};
}

Iso3 MakeIso3(const Mat3& R, const Vec3& t) {
  Iso3 T = Iso3::Identity();
  T.linear() = R;
  T.translation() = t;
  return T;
}

double RotationAngleBetween(const Mat3& R_a, const Mat3& R_b) {
  return LogSO3(R_a.transpose() * R_b).norm();
}

Mat3 NearestRotation(const Mat3& M) {
  Eigen::JacobiSVD<Mat3> svd(M, Eigen::ComputeFullU | Eigen::ComputeFullV);
  Mat3 D = Mat3::Identity();
  D(2, 2) = (svd.matrixU() * svd.matrixV().transpose()).determinant() < 0 ? -1.0 : 1.0;
  return svd.matrixU() * D * svd.matrixV().transpose();
}

Iso3 BestRigidMotion(const std::vector<Vec3>& src, const std::vector<Vec3>& dst) {
  Vec3 cs = Vec3::Zero(), cd = Vec3::Zero();
  for (size_t i = 0; i < src.size(); ++i) cs += src[i], cd += dst[i];
  cs /= static_cast<double>(src.size());
  cd /= static_cast<double>(src.size());
  Mat3 H = Mat3::Zero();
  for (size_t i = 0; i < src.size(); ++i) H += (src[i] - cs) * (dst[i] - cd).transpose();
  Eigen::JacobiSVD<Mat3> svd(H, Eigen::ComputeFullU | Eigen::ComputeFullV);
  Mat3 D = Mat3::Identity();
  if ((svd.matrixV() * svd.matrixU().transpose()).determinant() < 0.0) D(2, 2) = -1.0;
  Iso3 T = Iso3::Identity();
  T.linear() = svd.matrixV() * D * svd.matrixU().transpose();
  T.translation() = cd - T.linear() * cs;
  return T;
}

bool AllFinite(const Iso3& T) { return T.matrix().allFinite(); }

}  // namespace sgcal
