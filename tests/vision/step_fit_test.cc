// The step fit's analytic derivatives against automatic differentiation of
// the same model (the templated reference below), at seeded random
// parameters; and the fit recovering a known line from a synthetic image.
#include "vision/step_fit.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <functional>
#include <limits>
#include <memory>
#include <optional>
#include <string>
#include <vector>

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

// The model's tabulated erf against std::erf, on a grid finer than its nodes and beyond its range.
TEST(StepFitTest, TabulatedErfIsStdErfTo3e12) {
  double worst = 0.0;
  for (double x = -8.0; x <= 8.0; x += 1.0 / 1024.0 + 1e-7) worst = std::max(worst, std::abs(StepFitErf(x) - std::erf(x)));
  std::printf("[ figures  ] tabulated erf: worst |error| %.2e on [-8, 8]\n", worst);
  EXPECT_LT(worst, 3e-12);
  EXPECT_EQ(StepFitErf(-7.0), -1.0);
  EXPECT_EQ(StepFitErf(7.0), 1.0);
  EXPECT_EQ(StepFitErf(0.0), 0.0);
  EXPECT_TRUE(std::isnan(StepFitErf(std::nan(""))));
}

// Evenly spaced offsets (the Gaussian by recurrence, where s >= 0.1) and uneven ones (exp() per sample).
class StepFitDerivatives : public ::testing::TestWithParam<bool> {};

TEST_P(StepFitDerivatives, AnalyticDerivativesMatchAutomaticDifferentiation) {
  std::vector<double> d;
  for (double x = -4.0; x <= 4.0 + 1e-9; x += 0.5) d.push_back(x);
  if (!GetParam()) d.back() += 0.1;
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

INSTANTIATE_TEST_SUITE_P(Offsets, StepFitDerivatives, ::testing::Values(true, false),
                         [](const ::testing::TestParamInfo<bool>& p) { return p.param ? "Even" : "Uneven"; });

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

// Seeded noisy edges (0.5 grey level rms) of a leg (100 grey levels) on a dark
// background (60), where over 35 % of the stretch the background next to the
// outline is a strip nearly as bright as the leg (96), ending at a second edge
// 1.2-2.2 px outside the outline and slightly tilted against it: the checker
// floor beside the default run's worst outlines (docs/vision.md). The joint
// fit alone lets the strip's edge pull the line (measured 0.140 px at worst
// from the truth); with the profile-consistency step (sd 2.5) most of
// those profiles are left out and the pull is under a third of that (measured
// 0.046 px; the same edges without the strip: 0.016 px). Each image is also
// drawn without the strip (the same noise) for that reference.
TEST(StepFitTest, AParallelEdgeBesideTheOutlineIsLeftOut) {
  double worst = 0.0, worst_without = 0.0, worst_reference = 0.0, worst_truth = 0.0, worst_truth_without = 0.0;
  int rejected = 0;
  for (std::uint64_t seed = 1; seed <= 6; ++seed) {
    Rng rng(seed, 91);
    const double angle = rng.Uniform(-0.6, 0.6), sigma = rng.Uniform(0.6, 1.2);
    const double gap = rng.Uniform(1.2, 2.2), tilt = rng.Uniform(-0.02, 0.02), from = rng.Uniform(-45.0, 10.0);
    const Vec2 c(100.0 + rng.Uniform(-0.5, 0.5), 80.0 + rng.Uniform(-0.5, 0.5));
    const Vec2 n(std::cos(angle), std::sin(angle)), t(-n.y(), n.x());
    const Eigen::Vector3d truth(n.x(), n.y(), -n.dot(c));
    cv::Mat img(160, 200, CV_32F), clean(160, 200, CV_32F);
    for (int v = 0; v < img.rows; ++v)
      for (int u = 0; u < img.cols; ++u) {
        const Vec2 p(u, v);
        const double x = n.dot(p - c), tau = t.dot(p - c), noise = 0.5 * rng.Normal();
        auto Phi = [&](double z) { return 0.5 * (1.0 + std::erf(z / (M_SQRT2 * sigma))); };
        double value = 60.0 + 40.0 * Phi(x);
        clean.at<float>(v, u) = static_cast<float>(value + noise);
        if (tau >= from && tau <= from + 35.0) {
          const double x2 = -gap + tilt * (tau - from);  // the strip's far edge
          value = 60.0 + 36.0 * Phi(x - x2) + 4.0 * Phi(x);
        }
        img.at<float>(v, u) = static_cast<float>(value + noise);
      }
    const double a2 = angle + 0.01;
    const Vec2 n2(std::cos(a2), std::sin(a2));
    const Eigen::Vector3d start(n2.x(), n2.y(), -n2.dot(c + Vec2(0.3, 0.0)));
    const StepFitOptions all_kept;  // the default
    StepFitOptions consistent;
    consistent.profile_consistency_sd = 2.5;
    const auto fit = RefineLineByStepFit(img, start, c - 50.0 * t, c + 50.0 * t, consistent);
    const auto fit_all = RefineLineByStepFit(img, start, c - 50.0 * t, c + 50.0 * t, all_kept);
    const auto reference = RefineLineByStepFit(clean, start, c - 50.0 * t, c + 50.0 * t, all_kept);
    ASSERT_TRUE(fit.has_value() && fit_all.has_value() && reference.has_value()) << "seed " << seed;
    EXPECT_EQ(fit_all->rejected_profiles, 0);
    rejected += fit->rejected_profiles;
    for (const double s : {-40.0, 0.0, 40.0}) {  // signed distance of the fitted lines from the truth
      auto distance = [&](const Eigen::Vector3d& l) {
        const Vec2 m(l.x(), l.y());
        const Vec2 q = c + s * t - (m.dot(c + s * t) + l.z()) * m;
        return truth.x() * q.x() + truth.y() * q.y() + truth.z();
      };
      const double d_ref = distance(reference->line);
      worst_reference = std::max(worst_reference, std::abs(d_ref));
      worst = std::max(worst, std::abs(distance(fit->line) - d_ref));
      worst_without = std::max(worst_without, std::abs(distance(fit_all->line) - d_ref));
      EXPECT_LT(std::abs(distance(fit->line)), 0.06) << "seed " << seed << " at " << s;
      worst_truth = std::max(worst_truth, std::abs(distance(fit->line)));
      worst_truth_without = std::max(worst_truth_without, std::abs(distance(fit_all->line)));
    }
  }
  std::printf("[ figures  ] step fit, 6 noisy edges with a parallel edge 1.2-2.2 px outside over 35 %% of the stretch: "
              "at most %.4f px from the truth (%d profiles left out), %.4f px with every profile kept; %.4f and %.4f px "
              "from the same edge's fit without the strip (itself %.4f px from the truth)\n", worst_truth, rejected,
              worst_truth_without, worst, worst_without, worst_reference);
  EXPECT_LT(worst_truth, worst_truth_without / 2.5);
  EXPECT_LT(worst, worst_without / 2.0);
}

// The square-root ramp on the leg's side (inside = +-1): the value at the edge
// is E[sqrt(max(-T, 0))] = 2^(-1/4) Gamma(3/4) / sqrt(2 pi) for a unit blur,
// elsewhere E[sqrt(max(x - T, 0))] by quadrature, and the analytic Jacobians
// match central differences at seeded random parameters.
TEST(StepFitTest, SquareRootRampValuesAndDerivatives) {
  auto residual = [](const std::vector<double>& d, int inside, double e, double s, const double* p) {
    const ProfileCost cost(d, std::vector<double>(d.size(), 0.0), 0.0, inside);
    double line[2] = {e, 0.0}, blur[1] = {s - 1e-3};
    const double* params[3] = {line, blur, p};
    std::vector<double> r(d.size());
    EXPECT_TRUE(cost.Evaluate(params, r.data(), nullptr));
    return r;
  };
  const double ramp_only_pos[4] = {0.0, 0.0, 1.0, 0.0}, ramp_only_neg[4] = {0.0, 0.0, 0.0, 1.0};
  const double g0 = std::pow(2.0, -0.25) * std::tgamma(0.75) / std::sqrt(2.0 * M_PI);
  EXPECT_NEAR(residual({0.0}, +1, 0.0, 1.0, ramp_only_pos)[0], g0, 1e-7);
  EXPECT_NEAR(residual({0.0}, -1, 0.0, 1.0, ramp_only_neg)[0], g0, 1e-7);
  EXPECT_NEAR(residual({0.0}, +1, 0.0, 0.64, ramp_only_pos)[0], 0.8 * g0, 1e-7);  // sqrt(s) g(x / s)
  // Against E[sqrt(max(x - T, 0))] by direct quadrature (the table below 16, the asymptotic series beyond).
  for (double x : {-1.5, 3.0, 6.0, 12.0, 15.99, 16.01, 30.0}) {
    double expected = 0.0;
    const double dt = 1e-5;
    for (double t = -12.0; t < std::min(x, 12.0); t += dt)
      expected += std::sqrt(x - t) * 0.3989422804014327 * std::exp(-0.5 * t * t) * dt;
    EXPECT_NEAR(residual({x}, +1, 0.0, 1.0, ramp_only_pos)[0], expected, 2e-6) << x;
  }
  EXPECT_NEAR(residual({-6.0}, +1, 0.0, 1.0, ramp_only_pos)[0], 0.0, 1e-8);  // nothing on the background side
  EXPECT_NEAR(residual({6.0}, -1, 0.0, 1.0, ramp_only_neg)[0], 0.0, 1e-8);

  std::vector<double> d;
  for (double x = -4.0; x <= 4.0 + 1e-9; x += 0.5) d.push_back(x);
  for (std::uint64_t seed = 1; seed <= 30; ++seed) {
    Rng rng(seed, 9);
    std::vector<double> I(d.size());
    for (double& v : I) v = rng.Uniform(0.0, 255.0);
    const int inside = seed % 2 ? 1 : -1;
    const double tau = rng.Uniform(-60.0, 60.0);
    double x[7] = {rng.Uniform(-2.0, 2.0), rng.Uniform(-0.2, 0.2), rng.Uniform(0.3, 2.0),
                   rng.Uniform(0, 200),     rng.Uniform(-80, 80),  rng.Uniform(-10, 10), rng.Uniform(-10, 10)};
    const ProfileCost cost(d, I, tau, inside);
    auto eval = [&](const double* v, double* r, double** jac) {
      const double* params[3] = {v, v + 2, v + 3};
      return cost.Evaluate(params, r, jac);
    };
    std::vector<double> r(d.size()), j0(2 * d.size()), j1(d.size()), j2(4 * d.size());
    double* jac[3] = {j0.data(), j1.data(), j2.data()};
    ASSERT_TRUE(eval(x, r.data(), jac));
    for (int k = 0; k < 7; ++k) {
      double hi[7], lo[7];
      std::copy(x, x + 7, hi);
      std::copy(x, x + 7, lo);
      const double h = 1e-6 * (1.0 + std::abs(x[k]));
      hi[k] += h;
      lo[k] -= h;
      std::vector<double> rh(d.size()), rl(d.size());
      ASSERT_TRUE(eval(hi, rh.data(), nullptr));
      ASSERT_TRUE(eval(lo, rl.data(), nullptr));
      for (size_t j = 0; j < d.size(); ++j) {
        const double numeric = (rh[j] - rl[j]) / (2.0 * h);
        const double analytic = k < 2 ? j0[2 * j + static_cast<size_t>(k)] : k == 2 ? j1[j] : j2[4 * j + static_cast<size_t>(k - 3)];
        EXPECT_NEAR(analytic, numeric, 1e-5 * (1.0 + std::abs(numeric))) << "seed " << seed << " unknown " << k;
      }
    }
  }
}

// A 200x160 image of the straight edge `truth` (normal into the leg: the leg where l(x) > 0) whose profile
// across it is `sharp` (of the signed distance y, px) blurred by a Gaussian of `sigma` px, sampled at pixel
// centres without noise: the blurred profile is tabulated every 0.01 px over [-20, 20] by quadrature.
cv::Mat EdgeImage(const std::function<double(double)>& sharp, double sigma, const Eigen::Vector3d& truth) {
  auto blurred = [&](double y) {
    double sum = 0.0, wsum = 0.0;
    for (double t = -5.0 * sigma; t <= 5.0 * sigma; t += 0.002) {
      const double w = std::exp(-0.5 * t * t / (sigma * sigma));
      sum += w * sharp(y - t);
      wsum += w;
    }
    return sum / wsum;
  };
  std::vector<double> table;
  for (double y = -20.0; y <= 20.0 + 1e-9; y += 0.01) table.push_back(blurred(y));
  cv::Mat img(160, 200, CV_32F);
  for (int v = 0; v < img.rows; ++v)
    for (int u = 0; u < img.cols; ++u) {
      const double y = std::clamp(truth.x() * u + truth.y() * v + truth.z(), -19.99, 19.99);
      const double f = (y + 20.0) / 0.01;
      const auto i = static_cast<size_t>(f);
      img.at<float>(v, u) = static_cast<float>(table[i] + (f - static_cast<double>(i)) * (table[i + 1] - table[i]));
    }
  return img;
}

// The largest distance from the line `truth` of the fitted line's points 40 px either side of c and at c
// (1e9 when there is no fit: a failure).
double WorstOffsetPx(const std::optional<StepFit>& fit, const Eigen::Vector3d& truth, const Vec2& c) {
  EXPECT_TRUE(fit.has_value());
  if (!fit) return 1e9;
  const Vec2 t(-truth.y(), truth.x());
  double worst = 0.0;
  for (const double s : {-40.0, 0.0, 40.0}) {
    const Vec2 n(fit->line.x(), fit->line.y());
    const Vec2 q = c + s * t - (n.dot(c + s * t) + fit->line.z()) * n;
    worst = std::max(worst, std::abs(truth.x() * q.x() + truth.y() * q.y() + truth.z()));
  }
  return worst;
}

// The edge of a cylinder's image: inside, a shading that depends on the
// normal, I = 40 + 90 mu - 30 mu^2 with mu = n.v = sqrt(2 y / r - (y / r)^2)
// (y px from the silhouette, r = 12 px), on a flat background of 120 (the
// leg darker than its surround at the rim, brighter in the middle, as metal
// legs are), blurred by a Gaussian (sigma 0.7 px) and sampled at pixel
// centres, without noise. Told which side the leg is on, the fit with the
// square-root ramp has half the bias of the linear ramps (measured 0.062 vs
// 0.134 px): the leading sqrt(y) of mu is modelled, its next term (mu^2, linear
// in y) no longer, as the leg's side has no linear ramp then.
TEST(StepFitTest, CylinderEdgeIsFoundWithTheSquareRootRamp) {
  const double r = 12.0, sigma = 0.7;
  auto sharp = [r](double y) {  // y > 0 inside the leg
    if (y <= 0.0) return 120.0;
    if (y >= r) y = r;
    const double mu = std::sqrt(2.0 * y / r - (y / r) * (y / r));
    return 40.0 + 90.0 * mu - 30.0 * mu * mu;
  };
  for (const double angle : {0.2, -0.45}) {
    const Vec2 c(100.3, 80.6);
    // Line normal n along +y into the leg: the leg at l(x) > 0.
    const Eigen::Vector3d truth(std::cos(angle), std::sin(angle), -(std::cos(angle) * c.x() + std::sin(angle) * c.y()));
    const cv::Mat img = EdgeImage(sharp, sigma, truth);
    const Vec2 t(-truth.y(), truth.x());
    const Eigen::Vector3d start(truth.x(), truth.y(), truth.z() + 0.4);
    StepFitOptions square_root;
    square_root.square_root_ramp = true;
    const double with_sqrt =
        WorstOffsetPx(RefineLineByStepFit(img, start, c - 50.0 * t, c + 50.0 * t, square_root, {}, +1), truth, c);
    const double linear = WorstOffsetPx(RefineLineByStepFit(img, start, c - 50.0 * t, c + 50.0 * t), truth, c);
    std::printf("angle %.2f: square-root ramp %.4f px, linear ramps %.4f px from the silhouette\n", angle, with_sqrt,
                linear);
    EXPECT_LT(with_sqrt, 0.5 * linear);
  }
}

// A polished leg's outline as path-traced images show it (docs/vision.md): at
// its silhouette the leg mirrors, at grazing incidence and Fresnel-weighted,
// about what lies beyond it, so just inside the edge it is nearly as bright as
// the background (120 against 150 at the edge), and it darkens to its own
// level (40) over the next 2-3 px (exponentially, 1.2 px). Blurred (sigma
// 0.6 px), sampled at pixel centres, no noise. One linear ramp over 4 px
// inside cannot follow that and draws the edge inwards (measured 0.420 px);
// with the profiles stopping 2 px inside (inside_half_width_px) the bias is
// a third smaller (measured 0.274 px; asserted below 0.75x). On the model's
// own shape (a blurred step with linear ramps) both stay on the line (measured
// at most 0.0022 px).
// The unblurred intensity at signed distance y from the silhouette (y > 0 inside the leg): a grazing reflection
// (as bright as the background at the edge, darkening over 2-3 px) or the step model's own linear ramps.
double LegEdgeIntensity(bool grazing, double y) {
  if (y <= 0.0) return 150.0 - 2.0 * y;
  return grazing ? 40.0 + 80.0 * std::exp(-y / 1.2) : 70.0 + 6.0 * y;
}

TEST(StepFitTest, AShorterReachIntoTheLegFollowsAGrazingReflection) {
  const double sigma = 0.6;
  for (const bool grazing : {true, false}) {
    auto sharp = [grazing](double y) { return LegEdgeIntensity(grazing, y); };
    for (const double angle : {0.35, -1.2}) {
      const Vec2 c(100.3, 80.6);
      const Eigen::Vector3d truth(std::cos(angle), std::sin(angle), -(std::cos(angle) * c.x() + std::sin(angle) * c.y()));
      const cv::Mat img = EdgeImage(sharp, sigma, truth);
      const Vec2 t(-truth.y(), truth.x());
      const Eigen::Vector3d start(truth.x(), truth.y(), truth.z() - 0.3);
      StepFitOptions short_reach;
      short_reach.inside_half_width_px = 2.0;
      const double full = WorstOffsetPx(RefineLineByStepFit(img, start, c - 50.0 * t, c + 50.0 * t, {}, {}, +1), truth, c);
      const double reach2 =
          WorstOffsetPx(RefineLineByStepFit(img, start, c - 50.0 * t, c + 50.0 * t, short_reach, {}, +1), truth, c);
      std::printf("%s, angle %.2f: reach 4 px %.4f px, reach 2 px %.4f px from the silhouette\n",
                  grazing ? "grazing reflection" : "linear ramps", angle, full, reach2);
      if (grazing) {
        EXPECT_LT(reach2, 0.75 * full);
      } else {
        EXPECT_LT(full, 0.005);
        EXPECT_LT(reach2, 0.005);
      }
    }
  }
}

// A warm start (the detector's second fit for its reach error, leg_detector.h) reaches the minimum the cold fit
// from the same initial line reaches: started at the solution of a fit with the same options it stays there,
// and started at the 4-px reach's solution a 3-px reach lands where the 3-px fit alone does, on the grazing
// reflection (whose two reaches give edges 0.06 px apart) and on the model's own linear ramps (0.0005 px).
TEST(StepFitTest, AWarmStartReachesTheColdFitsMinimum) {
  const double sigma = 0.6;
  for (const bool grazing : {true, false}) {
    auto sharp = [grazing](double y) { return LegEdgeIntensity(grazing, y); };
    const double angle = 0.35;
    const Vec2 c(100.3, 80.6);
    const Eigen::Vector3d truth(std::cos(angle), std::sin(angle), -(std::cos(angle) * c.x() + std::sin(angle) * c.y()));
    const cv::Mat img = EdgeImage(sharp, sigma, truth);
    const Vec2 t(-truth.y(), truth.x());
    const Vec2 from = c - 50.0 * t, to = c + 50.0 * t;
    const Eigen::Vector3d start(truth.x(), truth.y(), truth.z() - 0.3);
    StepFitOptions reach3;
    reach3.inside_half_width_px = 3.0;
    const auto full = RefineLineByStepFit(img, start, from, to, {}, {}, +1);
    const auto cold3 = RefineLineByStepFit(img, start, from, to, reach3, {}, +1);
    ASSERT_TRUE(full && cold3);
    const auto again = RefineLineByStepFit(img, start, from, to, {}, {}, +1, &*full);
    const auto warm3 = RefineLineByStepFit(img, start, from, to, reach3, {}, +1, &*full);
    ASSERT_TRUE(again && warm3);
    ASSERT_EQ(full->profile_taus.size(), full->profile_unknowns.size());
    EXPECT_EQ(static_cast<int>(full->profile_taus.size()), full->profiles);
    // Distance between two lines at the stretch's ends.
    auto apart = [&](const Eigen::Vector3d& a, const Eigen::Vector3d& b) {
      double worst = 0.0;
      for (const Vec2& q : {from, to}) worst = std::max(worst, std::abs((a - b).dot(Eigen::Vector3d(q.x(), q.y(), 1.0))));
      return worst;
    };
    std::printf("%s: reach 4 vs 3 px %.4f px apart; warm vs cold: %.2g px (same options), %.2g px (reach 3)\n",
                grazing ? "grazing reflection" : "linear ramps", apart(full->line, cold3->line),
                apart(full->line, again->line), apart(cold3->line, warm3->line));
    // Within what the solver's function tolerance (1e-6 of the cost) leaves: measured 6e-6 px at most.
    EXPECT_LT(apart(full->line, again->line), 1e-4);
    EXPECT_LT(apart(cold3->line, warm3->line), 1e-4);
    if (grazing) {
      EXPECT_GT(apart(full->line, cold3->line), 0.05);  // the move the reach error reports
    }
  }
}

// Each field out of its range is refused with its name, what was expected and what was given; the defaults and
// the documented reaches pass.
TEST(StepFitTest, OptionsValidateNamesTheField) {
  EXPECT_EQ(StepFitOptions{}.Validate(), "");
  for (const double reach : {0.0, 1.0, 2.5, 4.0}) {
    StepFitOptions o;
    o.inside_half_width_px = reach;
    EXPECT_EQ(o.Validate(), "") << reach;
  }
  struct Case {
    std::function<void(StepFitOptions*)> set;
    std::string message;
  };
  const std::vector<Case> cases = {
      {[](StepFitOptions* o) { o->half_width_px = 0.0; }, "half_width_px: expected in (0, 100], got 0"},
      {[](StepFitOptions* o) { o->half_width_px = 101.0; }, "half_width_px: expected in (0, 100], got 101"},
      {[](StepFitOptions* o) { o->inside_half_width_px = 0.5; }, "inside_half_width_px: expected 0 or in [1, 4] (half_width_px), got 0.5"},
      {[](StepFitOptions* o) { o->inside_half_width_px = 4.5; }, "inside_half_width_px: expected 0 or in [1, 4] (half_width_px), got 4.5"},
      {[](StepFitOptions* o) { o->inside_half_width_px = std::nan(""); }, "inside_half_width_px: expected 0 or in [1, 4]"},
      {[](StepFitOptions* o) { o->sample_step_px = 0.0; }, "sample_step_px: expected in [0.01, 4] (half_width_px), got 0"},
      {[](StepFitOptions* o) { o->sample_step_px = 1e-12; }, "sample_step_px: expected in [0.01, 4] (half_width_px), got 1e-12"},
      {[](StepFitOptions* o) { o->profile_spacing_px = -1.0; }, "profile_spacing_px: expected in [0.1, 1000], got -1"},
      {[](StepFitOptions* o) { o->profile_spacing_px = 1e-9; }, "profile_spacing_px: expected in [0.1, 1000], got 1e-09"},
      {[](StepFitOptions* o) { o->huber_scale = 0.0; }, "huber_scale: expected > 0, got 0"},
      {[](StepFitOptions* o) { o->initial_blur_px = 0.0; }, "initial_blur_px: expected finite and > 0, got 0"},
      {[](StepFitOptions* o) { o->initial_blur_px = std::numeric_limits<double>::infinity(); }, "initial_blur_px: expected finite and > 0, got inf"},
      {[](StepFitOptions* o) { o->profile_consistency_sd = -1.0; }, "profile_consistency_sd: expected in [0, 1000], got -1"},
      {[](StepFitOptions* o) { o->profile_consistency_rounds = 101; }, "profile_consistency_rounds: expected in [0, 100], got 101"},
      {[](StepFitOptions* o) { o->tolerance_px = 0.0; }, "tolerance_px: expected in (0, 0.1], got 0"},
      {[](StepFitOptions* o) { o->tolerance_px = 0.5; }, "tolerance_px: expected in (0, 0.1], got 0.5"},
  };
  for (const Case& c : cases) {
    StepFitOptions o;
    c.set(&o);
    EXPECT_TRUE(o.Validate().starts_with(c.message)) << "expected '" << c.message << "', got '" << o.Validate() << "'";
  }
}

}  // namespace
}  // namespace sgcal
