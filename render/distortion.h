// Lens distortion by remapping (OpenCV's model, conventions.md): the scene is
// rendered undistorted through a wider pinhole camera (same fx, fy) that sees
// every ray of the distorted image, then resampled. For an output (distorted)
// pixel p_d, the undistorted normalised point x_u = undistort(K^-1 p_d)
// (cv::undistortPoints, iterative) is looked up in the wide image at
// K_wide x_u, with bicubic interpolation (nearest for masks and depth).
#pragma once

#include <vector>

#include <opencv2/core.hpp>

#include "scenes/camera.h"

namespace sgcal {

struct DistortionRemap {
  PinholeIntrinsics wide;   // render with these (no distortion)
  cv::Mat map_x, map_y;     // CV_32F, the output camera's size: source pixel in the wide image
};

// Requires intrinsics.has_distortion().
DistortionRemap MakeDistortionRemap(const PinholeIntrinsics& intrinsics);

// Resamples a wide image (row-major floats) into the distorted output image.
std::vector<float> Remap(const DistortionRemap& remap, const std::vector<float>& wide_image, bool nearest);

}  // namespace sgcal
