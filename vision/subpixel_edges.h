// Edge points with sub-pixel positions (paper section 4.2 used pixel Canny;
// here Canny finds the candidates and Devernay's refinement localises them).
//
// The image is smoothed by a Gaussian of `sigma_px`, its gradient g taken by
// central differences, candidates are cv::Canny's edge pixels (hysteresis on
// |g|), and each is moved along the axis (x or y) closest to the gradient
// direction to the vertex of the parabola through |g| at -1, 0, +1:
//   offset = 0.5 (a - c) / (a - 2 b + c),  |offset| <= 0.5
// (Devernay 1995; Grompone von Gioi & Randall, IPOL 2017). The `pixel`
// detector keeps the pixel centres (the paper's baseline).
#pragma once

#include <vector>

#include <opencv2/core.hpp>

#include "scenes/camera.h"

namespace sgcal {

struct EdgePoint {
  Vec2 p_px;        // position, pixel (0, 0) at the centre of the top-left pixel
  Vec2 gradient;    // unit gradient direction (towards brighter)
  double magnitude = 0.0;
};

struct EdgeOptions {
  double sigma_px = 1.0;        // Gaussian smoothing before the gradient
  double low_threshold = 5.0;   // Canny hysteresis on |g| of the smoothed image, grey levels per pixel
  double high_threshold = 15.0;
  bool subpixel = true;         // false: pixel centres (the paper's baseline)
  std::string Validate() const;
};

// `image` is one-channel 8-, 16-bit or 32-bit float; thresholds are in its units per pixel.
std::vector<EdgePoint> DetectEdges(const cv::Mat& image, const EdgeOptions& options);

}  // namespace sgcal
