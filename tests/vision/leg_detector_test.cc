// DetectLegs on synthetic images whose outlines are known exactly (no renderer).
#include "vision/leg_detector.h"

#include <cmath>

#include <gtest/gtest.h>
#include <opencv2/core.hpp>

#include "scenes/random.h"

namespace sgcal {
namespace {

// A vertical leg from x = 79.5 to 99.5 px (20 px wide) on a background of 60 grey levels, lit from its left:
// bright (150) up to x = 94.5, then its shaded side (75) up to the right outline. Along rows 100-160 the
// background is 75 too, so the right outline has no step there, while the shading edge inside the leg, 5 px
// from the outline (inside the 6 px band), runs the whole length: the line fit in the right outline's band
// takes the shading edge. Gaussian noise sigma 1.
cv::Mat ShadedLegImage() {
  cv::Mat grey(240, 200, CV_32F);
  Rng rng(17, 0);
  for (int y = 0; y < grey.rows; ++y)
    for (int x = 0; x < grey.cols; ++x) {
      const bool leg = y >= 20 && y < 220 && x >= 80 && x < 100;
      const double background = y >= 100 && y < 160 ? 75.0 : 60.0;
      const double v = !leg ? background : x < 95 ? 150.0 : 75.0;
      grey.at<float>(y, x) = static_cast<float>(v + rng.Normal());
    }
  return grey;
}

PredictedLeg ExactPrediction() {
  PredictedLeg leg;
  leg.index = 1;
  leg.lines_px = {Eigen::Vector3d(1, 0, -79.5), Eigen::Vector3d(1, 0, -99.5)};
  leg.segments_px = {std::array<Vec2, 2>{Vec2(79.5, 20.0), Vec2(79.5, 220.0)},
                     std::array<Vec2, 2>{Vec2(99.5, 20.0), Vec2(99.5, 220.0)}};
  return leg;
}

// The first fit of the right outline lies on the shading edge: 5 px too narrow, so the width check rejects
// the pair (what happened before the second edge was looked for). The second edge of that band (the points
// farther than 2 px from the first line) is the outline, of the predicted width: the leg is measured, on its
// true outlines, by both sub-pixel detectors.
TEST(LegDetectorTest, AShadingEdgeInsideTheLegGivesWayToTheOutlineOfThePredictedWidth) {
  PinholeIntrinsics k;
  k.width = 200;
  k.height = 240;
  k.fx = k.fy = 400.0;
  k.cx = 99.5;
  k.cy = 119.5;
  for (const DetectorKind kind : {DetectorKind::kDevernayTls, DetectorKind::kModelStep}) {
    DetectorOptions o;
    o.kind = kind;
    const std::vector<LegObservation> obs = DetectLegs(ShadedLegImage(), k, {ExactPrediction()}, 0.01, o);
    ASSERT_EQ(obs.size(), 1u);
    ASSERT_EQ(obs[0].status, LegStatus::kOk) << ToString(kind) << ": " << ToString(obs[0].reason);
    for (size_t i = 0; i < 2; ++i) {
      const Eigen::Vector3d& l = obs[0].lines[i].line;
      for (const double y : {30.0, 120.0, 210.0}) {
        const double x_true = i == 0 ? 79.5 : 99.5;
        // Distance of the true outline's point from the fitted line.
        EXPECT_LT(std::abs(l.x() * x_true + l.y() * y + l.z()), 0.1) << ToString(kind) << " line " << i << " y " << y;
      }
    }
  }
}

}  // namespace
}  // namespace sgcal
