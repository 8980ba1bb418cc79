// DetectLegs on synthetic images whose outlines are known exactly (no renderer): the width check's choice among
// the lines of each outline's band (DetectorOptions::edge_candidates) and its retry from paired edge points
// (DetectorOptions::pair_width_px).
#include "vision/leg_detector.h"

#include <algorithm>
#include <cmath>
#include <cstdio>

#include <gtest/gtest.h>
#include <opencv2/core.hpp>

#include "scenes/random.h"

namespace sgcal {
namespace {

// A vertical leg from x = 79.5 to 99.5 px (20 px wide) on a background of 60 grey levels, Gaussian noise
// sigma 1, outlines over rows 20-220.
// - kShadingInside: lit from its left, bright (150) up to x = 94.5, then its shaded side (75) up to the right
//   outline; along rows 100-160 the background is 75 too, so the right outline has no step there, while the
//   shading edge 5 px inside the leg (inside the 6 px band) runs the whole length: the right band's first
//   line fit takes the shading edge.
// - kEdgeOutside: a uniform leg (110); a strip of 160 grey levels from x = 59.5 to 74.5 runs beside it, its
//   edge 5 px outside the left outline, over the whole length, and along rows 80-160 the background next to
//   the leg (x 74.5-79.5) is 110 too, so the left outline has a step over rows 20-80 and 160-220 only: the
//   left band's first line fit takes the strip's edge.
enum class Clutter { kShadingInside, kEdgeOutside };

cv::Mat LegImage(Clutter clutter) {
  cv::Mat grey(240, 200, CV_32F);
  Rng rng(17, 0);
  for (int y = 0; y < grey.rows; ++y)
    for (int x = 0; x < grey.cols; ++x) {
      const bool leg = y >= 20 && y < 220 && x >= 80 && x < 100;
      double v = 60.0;
      if (clutter == Clutter::kShadingInside) {
        const double background = y >= 100 && y < 160 ? 75.0 : 60.0;
        v = !leg ? background : x < 95 ? 150.0 : 75.0;
      } else {
        if (leg) v = 110.0;
        else if (x >= 60 && x < 75) v = 160.0;
        else if (x >= 75 && x < 80 && y >= 80 && y < 160) v = 110.0;
      }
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

PinholeIntrinsics Camera() {
  PinholeIntrinsics k;
  k.width = 200;
  k.height = 240;
  k.fx = k.fy = 400.0;
  k.cx = 99.5;
  k.cy = 119.5;
  return k;
}

// With the first fit alone (edge_candidates 1, no second try) the leg is given up: one line lies on the other
// edge, 5 px off, so the pair's width is wrong. With the band's further lines, the pair of the predicted width
// is the true outlines: the leg is measured on them, by both sub-pixel detectors, within 0.05 px at 10/50/90 %
// of its length. A point-sampled step has no bias; what is left is the noise's: the replaced line rests on
// ~110 points of a 15-grey-level step in noise 1 and tilts by up to 0.018 px at its ends (this seed), the
// others by less; 0.05 px is under 3x that, a tenth of the 5 px to the other edge.
TEST(LegDetectorTest, ALineOnAnotherEdgeGivesWayToTheOutlineOfThePredictedWidth) {
  for (const Clutter clutter : {Clutter::kShadingInside, Clutter::kEdgeOutside}) {
    const cv::Mat image = LegImage(clutter);
    const char* what = clutter == Clutter::kShadingInside ? "shading inside" : "edge outside";
    for (const DetectorKind kind : {DetectorKind::kDevernayTls, DetectorKind::kModelStep}) {
      DetectorOptions o;
      o.kind = kind;
      o.width_rescue = false;  // the bands' lines alone
      o.edge_candidates = 1;
      const std::vector<LegObservation> first = DetectLegs(image, Camera(), {ExactPrediction()}, 0.01, o);
      ASSERT_EQ(first.size(), 1u);
      EXPECT_EQ(first[0].status, LegStatus::kInconsistentWidth) << what << ", " << ToString(kind);
      o.edge_candidates = 3;
      const std::vector<LegObservation> obs = DetectLegs(image, Camera(), {ExactPrediction()}, 0.01, o);
      ASSERT_EQ(obs.size(), 1u);
      ASSERT_EQ(obs[0].status, LegStatus::kOk) << what << ", " << ToString(kind) << ": " << ToString(obs[0].reason);
      for (size_t i = 0; i < 2; ++i) {
        const Eigen::Vector3d& l = obs[0].lines[i].line;
        for (const double y : {30.0, 120.0, 210.0}) {
          const double x_true = i == 0 ? 79.5 : 99.5;
          EXPECT_LT(std::abs(l.x() * x_true + l.y() * y + l.z()), 0.05)
              << what << ", " << ToString(kind) << ", line " << i << ", y " << y;
        }
      }
    }
  }
}

// A leg that the first fit measures right is measured the same way whatever edge_candidates is: the further
// lines are only the width check's fallback.
TEST(LegDetectorTest, ALegOfTheRightWidthKeepsItsFirstFit) {
  cv::Mat grey(240, 200, CV_32F);
  Rng rng(5, 0);
  for (int y = 0; y < grey.rows; ++y)
    for (int x = 0; x < grey.cols; ++x) {
      const bool leg = y >= 20 && y < 220 && x >= 80 && x < 100;
      // A faint stripe inside the leg, 3-5 px from the right outline over rows 60-180: edges that the right
      // band holds too, with less support than the outline.
      const double v = !leg ? 60.0 : x >= 95 && x < 97 && y >= 60 && y < 180 ? 135.0 : 120.0;
      grey.at<float>(y, x) = static_cast<float>(v + rng.Normal());
    }
  DetectorOptions o;
  o.kind = DetectorKind::kModelStep;
  o.edge_candidates = 1;
  const auto one = DetectLegs(grey, Camera(), {ExactPrediction()}, 0.01, o);
  o.edge_candidates = 3;
  const auto three = DetectLegs(grey, Camera(), {ExactPrediction()}, 0.01, o);
  ASSERT_EQ(one.size(), 1u);
  ASSERT_EQ(three.size(), 1u);
  ASSERT_EQ(one[0].status, LegStatus::kOk);
  ASSERT_EQ(three[0].status, LegStatus::kOk);
  for (size_t i = 0; i < 2; ++i) EXPECT_EQ(one[0].lines[i].line, three[0].lines[i].line) << "line " << i;
}

// A mirrored edge inside the leg (DetectorOptions::pair_width_px). The leg of LegImage (79.5-99.5 px, 110 grey
// levels on 60, noise 1) mirrors the dark floor (60) over a strip along its right outline, from row 100 down,
// that widens from 0 to 3 px at row 220: the strip's edge runs from the outline into the leg, and below row 100
// the right outline has no step. The right band's edge points are the outline's over rows 20-100 and the
// strip's edge over rows 100-220; its first fit takes the strip's edge, too narrow at the bottom, and the points
// farther than 2 px from it are too few for another line: without pairs the leg is given up. Paired across
// the leg, a right point is kept only where the left outline has one 20 +- 0.5 px away: the outline's rows
// 20-100 and the strip's edge down to row ~120, at most 0.5 px inside (79 of 172 points). The lines through
// them are measured: within 0.15 px of the outlines where they are seen (the right one at rows 30-90: measured
// 0.067 px devernay, 0.10 px model: the strip's kept points tilt it inwards), and below row 100, where only the
// strip's edge has a step, nearer the outline than the strip's edge (measured 0.28 and 0.48 px at row 210,
// where the strip's edge is 2.75 px inside).
cv::Mat MirroredEdgeImage() {
  cv::Mat grey(240, 200, CV_32F);
  Rng rng(23, 0);
  for (int y = 0; y < grey.rows; ++y)
    for (int x = 0; x < grey.cols; ++x) {
      const double strip_edge = 99.5 - 3.0 * std::max(0.0, y - 100.0) / 120.0;  // x where the strip begins
      // The share of the pixel [x - 0.5, x + 0.5] that the leg's bright part [79.5, strip_edge] covers.
      const double bright = y >= 20 && y < 220 ? std::clamp(std::min(x + 0.5, strip_edge) - std::max(x - 0.5, 79.5), 0.0, 1.0) : 0.0;
      const double v = 60.0 + 50.0 * bright;
      grey.at<float>(y, x) = static_cast<float>(v + rng.Normal());
    }
  return grey;
}

TEST(LegDetectorTest, PairedEdgePointsRecoverAnOutlineBesideAMirroredEdge) {
  const cv::Mat image = MirroredEdgeImage();
  for (const DetectorKind kind : {DetectorKind::kDevernayTls, DetectorKind::kModelStep}) {
    DetectorOptions o;
    o.kind = kind;
    o.width_rescue = false;  // the pairs alone
    const std::vector<LegObservation> first = DetectLegs(image, Camera(), {ExactPrediction()}, 0.01, o);
    ASSERT_EQ(first.size(), 1u);
    EXPECT_EQ(first[0].status, LegStatus::kInconsistentWidth) << ToString(kind);
    o.pair_width_px = 0.5;
    const std::vector<LegObservation> obs = DetectLegs(image, Camera(), {ExactPrediction()}, 0.01, o);
    ASSERT_EQ(obs.size(), 1u);
    std::printf("%s with pairing: %s\n", ToString(kind), ToString(obs[0].status));
    ASSERT_EQ(obs[0].status, LegStatus::kOk) << ToString(kind) << ": " << ToString(obs[0].reason);
    for (size_t i = 0; i < 2; ++i) {
      const Eigen::Vector3d& l = obs[0].lines[i].line;
      for (const double y : {30.0, 90.0, 150.0, 210.0}) {
        const double x_true = i == 0 ? 79.5 : 99.5;
        const double off = l.x() * x_true + l.y() * y + l.z();
        std::printf("  line %zu, row %.0f: %+.4f px from the outline\n", i, y, off);
        const double strip_depth = i == 1 ? 3.0 * std::max(0.0, y - 100.0) / 120.0 : 0.0;
        EXPECT_LT(std::abs(off), strip_depth > 0.0 ? 0.5 * strip_depth : 0.15) << ToString(kind) << ", line " << i << ", row " << y;
      }
    }
  }
}

TEST(LegDetectorTest, PairWidthOutOfRangeIsRefused) {
  DetectorOptions o;
  for (const double bad : {0.01, -0.5, 2.5, std::nan("")}) {
    o.pair_width_px = bad;
    EXPECT_NE(o.Validate().find("pair_width_px: expected 0 or in [0.05, 2]"), std::string::npos) << bad;
  }
  for (const double good : {0.0, 0.05, 0.5, 2.0}) {
    o.pair_width_px = good;
    EXPECT_EQ(o.Validate(), "") << good;
  }
}

TEST(LegDetectorTest, EdgeCandidatesOutOfRangeAreRefused) {
  DetectorOptions o;
  o.edge_candidates = 0;
  EXPECT_NE(o.Validate().find("edge_candidates"), std::string::npos);
  o.edge_candidates = 9;
  EXPECT_NE(o.Validate().find("edge_candidates"), std::string::npos);
  o.edge_candidates = 3;
  EXPECT_EQ(o.Validate(), "");
}

// The step fit's reach into the leg: 0 (the default, half_width_px) or within [1, half_width_px].
TEST(LegDetectorTest, InsideReachOutOfRangeIsRefused) {
  DetectorOptions o;
  for (const double bad : {0.5, -1.0, 4.5}) {
    o.step.inside_half_width_px = bad;
    EXPECT_NE(o.Validate().find("step.inside_half_width_px: expected 0 or in [1, 4]"), std::string::npos) << bad;
  }
  for (const double good : {0.0, 1.0, 2.0, 4.0}) {
    o.step.inside_half_width_px = good;
    EXPECT_EQ(o.Validate(), "") << good;
  }
}

}  // namespace
}  // namespace sgcal
