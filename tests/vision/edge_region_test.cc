// Edge points sought in a region around the predicted outlines (vision/leg_detector.h EdgeSearchRegion,
// vision/subpixel_edges.h DetectEdges with a region): the region holds every pixel the detector could use,
// through distorting lenses too, and the edges found in it are the whole frame's.
#include <array>
#include <cmath>
#include <cstdio>
#include <map>
#include <utility>

#include <gtest/gtest.h>
#include <opencv2/imgproc.hpp>

#include "scenes/random.h"
#include "vision/leg_detector.h"
#include "vision/subpixel_edges.h"

namespace sgcal {
namespace {

// The interior DetectEdges keeps: the region's pixels whose 5x5 neighbourhood is in the region.
cv::Mat Interior(const cv::Mat& region) {
  cv::Mat interior;
  cv::erode(region, interior, cv::getStructuringElement(cv::MORPH_RECT, cv::Size(5, 5)), cv::Point(-1, -1), 1,
            cv::BORDER_CONSTANT, cv::Scalar(0));
  return interior;
}

// A leg's two outlines: parallel-ish lines `width` apart around a random segment in the ideal image.
PredictedLeg RandomLeg(Rng& rng, int index, const PinholeIntrinsics& k) {
  PredictedLeg leg;
  leg.index = index;
  const Vec2 a(rng.Uniform(0.1, 0.9) * k.width, rng.Uniform(0.1, 0.9) * k.height);
  const double angle = rng.Uniform(0.0, M_PI), length = rng.Uniform(60.0, 500.0), width = rng.Uniform(8.0, 60.0);
  const Vec2 d(std::cos(angle), std::sin(angle)), n(-d.y(), d.x());
  for (size_t i = 0; i < 2; ++i) {
    const double side = i == 0 ? 0.5 * width : -0.5 * width;
    const Vec2 tilt = rng.Uniform(-0.02, 0.02) * n;  // not quite parallel
    leg.segments_px[i] = {a + side * n, a + length * (d + tilt) + side * n};
    const Vec2 t = (leg.segments_px[i][1] - leg.segments_px[i][0]).normalized();
    const Vec2 ni(-t.y(), t.x());
    leg.lines_px[i] = Eigen::Vector3d(ni.x(), ni.y(), -ni.dot(leg.segments_px[i][0]));
  }
  return leg;
}

// Every point DetectLegs can use (within search_px + band_px of a predicted outline, between its ends less
// end_margin_px; FindLegShift: within search_px + 1.5 px), mapped through the lens, lies in the interior.
TEST(EdgeSearchRegionTest, HoldsEveryPixelTheDetectorUsesThroughAnyLens) {
  int checked = 0;
  for (std::uint64_t seed = 1; seed <= 40; ++seed) {
    Rng rng(seed, 21);
    PinholeIntrinsics k;
    k.width = 640 + 64 * static_cast<int>(rng.Uniform(0.0, 10.0));
    k.height = 480 + 48 * static_cast<int>(rng.Uniform(0.0, 10.0));
    k.fx = k.fy = rng.Uniform(0.6, 2.0) * k.width;
    k.cx = 0.5 * (k.width - 1) + rng.Uniform(-10.0, 10.0);
    k.cy = 0.5 * (k.height - 1) + rng.Uniform(-10.0, 10.0);
    if (seed % 2 == 0)  // half of them through a distorting lens, barrel or pincushion
      k.distortion = {rng.Uniform(-0.25, 0.15), rng.Uniform(-0.05, 0.05), rng.Uniform(-0.002, 0.002),
                      rng.Uniform(-0.002, 0.002), 0.0};
    DetectorOptions o;
    o.search_px = seed % 3 == 0 ? rng.Uniform(0.0, 12.0) : 0.0;
    std::vector<PredictedLeg> legs;
    for (int j = 1; j <= 6; ++j) legs.push_back(RandomLeg(rng, j, k));
    const cv::Mat region = EdgeSearchRegion(cv::Size(k.width, k.height), k, legs, o);
    ASSERT_EQ(region.type(), CV_8U);
    const cv::Mat interior = Interior(region);
    const double reach = o.search_px + std::max(o.band_px, 1.5);
    for (const PredictedLeg& leg : legs)
      for (size_t i = 0; i < 2; ++i) {
        const Vec2 s0 = leg.segments_px[i][0], s1 = leg.segments_px[i][1];
        const Vec2 d = (s1 - s0).normalized(), n(-d.y(), d.x());
        const double len = (s1 - s0).norm();
        for (int m = 0; m < 300; ++m) {
          const Vec2 ideal = s0 + rng.Uniform(o.end_margin_px, len - o.end_margin_px) * d + rng.Uniform(-reach, reach) * n;
          Vec2 p = ideal;
          if (k.has_distortion()) p = k.Project(Vec3((ideal.x() - k.cx) / k.fx, (ideal.y() - k.cy) / k.fy, 1.0));
          const int u = static_cast<int>(std::lround(p.x())), v = static_cast<int>(std::lround(p.y()));
          if (u < 2 || v < 2 || u + 2 >= k.width || v + 2 >= k.height) continue;  // DetectEdges leaves the border out
          ++checked;
          ASSERT_TRUE(interior.at<std::uint8_t>(v, u)) << "seed " << seed << " leg " << leg.index << " line " << i
                                                       << " at (" << p.x() << ", " << p.y() << ")";
        }
      }
    // And it is a band, not the frame: at most the bands' area with their margins (and 20 % for the lens).
    double area = 0.0;
    for (const PredictedLeg& leg : legs)
      for (size_t i = 0; i < 2; ++i)
        area += 2.0 * (reach + 4.0) * ((leg.segments_px[i][1] - leg.segments_px[i][0]).norm() + 8.0);
    EXPECT_LE(cv::countNonZero(region), 1.2 * area + 100.0) << "seed " << seed;
  }
  std::printf("[ figures  ] %d usable points of 40 random cameras (20 distorting) x 6 legs: all in the region\n", checked);
  EXPECT_GT(checked, 50000);
}

// A noisy image with bars and discs of many contrasts (dim ones too, whose weak pixels the hysteresis must
// link). Regions: bands 10 px either side of the bars' long sides (as EdgeSearchRegion draws them around
// outlines), or random bands across the edges. Every edge point found in a region is the whole frame's
// (same position, same gradient); along the outlines nearly all of the frame's points in the interior are
// found, across them fewer (an edge's strong pixels outside the band no longer link its weak ones inside).
TEST(EdgeSearchRegionTest, EdgesInARegionAreTheWholeFramesEdges) {
  std::array<size_t, 2> region_points{}, frame_points_inside{};  // [0] bands along the bars, [1] random bands
  size_t on_sides_frame = 0, on_sides_region = 0;  // of [0], the points within 1.5 px of a bar's long side
  for (std::uint64_t seed = 1; seed <= 12; ++seed) {
    Rng rng(seed, 22);
    cv::Mat img(480, 640, CV_32F, cv::Scalar(60.0));
    std::array<cv::Mat, 2> region;
    for (cv::Mat& r : region) r = cv::Mat(img.size(), CV_8U, cv::Scalar(0));
    std::vector<std::pair<cv::Point2f, cv::Point2f>> sides;
    auto on_a_side = [&](const Vec2& p) {
      for (const auto& [a, b] : sides) {
        const Vec2 pa(a.x, a.y), pb(b.x, b.y), d = (pb - pa).normalized();
        const double along = d.dot(p - pa);
        if (along > 0.0 && along < (pb - pa).norm() && std::abs(d.x() * (p - pa).y() - d.y() * (p - pa).x()) <= 1.5) return true;
      }
      return false;
    };
    auto band = [](cv::Mat& r, cv::Point2f a, cv::Point2f b, float half_width) {
      const cv::Point2f d = (b - a) / std::hypot(b.x - a.x, b.y - a.y), n(-d.y, d.x);
      const std::vector<cv::Point> q = {a + half_width * n, b + half_width * n, b - half_width * n, a - half_width * n};
      cv::fillConvexPoly(r, q, cv::Scalar(255));
    };
    for (int s = 0; s < 14; ++s) {
      const double level = rng.Uniform(-40.0, 60.0) * (s % 3 == 0 ? 0.1 : 1.0);  // a third of them dim
      const cv::Point c(static_cast<int>(rng.Uniform(0, 640)), static_cast<int>(rng.Uniform(0, 480)));
      if (s % 2) {
        cv::circle(img, c, static_cast<int>(rng.Uniform(10, 120)), cv::Scalar(60.0 + level), -1, cv::LINE_AA);
        continue;
      }
      const cv::RotatedRect r(c, cv::Size2f(static_cast<float>(rng.Uniform(10, 60)), static_cast<float>(rng.Uniform(100, 500))),
                              static_cast<float>(rng.Uniform(0, 180)));
      cv::Point2f v[4];
      r.points(v);
      std::vector<cv::Point> poly(v, v + 4);
      cv::fillConvexPoly(img, poly, cv::Scalar(60.0 + level), cv::LINE_AA);
      // The long sides: v[1]-v[2] and v[3]-v[0] (RotatedRect's corners in order, height along v[0]-v[1]).
      const bool long01 = std::hypot(v[1].x - v[0].x, v[1].y - v[0].y) > std::hypot(v[2].x - v[1].x, v[2].y - v[1].y);
      sides.emplace_back(long01 ? v[0] : v[1], long01 ? v[1] : v[2]);
      sides.emplace_back(long01 ? v[2] : v[3], long01 ? v[3] : v[0]);
      for (size_t i = sides.size() - 2; i < sides.size(); ++i) band(region[0], sides[i].first, sides[i].second, 10.0f);
    }
    for (int b = 0; b < 6; ++b) {
      const cv::Point2f a(static_cast<float>(rng.Uniform(0, 640)), static_cast<float>(rng.Uniform(0, 480)));
      const double angle = rng.Uniform(0.0, M_PI), length = rng.Uniform(50.0, 600.0);
      band(region[1], a, a + cv::Point2f(static_cast<float>(length * std::cos(angle)), static_cast<float>(length * std::sin(angle))), 10.0f);
    }
    for (int v = 0; v < img.rows; ++v)
      for (int u = 0; u < img.cols; ++u) img.at<float>(v, u) += static_cast<float>(1.5 * rng.Normal());
    EdgeOptions o;
    std::map<std::pair<double, double>, EdgePoint> frame;
    for (const EdgePoint& e : DetectEdges(img, o)) frame[{e.p_px.x(), e.p_px.y()}] = e;
    for (size_t r = 0; r < 2; ++r) {
      const cv::Mat interior = Interior(region[r]);
      for (const auto& [p, e] : frame) {
        // Its pixel: a sub-pixel position is moved from it by at most 0.5 px along x or y.
        const int u = static_cast<int>(std::lround(e.p_px.x())), v = static_cast<int>(std::lround(e.p_px.y()));
        if (!interior.at<std::uint8_t>(v, u)) continue;
        ++frame_points_inside[r];
        if (r == 0 && on_a_side(e.p_px)) ++on_sides_frame;
      }
      for (const EdgePoint& e : DetectEdges(img, o, nullptr, region[r])) {
        ++region_points[r];
        if (r == 0 && on_a_side(e.p_px)) ++on_sides_region;
        const auto it = frame.find({e.p_px.x(), e.p_px.y()});
        ASSERT_NE(it, frame.end()) << "seed " << seed << ": (" << e.p_px.x() << ", " << e.p_px.y()
                                   << ") is not an edge point of the whole frame";
        EXPECT_EQ(it->second.gradient, e.gradient);
        EXPECT_EQ(it->second.magnitude, e.magnitude);
      }
    }
  }
  std::printf("[ figures  ] 12 noisy images: edge points found in bands along the bars' sides %zu of the whole frame's "
              "%zu there (%.1f %%; on the sides themselves %zu of %zu), in random bands across the edges %zu of %zu (%.1f %%)\n",
              region_points[0], frame_points_inside[0], 100.0 * static_cast<double>(region_points[0]) / static_cast<double>(frame_points_inside[0]),
              on_sides_region, on_sides_frame,
              region_points[1], frame_points_inside[1], 100.0 * static_cast<double>(region_points[1]) / static_cast<double>(frame_points_inside[1]));
  ASSERT_GT(region_points[0], 2000u);
  // On the outlines the band follows nearly every point is found (98.9 % when written): lost are stretches of
  // the dim bars' sides (contrast 0.3-4x the noise) that the whole frame's hysteresis linked through a
  // corner or a short side, outside the band.
  ASSERT_GT(on_sides_frame, 2000u);
  EXPECT_GE(static_cast<double>(on_sides_region), 0.98 * static_cast<double>(on_sides_frame));
  // Elsewhere also pieces of edges crossing the band whose strong pixels lie outside it (98.8 % and 91.2 %
  // kept when written).
  EXPECT_GE(static_cast<double>(region_points[0]), 0.97 * static_cast<double>(frame_points_inside[0]));
  EXPECT_GE(static_cast<double>(region_points[1]), 0.88 * static_cast<double>(frame_points_inside[1]));
}

}  // namespace
}  // namespace sgcal
