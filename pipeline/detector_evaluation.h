// The detector evaluation (`sgcal evaluate-detector`): the paper's experiment of section 4.2 on
// rendered images, against the exact truth and the Cramer-Rao lower bound.
//
// Six poses with all legs at equally spaced encoder readings across the
// stroke (six leg orientations within the extremal values) are rendered once
// (photoreal, noise-free luminance); for each noise level the sensor model
// (mean signal only, plus additive Gaussian noise of `noise` DN, a fixed
// seed per shot) makes `shots` images; every detector measures the first
// camera's observed legs; errors against the truth give the bias and the
// standard deviation over the shots of the line offset (px) and angle (rad),
// the axis angles psi, theta (rad; u = (cos theta cos psi, cos theta sin psi,
// sin theta) in the camera frame) and M_ls, M_svd (m).
//
// Cramer-Rao bound for each line from the noise-free image itself: with
// white noise sigma_n, moving the edge by delta along its normal n changes
// pixel j by -grad(mu_j).n, so the Fisher information is
//   I_offset = sum_j (grad(mu_j).n)^2 / sigma_n^2,  I_angle = sum_j tau_j^2 (grad(mu_j).n)^2 / sigma_n^2
// over the pixels within 3 px of the line on the part the detectors use
// (tau along the line from its middle); sigma >= 1 / sqrt(I). This accounts
// for the real contrast, blur, shading and length of each edge.
#pragma once

#include <string>
#include <vector>

#include "vision/leg_detector.h"

namespace sgcal {

struct EvaluateDetectorOptions {
  std::vector<double> noise_dn = {0.5, 1.0, 2.0, 4.0};
  std::vector<DetectorKind> detectors = {DetectorKind::kPixelLeastSquares, DetectorKind::kDevernayTls,
                                         DetectorKind::kModelStep};
  int shots = 10;
  int samples_per_pixel = 16;
  bool reflections = false;  // RenderOptions::reflections: the environment as a path tracer sees it
  double inside_reach_px = 0.0;  // StepFitOptions::inside_half_width_px of every detector (the model's step fit)
  std::uint64_t seed = 1;
  std::string Validate() const;
};

struct DetectorErrorRow {
  double noise_dn = 0.0;
  std::string detector;
  std::string metric;   // offset_px, angle_rad, psi_rad, theta_rad, x_MLS_m, z_MLS_m, x_MSVD_m, y_MSVD_m, z_MSVD_m
  double bias = 0.0;    // mean error, averaged over lines or legs
  double std = 0.0;     // standard deviation over shots, root-mean-square over lines or legs
  double crlb = 0.0;    // for offset_px and angle_rad; 0 elsewhere
  double paper = 0.0;   // the paper's Table 1 upper bound where it has one; 0 elsewhere
  int samples = 0;
};

struct EvaluateDetectorSummary {
  std::vector<DetectorErrorRow> rows;
  std::vector<std::pair<std::string, double>> ms_per_image;  // per detector, median
  int lines = 0, failures = 0;
};

// Writes DIR/detector_evaluation.csv, .json and, when Python's matplotlib is
// available, DIR/detector_evaluation.png; DIR must exist (the command stages it).
EvaluateDetectorSummary EvaluateDetectors(const std::string& scene_file, const EvaluateDetectorOptions& options,
                                          const std::string& out_dir);

}  // namespace sgcal
