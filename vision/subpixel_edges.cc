#include "vision/subpixel_edges.h"

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <cstring>

#include <fmt/format.h>
#include <opencv2/imgproc.hpp>

#include "scenes/errors.h"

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

// The k-th smallest of values without a sign bit (|x|, NaN last), exactly what std::nth_element would
// put at k, by a radix select on the bit patterns (which order such floats as unsigned integers): a
// histogram of the upper 16 bits, then of the lower 16 within the bin that holds rank k: two linear passes
// instead of nth_element's partitioning (with the Laplacian at the samples alone, ImageNoiseSigma went from
// 1.25 to 0.62 ms on a 1024x768 image).
float KthSmallestUnsigned(const std::vector<float>& v, size_t k) {
  std::vector<std::uint32_t> count(1u << 16, 0);
  auto bits = [](float x) {
    std::uint32_t b;
    std::memcpy(&b, &x, sizeof b);
    return b;
  };
  for (const float x : v) ++count[bits(x) >> 16];
  size_t below = 0;
  std::uint32_t high = 0;
  while (below + count[high] <= k) below += count[high++];
  std::fill(count.begin(), count.end(), 0u);
  for (const float x : v)
    if (const std::uint32_t b = bits(x); (b >> 16) == high) ++count[b & 0xffffu];
  std::uint32_t low = 0;
  while (below + count[low] <= k) below += count[low++];
  const std::uint32_t b = (high << 16) | low;
  float x;
  std::memcpy(&x, &b, sizeof x);
  return x;
}

// 1.4826 x the median (the element at size / 2) of v, whose values are |.|.
double RobustSigmaOf(const std::vector<float>& v) {
  if (v.empty()) return 0.0;
  return 1.4826 * static_cast<double>(KthSmallestUnsigned(v, v.size() / 2));
}

// The samples of the noise statistics: every `kStride`-th pixel of every `kStride`-th row, staggered. Stride 3
// on 1024x768: 87k samples, their median within ~0.5 % (1 sigma).
constexpr int kStride = 3;
int FirstSampleColumn(int row) { return (row / kStride) % kStride; }

}  // namespace

double ImageNoiseSigma(const cv::Mat& image32f) {
  if (image32f.rows < 3 || image32f.cols < 3) return 0.0;
  // I * N at the samples alone (N = [1 -2 1; -2 4 -2; 1 -2 1] = the outer product of [1 -2 1] with itself), the
  // image's border replicated.
  std::vector<float> v;
  v.reserve(image32f.total() / static_cast<size_t>(kStride * kStride) + static_cast<size_t>(image32f.rows));
  const int last_row = image32f.rows - 1, last_col = image32f.cols - 1;
  for (int r = 0; r < image32f.rows; r += kStride) {
    const float* rows[3] = {image32f.ptr<float>(std::max(r - 1, 0)), image32f.ptr<float>(r),
                            image32f.ptr<float>(std::min(r + 1, last_row))};
    auto laplacian = [&](int c, int cl, int cr) {
      float d[3];
      for (int i = 0; i < 3; ++i) d[i] = rows[i][cl] - 2.0f * rows[i][c] + rows[i][cr];
      return std::abs(d[0] - 2.0f * d[1] + d[2]);
    };
    int c = FirstSampleColumn(r);
    if (c == 0) v.push_back(laplacian(0, 0, 1)), c += kStride;
    for (; c < last_col; c += kStride) v.push_back(laplacian(c, c - 1, c + 1));
    if (c == last_col) v.push_back(laplacian(c, c - 1, c));
  }
  return RobustSigmaOf(v) / 6.0;  // sum of N's squared coefficients: 36
}

std::vector<EdgePoint> DetectEdges(const cv::Mat& image, const EdgeOptions& o, EdgeStats* stats, const cv::Mat& region) {
  const bool in_region = !region.empty();
  if (in_region)
    SGCAL_CHECK(region.type() == CV_8U && region.size() == image.size(), "DetectEdges: region must be CV_8U of the image's size");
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
  // The gradient g by central differences (Devernay uses them rather than Sobel), zero on the image's border.
  auto gradient_x = [&](int v, int u) {
    if (v < 1 || u < 1 || v + 1 >= f.rows || u + 1 >= f.cols) return 0.0f;
    const float* row = f.ptr<float>(v);
    return 0.5f * (row[u + 1] - row[u - 1]);
  };
  double low = o.low_threshold, high = o.high_threshold, gradient_noise = 0.0;
  if (o.adaptive || stats) {
    // sigma_g: 1.4826 x the median |g_x| at the noise samples, over the whole image.
    std::vector<float> samples;
    samples.reserve(f.total() / static_cast<size_t>(kStride * kStride) + static_cast<size_t>(f.rows));
    for (int v = 0; v < f.rows; v += kStride)
      for (int u = FirstSampleColumn(v); u < f.cols; u += kStride) samples.push_back(std::abs(gradient_x(v, u)));
    gradient_noise = RobustSigmaOf(samples);
  }
  if (o.adaptive) {
    low = std::min(low, std::max(o.min_threshold, o.low_noise_multiple * gradient_noise));
    high = std::min(high, std::max(o.min_threshold, o.high_noise_multiple * gradient_noise));
    high = std::max(high, low);
  }
  if (stats) *stats = {gradient_noise, image_noise, low, high};
  // The rest works in W: the whole image, or the region's bounding box and 2 px around it.
  cv::Rect W(0, 0, f.cols, f.rows);
  if (in_region) {
    const cv::Rect box = cv::boundingRect(region);
    if (box.empty()) return {};
    W = cv::Rect(box.x - 2, box.y - 2, box.width + 4, box.height + 4) & W;
  }
  cv::Mat gx(W.size(), CV_32F, cv::Scalar(0)), gy(W.size(), CV_32F, cv::Scalar(0));
  for (int r = 0; r < W.height; ++r) {
    const int v = W.y + r;
    if (v < 1 || v + 1 >= f.rows) continue;
    const float* __restrict above = f.ptr<float>(v - 1);
    const float* __restrict row = f.ptr<float>(v);
    const float* __restrict below = f.ptr<float>(v + 1);
    float* __restrict dx = gx.ptr<float>(r);
    float* __restrict dy = gy.ptr<float>(r);
    const int c0 = W.x == 0 ? 1 : 0, c1 = W.x + W.width == f.cols ? W.width - 1 : W.width;
    for (int c = c0; c < c1; ++c) {
      const int u = W.x + c;
      dx[c] = 0.5f * (row[u + 1] - row[u - 1]);
      dy[c] = 0.5f * (below[u] - above[u]);
    }
  }
  cv::Mat mag;
  cv::magnitude(gx, gy, mag);
  // Candidates: Canny on the gradient we computed (L2 norm), so thresholds are |g| per pixel; 1/8 grey-level
  // resolution. In a region, the gradient outside it is zero.
  cv::Mat dx16, dy16, edges;
  gx.convertTo(dx16, CV_16S, 8.0);
  gy.convertTo(dy16, CV_16S, 8.0);
  if (in_region) {
    cv::Mat outside;
    cv::bitwise_not(region(W), outside);
    dx16.setTo(0, outside);
    dy16.setTo(0, outside);
  }
  cv::Canny(dx16, dy16, edges, 8.0 * low, 8.0 * high, true);
  std::vector<cv::Point> candidates;
  if (in_region) {
    // Near the region's border Canny's result is not the whole frame's: a pixel whose neighbour lies
    // outside (zero gradient there) can be a false maximum, and a false strong one seeds the hysteresis
    // along weak chains into the region. Kept: the edge pixels of the interior (the region eroded by 2 px,
    // where every pixel's 3x3 neighbourhood, so its non-maximum suppression, is the whole frame's) in
    // 8-connected components of them that hold a strong pixel (cv::Canny's test: dx^2 + dy^2 > the high
    // threshold squared, floored). Each is then an edge pixel of the whole frame too; lost are only those
    // that the hysteresis reached through pixels outside the interior.
    cv::Mat interior, labels;
    cv::erode(region(W), interior, cv::getStructuringElement(cv::MORPH_RECT, cv::Size(5, 5)), cv::Point(-1, -1), 1,
              cv::BORDER_CONSTANT, cv::Scalar(0));
    cv::bitwise_and(edges, interior, edges);
    const int components = cv::connectedComponents(edges, labels, 8, CV_32S);
    std::vector<cv::Point> all;
    cv::findNonZero(edges, all);
    const double high_scaled = std::min(32767.0, 8.0 * high);
    const auto strong = static_cast<std::int64_t>(std::floor(high_scaled * high_scaled));
    std::vector<char> seeded(static_cast<size_t>(components), 0);
    for (const cv::Point& q : all) {
      const std::int64_t x = dx16.at<std::int16_t>(q), y = dy16.at<std::int16_t>(q);
      if (x * x + y * y > strong) seeded[static_cast<size_t>(labels.at<int>(q))] = 1;
    }
    candidates.reserve(all.size());
    for (const cv::Point& q : all)
      if (seeded[static_cast<size_t>(labels.at<int>(q))]) candidates.push_back(q);
  } else {
    cv::findNonZero(edges, candidates);  // row by row, left to right
  }
  std::vector<EdgePoint> points;
  points.reserve(candidates.size());
  for (const cv::Point& q : candidates) {
    const int v = W.y + q.y, u = W.x + q.x;
    if (v < 2 || v + 2 >= f.rows || u < 2 || u + 2 >= f.cols) continue;
    // (q has its 8 neighbours in W: W holds 2 px around the region, and the image's border is left out.)
    const double ax = gx.at<float>(q), ay = gy.at<float>(q);
    const double m = mag.at<float>(q);
    if (!(m > 0.0)) continue;
    EdgePoint p;
    p.p_px = Vec2(u, v);
    p.gradient = Vec2(ax, ay) / m;
    p.magnitude = m;
    if (o.subpixel) {
      const bool horizontal = std::abs(ax) >= std::abs(ay);
      const double a = horizontal ? mag.at<float>(q.y, q.x - 1) : mag.at<float>(q.y - 1, q.x);
      const double c = horizontal ? mag.at<float>(q.y, q.x + 1) : mag.at<float>(q.y + 1, q.x);
      const double den = a - 2.0 * m + c;
      if (!(a <= m && c <= m) || !(den < 0.0)) continue;  // not a maximum along that axis
      const double offset = 0.5 * (a - c) / den;
      if (horizontal) p.p_px.x() += offset;
      else p.p_px.y() += offset;
    }
    points.push_back(p);
  }
  return points;
}

}  // namespace sgcal
