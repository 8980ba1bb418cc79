#include "vision/line_fit.h"

#include <algorithm>
#include <cmath>

#include <Eigen/Eigenvalues>

#include "scenes/random.h"

namespace sgcal {
namespace {

Eigen::Vector3d Tls(const std::vector<Vec2>& p, const std::vector<double>& w, Vec2* centroid) {
  double sw = 0.0;
  Vec2 m = Vec2::Zero();
  for (size_t i = 0; i < p.size(); ++i) {
    m += w[i] * p[i];
    sw += w[i];
  }
  m /= sw;
  Eigen::Matrix2d S = Eigen::Matrix2d::Zero();
  for (size_t i = 0; i < p.size(); ++i) {
    const Vec2 d = p[i] - m;
    S += w[i] * d * d.transpose();
  }
  Eigen::SelfAdjointEigenSolver<Eigen::Matrix2d> es(S);
  const Vec2 n = es.eigenvectors().col(0);  // smallest eigenvalue first
  *centroid = m;
  return {n.x(), n.y(), -n.dot(m)};
}

Eigen::Vector3d LeastSquares(const std::vector<Vec2>& p, Vec2* centroid) {
  Vec2 m = Vec2::Zero();
  for (const Vec2& q : p) m += q;
  m /= static_cast<double>(p.size());
  double sxx = 0, sxy = 0, syy = 0;
  for (const Vec2& q : p) {
    const Vec2 d = q - m;
    sxx += d.x() * d.x();
    sxy += d.x() * d.y();
    syy += d.y() * d.y();
  }
  *centroid = m;
  Vec2 n;
  if (sxx >= syy) {  // v = alpha u + beta: normal (alpha, -1)
    const double alpha = sxy / sxx;
    n = Vec2(alpha, -1.0).normalized();
  } else {           // u = alpha v + beta
    const double alpha = sxy / syy;
    n = Vec2(-1.0, alpha).normalized();
  }
  return {n.x(), n.y(), -n.dot(m)};
}

}  // namespace

std::optional<LineFit> FitLine(const std::vector<Vec2>& points, const LineFitOptions& o) {
  if (points.size() < 3) return std::nullopt;
  std::vector<Vec2> inliers = points;
  if (o.robust && !o.least_squares) {
    // RANSAC on pairs.
    Rng rng(o.seed, 0x52414e5341430000ULL);  // "RANSAC"
    size_t best = 0;
    Eigen::Vector3d best_line(0, 0, 0);
    for (int it = 0; it < o.ransac_iterations; ++it) {
      const auto i = static_cast<size_t>(rng.UniformInt(points.size()));
      const auto j = static_cast<size_t>(rng.UniformInt(points.size()));
      const Vec2 d = points[j] - points[i];
      if (d.norm() < 2.0) continue;
      const Vec2 n = Vec2(-d.y(), d.x()).normalized();
      const Eigen::Vector3d l(n.x(), n.y(), -n.dot(points[i]));
      size_t count = 0;
      for (const Vec2& q : points) count += std::abs(l.x() * q.x() + l.y() * q.y() + l.z()) <= o.inlier_px;
      if (count > best) {
        best = count;
        best_line = l;
      }
    }
    if (best < 3) return std::nullopt;
    inliers.clear();
    for (const Vec2& q : points)
      if (std::abs(best_line.x() * q.x() + best_line.y() * q.y() + best_line.z()) <= o.inlier_px) inliers.push_back(q);
  }
  LineFit fit;
  std::vector<double> w(inliers.size(), 1.0);
  Eigen::Vector3d l = o.least_squares ? LeastSquares(inliers, &fit.centroid_px) : Tls(inliers, w, &fit.centroid_px);
  if (o.robust && !o.least_squares) {
    for (int it = 0; it < o.irls_iterations; ++it) {
      // Robust scale: 1.4826 x median absolute residual.
      std::vector<double> r(inliers.size());
      for (size_t i = 0; i < inliers.size(); ++i) r[i] = std::abs(l.x() * inliers[i].x() + l.y() * inliers[i].y() + l.z());
      std::vector<double> sorted = r;
      std::nth_element(sorted.begin(), sorted.begin() + static_cast<long>(sorted.size() / 2), sorted.end());
      const double scale = std::max(1.4826 * sorted[sorted.size() / 2], 1e-6);
      for (size_t i = 0; i < r.size(); ++i) {
        const double x = r[i] / (o.tukey_c * scale);
        w[i] = x < 1.0 ? (1.0 - x * x) * (1.0 - x * x) : 0.0;
      }
      l = Tls(inliers, w, &fit.centroid_px);
    }
  }
  // Residuals and uncertainty of the kept points.
  const Vec2 n(l.x(), l.y()), t(-l.y(), l.x());
  double ss = 0.0, st = 0.0, sw = 0.0;
  int used = 0;
  for (size_t i = 0; i < inliers.size(); ++i) {
    if (w[i] <= 0.0) continue;
    const double r = n.dot(inliers[i]) + l.z();
    const double along = t.dot(inliers[i] - fit.centroid_px);
    ss += r * r;
    st += along * along;
    sw += 1.0;
    ++used;
  }
  if (used < 3) return std::nullopt;
  fit.line = l;
  fit.points = used;
  fit.rms_px = std::sqrt(ss / sw);
  const double sigma2 = ss / std::max(1.0, sw - 2.0);
  fit.sigma_offset_px = std::sqrt(sigma2 / sw);
  fit.sigma_angle_rad = std::sqrt(sigma2 / std::max(st, 1e-12));
  fit.covariance << fit.sigma_angle_rad * fit.sigma_angle_rad, 0.0, 0.0, fit.sigma_offset_px * fit.sigma_offset_px;
  return fit;
}

}  // namespace sgcal
