#include "vision/line_fit.h"

#include <cmath>

#include <gtest/gtest.h>

#include "tests/test_util.h"

namespace sgcal {
namespace {

// Points on v = 0.3 u + 12 (normal (0.3, -1)/|.|) with Gaussian noise along the normal.
std::vector<Vec2> NoisyLine(Rng& rng, int n, double sigma, double outlier_fraction, Eigen::Vector3d* truth) {
  const Vec2 nrm = Vec2(0.3, -1.0).normalized();
  *truth = Eigen::Vector3d(nrm.x(), nrm.y(), -nrm.dot(Vec2(0, 12)));
  const Vec2 t(-nrm.y(), nrm.x());
  std::vector<Vec2> p;
  for (int i = 0; i < n; ++i) {
    const double along = -100.0 + 200.0 * (i + 0.5) / n;
    double off = sigma * rng.Normal();
    if (rng.Uniform01() < outlier_fraction) off = rng.Uniform(3.0, 30.0);
    p.push_back(Vec2(0, 12) + along * t + off * nrm);
  }
  return p;
}

double OffsetError(const Eigen::Vector3d& fit, const Eigen::Vector3d& truth) {
  // Signed distance of the true line's point nearest the origin of the fit (at the data centre, u = 0, v = 12).
  const Vec2 c(0, 12);
  const double s = fit.head<2>().dot(truth.head<2>()) < 0 ? -1.0 : 1.0;
  return s * (fit.x() * c.x() + fit.y() * c.y() + fit.z());
}

TEST(LineFitTest, TlsIsUnbiasedAndItsPredictedSigmaIsRight) {
  Rng rng(1, 0);
  const double sigma = 0.1;
  const int n = 200;
  double sum = 0, sum2 = 0, predicted = 0;
  const int trials = 400;
  for (int k = 0; k < trials; ++k) {
    Eigen::Vector3d truth;
    const auto p = NoisyLine(rng, n, sigma, 0.0, &truth);
    const auto fit = FitLine(p);
    ASSERT_TRUE(fit.has_value());
    const double e = OffsetError(fit->line, truth);
    sum += e;
    sum2 += e * e;
    predicted += fit->sigma_offset_px;
    EXPECT_NEAR(fit->rms_px, sigma, 0.25 * sigma);
  }
  const double mean = sum / trials, std = std::sqrt(sum2 / trials - mean * mean);
  // sigma / sqrt(n) = 0.0071 px; the mean of 400 trials is known to 0.00035 px.
  EXPECT_NEAR(mean, 0.0, 5 * sigma / std::sqrt(n) / std::sqrt(trials));
  EXPECT_NEAR(std, sigma / std::sqrt(n), 0.15 * sigma / std::sqrt(n));
  EXPECT_NEAR(predicted / trials, std, 0.15 * std);
}

TEST(LineFitTest, RobustFitIgnoresOutliersThatRuinLeastSquares) {
  Rng rng(2, 0);
  Eigen::Vector3d truth;
  const auto p = NoisyLine(rng, 300, 0.05, 0.2, &truth);
  const auto robust = FitLine(p);
  LineFitOptions ls;
  ls.robust = false;
  const auto plain = FitLine(p, ls);
  ASSERT_TRUE(robust && plain);
  EXPECT_LT(std::abs(OffsetError(robust->line, truth)), 0.02);
  EXPECT_GT(std::abs(OffsetError(plain->line, truth)), 0.5);
  EXPECT_LT(robust->points, 300);
}

TEST(LineFitTest, BaselineLeastSquaresHandlesSteepLines) {
  std::vector<Vec2> p;
  for (int i = 0; i < 50; ++i) p.push_back(Vec2(10.0 + 0.01 * i, i));  // nearly vertical
  LineFitOptions o;
  o.least_squares = true;
  o.robust = false;
  const auto fit = FitLine(p, o);
  ASSERT_TRUE(fit.has_value());
  for (const Vec2& q : p) EXPECT_NEAR(fit->line.x() * q.x() + fit->line.y() * q.y() + fit->line.z(), 0.0, 1e-9);
}

TEST(LineFitTest, TooFewPointsHaveNoLine) { EXPECT_FALSE(FitLine({Vec2(0, 0), Vec2(1, 1)}).has_value()); }

}  // namespace
}  // namespace sgcal
