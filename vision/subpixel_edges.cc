#include "vision/subpixel_edges.h"

#include <cmath>

#include <fmt/format.h>
#include <opencv2/imgproc.hpp>

namespace sgcal {

std::string EdgeOptions::Validate() const {
  if (!(sigma_px >= 0.0 && sigma_px <= 10.0)) return fmt::format("sigma_px: expected in [0, 10], got {}", sigma_px);
  if (!(low_threshold > 0.0 && high_threshold >= low_threshold))
    return fmt::format("thresholds: expected 0 < low <= high, got {} and {}", low_threshold, high_threshold);
  return "";
}

std::vector<EdgePoint> DetectEdges(const cv::Mat& image, const EdgeOptions& o) {
  cv::Mat f;
  image.convertTo(f, CV_32F);
  if (o.sigma_px > 0.0) {
    const int r = static_cast<int>(std::ceil(3.0 * o.sigma_px));
    cv::GaussianBlur(f, f, cv::Size(2 * r + 1, 2 * r + 1), o.sigma_px, o.sigma_px, cv::BORDER_REPLICATE);
  }
  // Central differences (Devernay uses them rather than Sobel).
  cv::Mat gx(f.size(), CV_32F, cv::Scalar(0)), gy(f.size(), CV_32F, cv::Scalar(0));
  for (int v = 1; v + 1 < f.rows; ++v)
    for (int u = 1; u + 1 < f.cols; ++u) {
      gx.at<float>(v, u) = 0.5f * (f.at<float>(v, u + 1) - f.at<float>(v, u - 1));
      gy.at<float>(v, u) = 0.5f * (f.at<float>(v + 1, u) - f.at<float>(v - 1, u));
    }
  cv::Mat mag;
  cv::magnitude(gx, gy, mag);
  // Candidates: Canny on the gradient we computed (L2 norm), so thresholds are |g| per pixel.
  cv::Mat dx16, dy16, edges;
  gx.convertTo(dx16, CV_16S, 8.0);  // 1/8 grey-level resolution
  gy.convertTo(dy16, CV_16S, 8.0);
  cv::Canny(dx16, dy16, edges, 8.0 * o.low_threshold, 8.0 * o.high_threshold, true);
  std::vector<EdgePoint> points;
  for (int v = 2; v + 2 < f.rows; ++v) {
    const auto* e = edges.ptr<std::uint8_t>(v);
    for (int u = 2; u + 2 < f.cols; ++u) {
      if (!e[u]) continue;
      const double ax = gx.at<float>(v, u), ay = gy.at<float>(v, u);
      const double m = mag.at<float>(v, u);
      if (!(m > 0.0)) continue;
      EdgePoint p;
      p.p_px = Vec2(u, v);
      p.gradient = Vec2(ax, ay) / m;
      p.magnitude = m;
      if (o.subpixel) {
        const bool horizontal = std::abs(ax) >= std::abs(ay);
        const double a = horizontal ? mag.at<float>(v, u - 1) : mag.at<float>(v - 1, u);
        const double c = horizontal ? mag.at<float>(v, u + 1) : mag.at<float>(v + 1, u);
        const double den = a - 2.0 * m + c;
        if (!(a <= m && c <= m) || !(den < 0.0)) continue;  // not a maximum along that axis
        const double offset = 0.5 * (a - c) / den;
        if (horizontal) p.p_px.x() += offset;
        else p.p_px.y() += offset;
      }
      points.push_back(p);
    }
  }
  return points;
}

}  // namespace sgcal
