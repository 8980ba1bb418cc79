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
  // Noise-adaptive thresholds (the default; `sgcal detect --fixed-edges` turns them off): each is
  // lowered to `*_noise_multiple` x the image's gradient noise sigma_g (robust: 1.4826 x the median |g_x|
  // over the image, which is flat almost everywhere), never below `min_threshold`. A dim leg then keeps
  // its edges while pure noise stays under the high one (a Rayleigh |g| passes 8 sigma_g with
  // probability e^-32). On a varied scene (random-3) 169 of 240 legs are measured instead of 26; on the
  // default run 533 of 540 instead of 499, the dim legs added measured worse than the rest (outline
  // offset RMS 0.029 px instead of 0.022, method ml's dX 0.042 mm instead of 0.040).
  bool adaptive = true;
  double low_noise_multiple = 3.0;
  double high_noise_multiple = 8.0;
  double min_threshold = 0.5;
  bool subpixel = true;         // false: pixel centres (the paper's baseline)
  std::string Validate() const;
};

// What DetectEdges measured on the image.
struct EdgeStats {
  double gradient_noise = 0.0;  // sigma_g, grey levels per pixel
  double image_noise = 0.0;     // sigma of the raw image: 1.4826 x median |I * N| / 6, N the 3x3 Laplacian
                                // difference mask [1 -2 1; -2 4 -2; 1 -2 1] (Immerkaer 1996, median form)
  double low_threshold = 0.0, high_threshold = 0.0;  // as used
};

// `image` is one-channel 8-, 16-bit or 32-bit float; thresholds are in its units per pixel.
// `region` (optional; CV_8U of the image's size): edge points only in its interior (the non-zero pixels
// whose 5x5 neighbourhood is non-zero too), in far less time than the whole frame when the region is small.
// The smoothing, the gradient and the noise statistics (so the adaptive thresholds) are the whole image's;
// Canny's hysteresis runs within the interior, so every point returned is one the whole frame gives (the
// same position and gradient); missing are only weak edge pixels that the hysteresis reached through
// pixels outside the interior. Keep a margin of 2 px or more around what the caller will use.
std::vector<EdgePoint> DetectEdges(const cv::Mat& image, const EdgeOptions& options, EdgeStats* stats = nullptr,
                                   const cv::Mat& region = cv::Mat());

// Robust noise estimate of one CV_32F image (EdgeStats::image_noise).
double ImageNoiseSigma(const cv::Mat& image32f);

}  // namespace sgcal
