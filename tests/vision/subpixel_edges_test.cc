#include "vision/subpixel_edges.h"

#include <cmath>
#include <cstdio>

#include <gtest/gtest.h>

#include "vision/line_fit.h"

namespace sgcal {
namespace {

// A straight step edge u = u0 + slope (v - cy), blurred by a Gaussian PSF of
// `blur` px, integrated over each pixel box (exact: the box-integral of an
// erf step), dark 40 / bright 200 on the right.
cv::Mat StepImage(double u0, double slope, double blur, int W = 200, int H = 160) {
  cv::Mat img(H, W, CV_32F);
  auto F = [&](double x) {  // integral of Phi(x / blur)
    const double s = blur;
    return x * 0.5 * std::erfc(-x / (s * std::sqrt(2.0))) + s / std::sqrt(2 * M_PI) * std::exp(-x * x / (2 * s * s));
  };
  for (int v = 0; v < H; ++v)
    for (int u = 0; u < W; ++u) {
      const double edge = u0 + slope * (v - H / 2.0);
      // Mean over the pixel box of the step along u (slope's effect within a row neglected: < 1e-4 px here).
      const double frac = F(u + 0.5 - edge) - F(u - 0.5 - edge);
      img.at<float>(v, u) = static_cast<float>(40.0 + 160.0 * frac);
    }
  return img;
}

TEST(SubpixelEdgesTest, DevernayLocatesABlurredStepToAFewHundredthsOfAPixel) {
  for (const double u0 : {100.0, 100.25, 100.5, 100.8}) {
    const cv::Mat img = StepImage(u0, 0.05, 1.0);
    EdgeOptions o;
    const auto points = DetectEdges(img, o);
    std::vector<Vec2> on_edge;
    double worst = 0.0, mean = 0.0;
    for (const EdgePoint& p : points) {
      if (p.p_px.y() < 10 || p.p_px.y() > 150) continue;
      const double edge = u0 + 0.05 * (p.p_px.y() - 80.0);
      const double err = (p.p_px.x() - edge) / std::sqrt(1 + 0.05 * 0.05);
      worst = std::max(worst, std::abs(err));
      mean += err;
      on_edge.push_back(p.p_px);
      EXPECT_GT(p.gradient.x(), 0.99);  // towards the bright side
    }
    ASSERT_GT(on_edge.size(), 130u);
    mean /= static_cast<double>(on_edge.size());
    std::printf("[ figures  ] step at u0 = %.2f: %zu points, mean offset %.4f px, worst %.4f px\n", u0, on_edge.size(),
                mean, worst);
    // The parabola's bias on a sampled Gaussian profile is periodic in the sub-pixel phase,
    // 0.019 px at most here; along a slanted line it averages out (mean < 1e-4 px measured).
    EXPECT_LT(worst, 0.05);
    EXPECT_LT(std::abs(mean), 0.02);
  }
}

// A dim edge (8 grey levels of contrast) in seeded Gaussian noise of sigma 1:
// the fixed thresholds (5 / 15 grey levels per px on |g|) see nothing, the
// noise-adaptive ones (3 / 8 sigma_g) find it, and pure noise stays quiet.
TEST(SubpixelEdgesTest, NoiseAdaptiveThresholdsFindADimEdgeAndIgnoreNoise) {
  cv::Mat img = StepImage(100.3, 0.05, 1.0);
  img = 40.0f + (img - 40.0f) * (8.0f / 160.0f);
  cv::Mat noise(img.size(), CV_32F);
  cv::RNG rng(7);
  rng.fill(noise, cv::RNG::NORMAL, 0.0, 1.0);
  const cv::Mat noisy = img + noise;
  auto on_edge = [](const std::vector<EdgePoint>& points) {
    int n = 0;
    for (const EdgePoint& p : points) n += std::abs(p.p_px.x() - (100.3 + 0.05 * (p.p_px.y() - 80.0))) < 1.0;
    return n;
  };
  EdgeOptions fixed;
  fixed.adaptive = false;
  EXPECT_LT(on_edge(DetectEdges(noisy, fixed)), 10);
  const EdgeOptions adaptive_options;  // the default
  EdgeStats stats;
  const auto adaptive = DetectEdges(noisy, adaptive_options, &stats);
  std::printf("[ figures  ] dim edge (8 grey levels, noise 1): image noise estimate %.3f, gradient noise %.3f, "
              "thresholds %.2f / %.2f, %d of 160 rows found, %zu points in all\n",
              stats.image_noise, stats.gradient_noise, stats.low_threshold, stats.high_threshold, on_edge(adaptive),
              adaptive.size());
  EXPECT_NEAR(stats.image_noise, 1.0, 0.1);  // the median-Immerkaer estimate of the sigma we added
  EXPECT_GT(on_edge(adaptive), 140);
  EXPECT_LT(static_cast<int>(adaptive.size()) - on_edge(adaptive), 40);  // few noise edges
  // Noise alone: nothing passes 8 sigma_g.
  EXPECT_LT(DetectEdges(40.0f + noise, adaptive_options).size(), 10u);
}

TEST(SubpixelEdgesTest, PixelModeKeepsPixelCentres) {
  const cv::Mat img = StepImage(100.3, 0.0, 1.0);
  EdgeOptions o;
  o.subpixel = false;
  for (const EdgePoint& p : DetectEdges(img, o)) {
    EXPECT_EQ(p.p_px.x(), std::round(p.p_px.x()));
    EXPECT_EQ(p.p_px.y(), std::round(p.p_px.y()));
  }
}

}  // namespace
}  // namespace sgcal
