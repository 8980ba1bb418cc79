// Model-free leg candidates: pairs of long, nearly parallel lines, for images
// without an a priori model (issue "Vision", leg association).
//
// Canny edges -> probabilistic Hough segments (OpenCV) -> segments merged
// into lines (same angle within merge_angle_deg, same offset within
// merge_offset_px) -> pairs of lines within pair_angle_deg of each other, a
// gap of [min_gap_px, max_gap_px] and overlapping over at least
// min_overlap of the shorter one. Each pair becomes a PredictedLeg that
// DetectLegs then fits with sub-pixel edges, so the lines are as precise as
// with a model. Orientation (conventions.md, eq. 5): the pixels between the two
// lines are the cylinder's inside, so h1.r > 0 > h2.r for their rays r; of the
// two orderings left, u is taken to point up the image (towards smaller v),
// i.e. from base to effector for an upright camera; without a model the
// leg's number is unknown (candidates are numbered 1, 2, ... by length).
#pragma once

#include <string>
#include <vector>

#include <opencv2/core.hpp>

#include "scenes/camera.h"
#include "vision/leg_detector.h"

namespace sgcal {

struct ModelFreeOptions {
  double min_length_px = 120.0;   // shortest outline kept
  double merge_angle_deg = 1.0;
  double merge_offset_px = 2.0;
  double pair_angle_deg = 4.0;    // perspective makes the outlines converge slightly
  double min_gap_px = 6.0;
  double max_gap_px = 80.0;
  double min_overlap = 0.6;
  int max_candidates = 12;
  std::string Validate() const;
};

std::vector<PredictedLeg> FindParallelLinePairs(const cv::Mat& grey, const PinholeIntrinsics& intrinsics,
                                                const ModelFreeOptions& options = {});

}  // namespace sgcal
