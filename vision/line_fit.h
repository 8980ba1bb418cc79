// Robust total-least-squares line fit of edge points.
//
// A line a u + b v + c = 0 (a^2 + b^2 = 1). TLS: with the (weighted)
// centroid m and scatter matrix S of the points, the normal (a, b) is S's
// eigenvector of the smallest eigenvalue and c = -(a, b) . m. RANSAC on point
// pairs finds the inliers within `inlier_px`; then iteratively reweighted TLS
// with Tukey's biweight at `tukey_c` robust sigmas. Uncertainty from the
// scatter: sigma^2 = sum r_i^2 / (n - 2), var(offset) = sigma^2 / n at the
// centroid, var(angle) = sigma^2 / sum t_i^2 (t along the line).
// `least_squares` (the paper's baseline) fits v = alpha u + beta (or u = ... v
// for steep lines) by ordinary least squares instead.
#pragma once

#include <cstdint>
#include <optional>
#include <vector>

#include "vision/subpixel_edges.h"

namespace sgcal {

struct LineFitOptions {
  bool robust = true;         // RANSAC + Tukey IRLS TLS; false: plain fit of all points
  bool least_squares = false; // ordinary least squares (baseline) instead of TLS
  double inlier_px = 1.0;
  double tukey_c = 4.685;
  int ransac_iterations = 200;
  int irls_iterations = 5;
  std::uint64_t seed = 1;     // RANSAC sampling (counter-based, deterministic)
};

struct LineFit {
  Eigen::Vector3d line;       // (a, b, c), a^2 + b^2 = 1
  Vec2 centroid_px;
  double rms_px = 0.0;        // of the inliers' residuals
  int points = 0;             // inliers used
  double sigma_offset_px = 0.0;
  double sigma_angle_rad = 0.0;
  Eigen::Matrix2d covariance = Eigen::Matrix2d::Zero();  // of (angle rad, offset px) at the centroid
};

// Nothing with fewer than 3 points or no consensus.
std::optional<LineFit> FitLine(const std::vector<Vec2>& points, const LineFitOptions& options = {});

}  // namespace sgcal
