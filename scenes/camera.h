// Pinhole cameras (conventions.md): x right, y down, z forward; pixel (0, 0)
// is the centre of the top-left pixel, so the image centre is at
// ((width - 1) / 2, (height - 1) / 2). A point p_camera projects to
//   [u, v, 1]^T ~ K p_camera,  K = [[fx, 0, cx], [0, fy, cy], [0, 0, 1]],
// with optional OpenCV distortion (k1, k2, p1, p2, k3) applied to the
// normalised coordinates before K.
#pragma once

#include <array>
#include <optional>
#include <string>
#include <vector>

#include <Eigen/Core>

#include "scenes/geometry.h"

namespace sgcal {

using Vec2 = Eigen::Vector2d;

struct PinholeIntrinsics {
  int width = 1024;
  int height = 768;
  double fx = 0, fy = 0, cx = 0, cy = 0;          // pixels
  std::array<double, 5> distortion{};             // k1, k2, p1, p2, k3

  // From a lens focal length and the sensor's pixel pitch; principal point at
  // the image centre unless given.
  static PinholeIntrinsics FromFocalLength(double focal_length_mm, double pixel_pitch_um, int width,
                                           int height);
  Eigen::Matrix3d K() const;
  bool has_distortion() const;
  // Pixel of a point in the camera frame (z > 0), distortion included.
  Vec2 Project(const Vec3& p_camera) const;
  std::string Validate() const;  // empty when usable
};

struct Camera {
  std::string name;
  PinholeIntrinsics intrinsics;
  Iso3 T_base_camera = Iso3::Identity();
  std::vector<int> observed_legs;  // 1-based leg indices this placement measures

  Iso3 T_camera_base() const { return T_base_camera.inverse(); }
};

// Camera placement looking from `eye` at `target` (base frame), image "up"
// towards `up`: z = normalize(target - eye), x = normalize(z x up), y = z x x.
// Returns nothing when up is parallel to the viewing direction.
std::optional<Iso3> LookAt(const Vec3& eye_in_base, const Vec3& target_in_base, const Vec3& up_in_base);

}  // namespace sgcal
