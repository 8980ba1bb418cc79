// Detection against the exact ground truth of a rendered dataset (the run
// report's "detection_truth"): recall, precision and outline accuracy, per
// issue 11's definitions.
//
// For every observed leg of every frame, the truth (render/ground_truth.h)
// says visible (`ok`: both outlines visible over a usable length), fully
// visible (both visible fractions 1), or hidden (occluded, out of view, behind
// the camera). The outline contrast of a fully visible leg is measured on the
// image itself, at the true outlines (ideal image: undistorted when the lens
// has distortion): the median |I(inside) - I(outside)| 3 px either side, over
// the image noise sigma (vision/subpixel_edges.h, ImageNoiseSigma).
//  - recall_strong: detected `ok` among fully visible legs with contrast >= 5x noise;
//  - ok_on_occluded / ok_on_out_of_view: legs reported `ok` that the truth marks hidden;
//  - offset_rms_px: the detected lines' distance to the true ones at 1/4, 1/2
//    and 3/4 of the true segment, over legs detected ok and visible;
//    offset_mean_outward_px the same distances signed, outward positive (a bias).
#pragma once

#include <map>
#include <string>
#include <utility>
#include <vector>

#include <nlohmann/json.hpp>
#include <opencv2/core.hpp>

#include "io/dataset_file.h"
#include "io/observations.h"

namespace sgcal {

struct DetectionTruthSummary {
  int frames = 0, observed = 0;
  int visible = 0, visible_found = 0;
  int fully_visible = 0, strong = 0, strong_found = 0;  // strong: fully visible, contrast >= 5x noise
  int hidden = 0, ok_on_occluded = 0, ok_on_out_of_view = 0;
  int offset_samples = 0;
  double offset_rms_px = 0.0, offset_median_px = 0.0, offset_max_px = 0.0;
  double offset_mean_outward_px = 0.0;  // signed mean: > 0 when the detected legs are wider than the truth
  // The uncertainty the detector reported for the same samples' lines (line_uncertainty.sigma_offset_px).
  double sigma_offset_rms_px = 0.0, sigma_offset_median_px = 0.0;
  std::map<std::string, int> strong_missed;  // detector's status (reason) -> count
  double recall_strong() const { return strong ? static_cast<double>(strong_found) / strong : 1.0; }
  nlohmann::json ToJson() const;
  std::string BriefReport() const;
};

// InputError naming the file for a truth file that cannot be read; frames of
// `observations` without truth (imported images) are skipped. The frames are read by `threads` workers;
// the summary is the same, bit for bit, at any count.
DetectionTruthSummary EvaluateDetectionAgainstTruth(const DatasetManifest& dataset, const ObservationSet& observations,
                                                    int threads = 1);

// The same in parts, for frames scored as they are detected (`sgcal run`,
// pipeline/background_detection.h): one frame's share (its truth and image
// read under dataset.dir; entry null or not a rendered frame: not counted;
// `grey`, when not empty, the image already read: vision/detect_dataset.h's
// grey_at_file_depth), then the shares summed in frame order, the same bits
// as above.
struct DetectionTruthFrame {
  bool counted = false;  // a frame with truth
  int observed = 0, visible = 0, visible_found = 0, fully_visible = 0, strong = 0, strong_found = 0, hidden = 0;
  int ok_on_occluded = 0, ok_on_out_of_view = 0;
  std::vector<std::pair<double, double>> offsets;  // (distance, signed outward distance)
  std::vector<double> sigmas;
  std::vector<std::string> strong_missed;
};
DetectionTruthFrame EvaluateFrameAgainstTruth(const DatasetManifest& dataset, const DatasetEntry* entry,
                                              const FrameObservation& frame, const cv::Mat& grey = cv::Mat());
DetectionTruthSummary SumDetectionTruth(const std::vector<DetectionTruthFrame>& frames);

}  // namespace sgcal
