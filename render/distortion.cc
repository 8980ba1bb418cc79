#include "render/distortion.h"

#include <algorithm>
#include <cmath>

#include <opencv2/calib3d.hpp>
#include <opencv2/imgproc.hpp>

namespace sgcal {
namespace {

std::vector<cv::Point2f> Undistorted(const PinholeIntrinsics& k, const std::vector<cv::Point2f>& distorted) {
  const cv::Matx33d K(k.fx, 0, k.cx, 0, k.fy, k.cy, 0, 0, 1);
  const std::vector<double> D(k.distortion.begin(), k.distortion.end());
  std::vector<cv::Point2f> out;
  cv::undistortPoints(distorted, out, K, D, cv::noArray(), cv::noArray(),
                      cv::TermCriteria(cv::TermCriteria::COUNT | cv::TermCriteria::EPS, 50, 1e-12));
  return out;  // normalised coordinates
}

}  // namespace

DistortionRemap MakeDistortionRemap(const PinholeIntrinsics& k) {
  const int W = k.width, H = k.height;
  // The wide camera must see every output pixel's ray: undistort the border.
  std::vector<cv::Point2f> border;
  for (int u = 0; u < W; ++u) {
    border.emplace_back(static_cast<float>(u), 0.0f);
    border.emplace_back(static_cast<float>(u), static_cast<float>(H - 1));
  }
  for (int v = 0; v < H; ++v) {
    border.emplace_back(0.0f, static_cast<float>(v));
    border.emplace_back(static_cast<float>(W - 1), static_cast<float>(v));
  }
  const std::vector<cv::Point2f> n = Undistorted(k, border);
  double x0 = 1e9, x1 = -1e9, y0 = 1e9, y1 = -1e9;
  for (const auto& p : n) {
    x0 = std::min<double>(x0, p.x);
    x1 = std::max<double>(x1, p.x);
    y0 = std::min<double>(y0, p.y);
    y1 = std::max<double>(y1, p.y);
  }
  DistortionRemap r;
  r.wide = k;
  r.wide.distortion = {};
  const int margin = 4;  // pixels around, for the interpolation kernel
  r.wide.cx = -x0 * k.fx + margin;
  r.wide.cy = -y0 * k.fy + margin;
  r.wide.width = static_cast<int>(std::ceil((x1 - x0) * k.fx)) + 2 * margin + 1;
  r.wide.height = static_cast<int>(std::ceil((y1 - y0) * k.fy)) + 2 * margin + 1;
  std::vector<cv::Point2f> all;
  all.reserve(static_cast<size_t>(W) * static_cast<size_t>(H));
  for (int v = 0; v < H; ++v)
    for (int u = 0; u < W; ++u) all.emplace_back(static_cast<float>(u), static_cast<float>(v));
  const std::vector<cv::Point2f> un = Undistorted(k, all);
  r.map_x.create(H, W, CV_32F);
  r.map_y.create(H, W, CV_32F);
  for (int v = 0; v < H; ++v)
    for (int u = 0; u < W; ++u) {
      const cv::Point2f& p = un[static_cast<size_t>(v) * static_cast<size_t>(W) + static_cast<size_t>(u)];
      r.map_x.at<float>(v, u) = static_cast<float>(r.wide.fx * static_cast<double>(p.x) + r.wide.cx);
      r.map_y.at<float>(v, u) = static_cast<float>(r.wide.fy * static_cast<double>(p.y) + r.wide.cy);
    }
  return r;
}

std::vector<float> Remap(const DistortionRemap& r, const std::vector<float>& wide_image, bool nearest) {
  const cv::Mat src(r.wide.height, r.wide.width, CV_32F, const_cast<float*>(wide_image.data()));
  cv::Mat dst;
  cv::remap(src, dst, r.map_x, r.map_y, nearest ? cv::INTER_NEAREST : cv::INTER_CUBIC, cv::BORDER_REPLICATE);
  return std::vector<float>(dst.begin<float>(), dst.end<float>());
}

}  // namespace sgcal
