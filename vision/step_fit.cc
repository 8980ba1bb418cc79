#include "vision/step_fit.h"

#include <cmath>

#include <ceres/ceres.h>

#include "scenes/errors.h"

namespace sgcal {
namespace {

double Bilinear(const cv::Mat& img, double u, double v) {
  const int u0 = static_cast<int>(std::floor(u)), v0 = static_cast<int>(std::floor(v));
  if (u0 < 0 || v0 < 0 || u0 + 1 >= img.cols || v0 + 1 >= img.rows) return std::nan("");
  const double fu = u - u0, fv = v - v0;
  const double a = img.at<float>(v0, u0), b = img.at<float>(v0, u0 + 1), c = img.at<float>(v0 + 1, u0),
               d = img.at<float>(v0 + 1, u0 + 1);
  return (1 - fv) * ((1 - fu) * a + fu * b) + fv * ((1 - fu) * c + fu * d);
}

}  // namespace

ProfileCost::ProfileCost(std::vector<double> offsets_px, std::vector<double> intensities, double tau_px)
    : d_(std::move(offsets_px)), I_(std::move(intensities)), tau_(tau_px) {
  SGCAL_CHECK(d_.size() == I_.size() && !d_.empty(), "profile: offsets and intensities differ in size");
  set_num_residuals(static_cast<int>(d_.size()));
  mutable_parameter_block_sizes()->assign({2, 1, 4});
}

bool ProfileCost::Evaluate(double const* const* parameters, double* residuals, double** jacobians) const {
  const double* line = parameters[0];
  const double* blur = parameters[1];
  const double* p = parameters[2];
  const double tan_phi = std::tan(line[1]);
  const double e = line[0] + tau_ * tan_phi;
  const double s = std::abs(blur[0]) + 1e-3;
  const double ds_db = blur[0] < 0.0 ? -1.0 : 1.0;
  for (size_t j = 0; j < d_.size(); ++j) {
    const double x = d_[j] - e, z = x / s;
    const double step = std::erf(z / M_SQRT2);  // the blurred step; Phi = (1 + step) / 2
    const double Phi = 0.5 * (1.0 + step);
    const double phi = 0.3989422804014327 * std::exp(-0.5 * z * z);
    const double ramp_pos = x * Phi + s * phi, ramp_neg = -x * (1.0 - Phi) + s * phi;
    residuals[j] = p[0] + p[1] * step + p[2] * ramp_pos + p[3] * ramp_neg - I_[j];
    if (!jacobians) continue;
    // d step/dx = 2 phi / s, d step/ds = -2 phi z / s; d R+/dx = Phi, d R-/dx = Phi - 1, d R+-/ds = phi.
    const double dr_dx = p[1] * 2.0 * phi / s + p[2] * Phi + p[3] * (Phi - 1.0);
    const double dr_ds = -p[1] * 2.0 * phi * z / s + (p[2] + p[3]) * phi;
    if (jacobians[0]) {
      jacobians[0][2 * j] = -dr_dx;
      jacobians[0][2 * j + 1] = -dr_dx * tau_ * (1.0 + tan_phi * tan_phi);
    }
    if (jacobians[1]) jacobians[1][j] = dr_ds * ds_db;
    if (jacobians[2]) {
      jacobians[2][4 * j] = 1.0;
      jacobians[2][4 * j + 1] = step;
      jacobians[2][4 * j + 2] = ramp_pos;
      jacobians[2][4 * j + 3] = ramp_neg;
    }
  }
  return true;
}

std::optional<StepFit> RefineLineByStepFit(const cv::Mat& image, const Eigen::Vector3d& l0, const Vec2& from,
                                           const Vec2& to, const StepFitOptions& o,
                                           const std::function<bool(const Vec2&)>& usable) {
  const Vec2 n0(l0.x(), l0.y());
  const Vec2 t0(-n0.y(), n0.x());
  // Reference point: the middle of the stretch, on the initial line.
  Vec2 p0 = 0.5 * (from + to);
  p0 -= (n0.dot(p0) + l0.z()) * n0;
  const double half = 0.5 * t0.dot(to - from);
  const double span = std::abs(half);
  std::vector<double> offsets;
  for (double d = -o.half_width_px; d <= o.half_width_px + 1e-9; d += o.sample_step_px) offsets.push_back(d);
  double line[2] = {0.0, 0.0};
  double blur[1] = {o.initial_blur_px};
  std::vector<std::array<double, 4>> profiles;
  std::vector<double> taus;
  std::vector<std::vector<double>> samples;
  for (double tau = -span; tau <= span; tau += o.profile_spacing_px) {
    if (usable && !usable(p0 + tau * t0)) continue;
    std::vector<double> I;
    bool ok = true;
    for (double d : offsets) {
      const Vec2 q = p0 + tau * t0 + d * n0;
      const double v = Bilinear(image, q.x(), q.y());
      if (std::isnan(v)) { ok = false; break; }
      I.push_back(v);
    }
    if (!ok) continue;
    taus.push_back(tau);
    samples.push_back(std::move(I));
  }
  if (samples.size() < 10) return std::nullopt;
  profiles.resize(samples.size());
  ceres::Problem problem;
  for (size_t k = 0; k < samples.size(); ++k) {
    const auto& I = samples[k];
    const double lo = I.front(), hi = I.back();
    profiles[k] = {0.5 * (lo + hi), 0.5 * (hi - lo), 0.0, 0.0};
    problem.AddResidualBlock(new ProfileCost(offsets, I, taus[k]), new ceres::HuberLoss(o.huber_scale), line, blur,
                             profiles[k].data());
  }
  ceres::Solver::Options so;
  so.linear_solver_type = ceres::SPARSE_SCHUR;
  so.max_num_iterations = 30;
  so.num_threads = 1;
  ceres::Solver::Summary summary;
  ceres::Solve(so, &problem, &summary);
  if (summary.termination_type == ceres::FAILURE || !std::isfinite(line[0]) || std::abs(line[0]) > o.half_width_px)
    return std::nullopt;
  StepFit fit;
  // Back to (a, b, c): rotate the normal by phi, through p0 + delta n0.
  const double c = std::cos(line[1]), s = std::sin(line[1]);
  const Vec2 n = c * n0 - s * t0;  // the edge e = delta + tau tan(phi) along n0 has this normal
  const Vec2 p = p0 + line[0] * n0;
  fit.line = Eigen::Vector3d(n.x(), n.y(), -n.dot(p));
  fit.blur_px = std::abs(blur[0]);
  fit.profiles = static_cast<int>(samples.size());
  fit.rms_grey = std::sqrt(2.0 * summary.final_cost / static_cast<double>(samples.size() * offsets.size()));
  return fit;
}

}  // namespace sgcal
