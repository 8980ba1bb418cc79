// `sgcal detect`: leg outlines and axes for every frame of a dataset
// (conventions.md "Observations"), with optional overlays like the paper's
// Figure 4 (edge points and fitted lines over the image).
//
// A frame needs its image and its frame JSON (the truth file of `sgcal
// render`, or one written by hand for real images) giving `camera` (name, K,
// distortion, width, height), `camera_placement`, `pose_index`, `shot_index`
// and `encoder_readings`. The a priori model (--scene, else the dataset's
// scene.yaml) with the nominal placement of that camera predicts where each
// observed leg is (vision/prediction.h); no ground-truth geometry is used.
#pragma once

#include <functional>
#include <string>

#include "vision/leg_detector.h"

namespace sgcal {

struct DetectSummary {
  int frames = 0, legs = 0, legs_ok = 0;
  double seconds = 0.0;
  std::string BriefReport() const;
};

DetectSummary DetectDataset(const std::string& dataset_dir, const std::string& scene_file, const DetectorOptions& options,
                            const std::string& out_json, const std::string& overlay_dir,
                            const std::function<void(int, int)>& progress = {}, int threads = 2);

}  // namespace sgcal
