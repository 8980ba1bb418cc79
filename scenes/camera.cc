#include "scenes/camera.h"

#include <cmath>

#include <fmt/format.h>

namespace sgcal {

PinholeIntrinsics PinholeIntrinsics::FromFocalLength(double focal_length_mm, double pixel_pitch_um, int width,
                                                     int height) {
  PinholeIntrinsics k;
  k.width = width;
  k.height = height;
  k.fx = k.fy = focal_length_mm * 1e-3 / (pixel_pitch_um * 1e-6);
  k.cx = 0.5 * (width - 1);
  k.cy = 0.5 * (height - 1);
  return k;
}

Eigen::Matrix3d PinholeIntrinsics::K() const {
  Eigen::Matrix3d K;
  K << fx, 0.0, cx, 0.0, fy, cy, 0.0, 0.0, 1.0;
  return K;
}

bool PinholeIntrinsics::has_distortion() const {
  for (double d : distortion)
    if (d != 0.0) return true;
  return false;
}

Vec2 PinholeIntrinsics::Project(const Vec3& p) const {
  double x = p.x() / p.z(), y = p.y() / p.z();
  if (has_distortion()) {
    const auto [k1, k2, p1, p2, k3] = distortion;
    const double r2 = x * x + y * y;
    const double radial = 1.0 + r2 * (k1 + r2 * (k2 + r2 * k3));
    const double xd = x * radial + 2.0 * p1 * x * y + p2 * (r2 + 2.0 * x * x);
    const double yd = y * radial + p1 * (r2 + 2.0 * y * y) + 2.0 * p2 * x * y;
    x = xd;
    y = yd;
  }
  return {fx * x + cx, fy * y + cy};
}

std::string PinholeIntrinsics::Validate() const {
  if (width < 1 || height < 1) return fmt::format("width/height: expected >= 1, got {}x{}", width, height);
  if (width > 16384 || height > 16384)
    return fmt::format("width/height: expected at most 16384 px, got {}x{}", width, height);
  if (!(std::isfinite(fx) && fx > 0.0)) return fmt::format("fx: expected > 0, got {}", fx);
  if (!(std::isfinite(fy) && fy > 0.0)) return fmt::format("fy: expected > 0, got {}", fy);
  if (!std::isfinite(cx) || !std::isfinite(cy)) return "cx/cy: expected finite numbers";
  for (double d : distortion)
    if (!std::isfinite(d)) return "distortion: expected five finite numbers";
  return "";
}

std::optional<Iso3> LookAt(const Vec3& eye, const Vec3& target, const Vec3& up) {
  const Vec3 forward = target - eye;
  if (!(forward.norm() > 0.0)) return std::nullopt;
  const Vec3 z = forward.normalized();
  const Vec3 x_raw = z.cross(up);
  if (!(x_raw.norm() > 1e-9 * up.norm()) || !(up.norm() > 0.0)) return std::nullopt;
  const Vec3 x = x_raw.normalized();
  const Vec3 y = z.cross(x);
  Mat3 R;
  R.col(0) = x;
  R.col(1) = y;
  R.col(2) = z;
  return MakeIso3(R, eye);
}

}  // namespace sgcal
