// The step fit's analytic derivatives against automatic differentiation of
// the same model (the templated reference below), at seeded random
// parameters; and the fit recovering a known line from a synthetic image.
#include "vision/step_fit.h"

#include <cmath>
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

}  // namespace
}  // namespace sgcal
