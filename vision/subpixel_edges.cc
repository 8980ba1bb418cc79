#include "vision/subpixel_edges.h"

#include <algorithm>
#include <cmath>

#include <fmt/format.h>
#include <opencv2/imgproc.hpp>

namespace sgcal {

std::string EdgeOptions::Validate() const {
  if (!(sigma_px >= 0.0 && sigma_px <= 10.0)) return fmt::format("sigma_px: expected in [0, 10], got {}", sigma_px);
  if (!(low_threshold > 0.0 && high_threshold >= low_threshold))
    return fmt::format("thresholds: expected 0 < low <= high, got {} and {}", low_threshold, high_threshold);
  if (adaptive && !(low_noise_multiple > 0.0 && high_noise_multiple >= low_noise_multiple && min_threshold > 0.0))
    return fmt::format("noise multiples: expected 0 < low <= high and min_threshold > 0, got {}, {} and {}",
                       low_noise_multiple, high_noise_multiple, min_threshold);
  return "";
}

namespace {

// 1.4826 x the median of |values| over every `stride`-th pixel of every `stride`-th row, staggered
// (cv::Mat CV_32F). Stride 3 on 1024x768: 87k samples, the median within ~0.5 % (1 sigma).
double RobustSigma(const cv::Mat& values, int stride) {
  std::vector<float> v;
  v.reserve(values.total() / static_cast<size_t>(stride * stride) + static_cast<size_t>(values.rows));
  for (int r = 0; r < values.rows; r += stride) {
    const float* row = values.ptr<float>(r);
    for (int c = (r / stride) % stride; c < values.cols; c += stride) v.push_back(std::abs(row[c]));
  }
  if (v.empty()) return 0.0;
  auto mid = v.begin() + static_cast<std::ptrdiff_t>(v.size() / 2);
  std::nth_element(v.begin(), mid, v.end());
  return 1.4826 * static_cast<double>(*mid);
}

}  // namespace

double ImageNoiseSigma(const cv::Mat& image32f) {
  if (image32f.rows < 3 || image32f.cols < 3) return 0.0;
  const cv::Matx33f N(1, -2, 1, -2, 4, -2, 1, -2, 1);
  cv::Mat r;
  cv::filter2D(image32f, r, CV_32F, N, cv::Point(-1, -1), 0.0, cv::BORDER_REPLICATE);
  return RobustSigma(r, 3) / 6.0;  // sum of N's squared coefficients: 36
}

std::vector<EdgePoint> DetectEdges(const cv::Mat& image, const EdgeOptions& o, EdgeStats* stats) {
  cv::Mat input;  // the image itself when it is already CV_32F (not modified)
  if (image.type() == CV_32F) input = image;
  else image.convertTo(input, CV_32F);
  const double image_noise = stats ? ImageNoiseSigma(input) : 0.0;
  cv::Mat f;
  if (o.sigma_px > 0.0) {
    const int r = static_cast<int>(std::ceil(3.0 * o.sigma_px));
    cv::GaussianBlur(input, f, cv::Size(2 * r + 1, 2 * r + 1), o.sigma_px, o.sigma_px, cv::BORDER_REPLICATE);
  } else {
    f = input;
  }
  // Central differences (Devernay uses them rather than Sobel); zero on the border.
  cv::Mat gx(f.size(), CV_32F, cv::Scalar(0)), gy(f.size(), CV_32F, cv::Scalar(0));
  for (int v = 1; v + 1 < f.rows; ++v) {
    const float* above = f.ptr<float>(v - 1);
    const float* row = f.ptr<float>(v);
    const float* below = f.ptr<float>(v + 1);
    float* dx = gx.ptr<float>(v);
    float* dy = gy.ptr<float>(v);
    for (int u = 1; u + 1 < f.cols; ++u) {
      dx[u] = 0.5f * (row[u + 1] - row[u - 1]);
      dy[u] = 0.5f * (below[u] - above[u]);
    }
  }
  cv::Mat mag;
  cv::magnitude(gx, gy, mag);
  double low = o.low_threshold, high = o.high_threshold, gradient_noise = 0.0;
  if (o.adaptive || stats) gradient_noise = RobustSigma(gx, 3);
  if (o.adaptive) {
    low = std::min(low, std::max(o.min_threshold, o.low_noise_multiple * gradient_noise));
    high = std::min(high, std::max(o.min_threshold, o.high_noise_multiple * gradient_noise));
    high = std::max(high, low);
  }
  if (stats) *stats = {gradient_noise, image_noise, low, high};
  // Candidates: Canny on the gradient we computed (L2 norm), so thresholds are |g| per pixel.
  cv::Mat dx16, dy16, edges;
  gx.convertTo(dx16, CV_16S, 8.0);  // 1/8 grey-level resolution
  gy.convertTo(dy16, CV_16S, 8.0);
  cv::Canny(dx16, dy16, edges, 8.0 * low, 8.0 * high, true);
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
