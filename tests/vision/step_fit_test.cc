// The step fit's analytic derivatives against automatic differentiation of
// the same model (the templated reference below), at seeded random
// parameters; and the fit recovering a known line from a synthetic image.
#include "vision/step_fit.h"

#include <cmath>
#include <cstdio>
#include <memory>

#include <ceres/ceres.h>
#include <gtest/gtest.h>

#include "scenes/random.h"

namespace sgcal {
namespace {

// vision/step_fit.h's model, written once more for automatic differentiation.
struct ReferenceProfile {
  std::vector<double> d, I;
  double tau = 0.0;
  template <typename T>
  bool operator()(const T* line, const T* blur, const T* p, T* r) const {
    const T e = line[0] + T(tau) * ceres::tan(line[1]);
    const T s = ceres::abs(blur[0]) + T(1e-3);
    for (size_t j = 0; j < d.size(); ++j) {
      const T x = T(d[j]) - e, z = x / s;
      const T Phi = T(0.5) * (T(1.0) + ceres::erf(z / T(M_SQRT2)));
      const T phi = T(0.3989422804014327) * ceres::exp(T(-0.5) * z * z);
      r[j] = p[0] + p[1] * ceres::erf(x / (T(M_SQRT2) * s)) + p[2] * (x * Phi + s * phi) +
             p[3] * (-x * (T(1.0) - Phi) + s * phi) - T(I[j]);
    }
    return true;
  }
};

TEST(StepFitTest, AnalyticDerivativesMatchAutomaticDifferentiation) {
  std::vector<double> d;
  for (double x = -4.0; x <= 4.0 + 1e-9; x += 0.5) d.push_back(x);
  const int n = static_cast<int>(d.size());
  for (std::uint64_t seed = 1; seed <= 50; ++seed) {
    Rng rng(seed, 7);
    std::vector<double> I(d.size());
    for (double& v : I) v = rng.Uniform(0.0, 255.0);
    const double tau = rng.Uniform(-60.0, 60.0);
    double line[2] = {rng.Uniform(-2.0, 2.0), rng.Uniform(-0.2, 0.2)};
    double blur[1] = {rng.Uniform(-2.0, 2.0)};  // both signs: s = |b| + 0.001
    double profile[4] = {rng.Uniform(0, 200), rng.Uniform(-80, 80), rng.Uniform(-10, 10), rng.Uniform(-10, 10)};
    const double* params[3] = {line, blur, profile};
    const ProfileCost analytic(d, I, tau);
    ceres::AutoDiffCostFunction<ReferenceProfile, ceres::DYNAMIC, 2, 1, 4> automatic(new ReferenceProfile{d, I, tau}, n);
    std::vector<double> ra(d.size()), rb(d.size()), ja0(2 * d.size()), ja1(d.size()), ja2(4 * d.size()),
        jb0(2 * d.size()), jb1(d.size()), jb2(4 * d.size());
    double* ja[3] = {ja0.data(), ja1.data(), ja2.data()};
    double* jb[3] = {jb0.data(), jb1.data(), jb2.data()};
    ASSERT_TRUE(analytic.Evaluate(params, ra.data(), ja));
    ASSERT_TRUE(automatic.Evaluate(params, rb.data(), jb));
    for (size_t j = 0; j < d.size(); ++j) EXPECT_NEAR(ra[j], rb[j], 1e-9 * (1.0 + std::abs(rb[j]))) << "seed " << seed;
    const std::vector<double>* A[3] = {&ja0, &ja1, &ja2};
    const std::vector<double>* B[3] = {&jb0, &jb1, &jb2};
    for (int b = 0; b < 3; ++b)
      for (size_t i = 0; i < A[b]->size(); ++i)
        EXPECT_NEAR((*A[b])[i], (*B[b])[i], 1e-9 * (1.0 + std::abs((*B[b])[i]))) << "seed " << seed << " block " << b;
  }
}

// An image of a blurred edge along a known line, sampled at pixel centres:
// the fit starts 0.7 px and 10 mrad off and ends on the line.
TEST(StepFitTest, RecoversALineFromASyntheticBlurredEdge) {
  const double angle = 0.3, sigma = 0.9;
  const Eigen::Vector3d truth(std::cos(angle), std::sin(angle), -(std::cos(angle) * 100.0 + std::sin(angle) * 80.0));
  cv::Mat img(160, 200, CV_32F);
  for (int v = 0; v < img.rows; ++v)
    for (int u = 0; u < img.cols; ++u) {
      const double x = truth.x() * u + truth.y() * v + truth.z();
      img.at<float>(v, u) = static_cast<float>(60.0 + 50.0 * std::erf(x / (M_SQRT2 * sigma)));
    }
  const double a2 = angle + 0.01;
  const Eigen::Vector3d start(std::cos(a2), std::sin(a2), -(std::cos(a2) * 100.7 + std::sin(a2) * 80.0));
  const Vec2 t(-truth.y(), truth.x()), c(100.0, 80.0);
  const auto fit = RefineLineByStepFit(img, start, c - 50.0 * t, c + 50.0 * t);
  ASSERT_TRUE(fit.has_value());
  for (const double s : {-40.0, 0.0, 40.0}) {  // distance of points of the fitted line from the true one
    const Vec2 n(fit->line.x(), fit->line.y());
    const Vec2 q = c + s * t - (n.dot(c + s * t) + fit->line.z()) * n;
    EXPECT_NEAR(truth.x() * q.x() + truth.y() * q.y() + truth.z(), 0.0, 0.01) << "at " << s;
  }
  EXPECT_NEAR(fit->blur_px, sigma, 0.15);
}

// Seeded noisy edges (1 grey level rms on a contrast of 100, random angle and
// blur), each fitted twice: as is, and with a bright blob (+80 grey levels)
// over 15 % of the stretch across the edge. The clean fit is within the
// noise-limited spread of the truth (measured 0.014 px worst); the Huber loss
// on each profile's residual norm, which weights the blob's profiles down as a
// whole, keeps the blob's pull on the line under 0.03 px and under half of
// what plain least squares gives (measured 0.021 against 0.076 px).
TEST(StepFitTest, NoisyEdgeWithClutterStaysOnTheLine) {
  double worst_clean = 0.0, worst_shift = 0.0, worst_shift_ls = 0.0;
  for (std::uint64_t seed = 1; seed <= 6; ++seed) {
    Rng rng(seed, 77);
    const double angle = rng.Uniform(-0.6, 0.6), sigma = rng.Uniform(0.6, 1.2);
    const Vec2 c(100.0 + rng.Uniform(-0.5, 0.5), 80.0 + rng.Uniform(-0.5, 0.5));
    const Eigen::Vector3d truth(std::cos(angle), std::sin(angle), -(std::cos(angle) * c.x() + std::sin(angle) * c.y()));
    const Vec2 t(-truth.y(), truth.x()), blob = c + 30.0 * t + 2.0 * Vec2(truth.x(), truth.y());
    cv::Mat clean(160, 200, CV_32F), cluttered(160, 200, CV_32F);
    for (int v = 0; v < clean.rows; ++v)
      for (int u = 0; u < clean.cols; ++u) {
        const double x = truth.x() * u + truth.y() * v + truth.z();
        const double value = 60.0 + 50.0 * std::erf(x / (M_SQRT2 * sigma)) + rng.Normal();
        clean.at<float>(v, u) = static_cast<float>(value);
        cluttered.at<float>(v, u) = static_cast<float>(value + ((Vec2(u, v) - blob).norm() < 7.5 ? 80.0 : 0.0));
      }
    const double a2 = angle + 0.01;
    const Eigen::Vector3d start(std::cos(a2), std::sin(a2), -(std::cos(a2) * (c.x() + 0.5) + std::sin(a2) * c.y()));
    const auto fit = RefineLineByStepFit(clean, start, c - 50.0 * t, c + 50.0 * t);
    const auto fit_cluttered = RefineLineByStepFit(cluttered, start, c - 50.0 * t, c + 50.0 * t);
    StepFitOptions least_squares;
    least_squares.huber_scale = 1e9;
    const auto fit_ls = RefineLineByStepFit(cluttered, start, c - 50.0 * t, c + 50.0 * t, least_squares);
    ASSERT_TRUE(fit.has_value() && fit_cluttered.has_value() && fit_ls.has_value()) << "seed " << seed;
    for (const double s : {-40.0, 0.0, 40.0}) {  // signed distance of the fitted lines from the truth
      auto distance = [&](const Eigen::Vector3d& l) {
        const Vec2 n(l.x(), l.y());
        const Vec2 q = c + s * t - (n.dot(c + s * t) + l.z()) * n;
        return truth.x() * q.x() + truth.y() * q.y() + truth.z();
      };
      const double d_clean = distance(fit->line), d_cluttered = distance(fit_cluttered->line);
      worst_clean = std::max(worst_clean, std::abs(d_clean));
      worst_shift = std::max(worst_shift, std::abs(d_cluttered - d_clean));
      worst_shift_ls = std::max(worst_shift_ls, std::abs(distance(fit_ls->line) - d_clean));
      EXPECT_LT(std::abs(d_clean), 0.05) << "seed " << seed << " at " << s;
      EXPECT_LT(std::abs(d_cluttered - d_clean), 0.03) << "seed " << seed << " at " << s;
    }
  }
  std::printf("[ figures  ] step fit, 6 noisy edges: worst distance from the truth %.4f px; a blob over 15 %% of the "
              "stretch moves the line by at most %.4f px (%.4f px with plain least squares)\n", worst_clean, worst_shift,
              worst_shift_ls);
  EXPECT_LT(worst_shift, 0.5 * worst_shift_ls);
}

}  // namespace
}  // namespace sgcal
