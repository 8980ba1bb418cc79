// Detection over a dataset (`sgcal detect`): every frame's image and frame
// JSON (io/dataset_file.h: a rendered frame's truth, or an imported real
// image's frame file) in, the observations file (io/observations.h) out, and
// optional overlays like the paper's Figure 4 (edge points and fitted lines
// over the image).
//
// A frame's camera name picks the scene's camera placement; the frame's own
// K and distortion replace the scene's intrinsics. The a priori model (the
// scene's platform) with that nominal placement and the frame's encoder
// readings predicts where each observed leg is (vision/prediction.h); no
// ground-truth geometry is used.
#pragma once

#include <functional>
#include <string>
#include <vector>

#include <opencv2/core.hpp>

#include "io/dataset_file.h"
#include "io/image_io.h"
#include "io/observations.h"
#include "scenes/scene.h"
#include "vision/leg_detector.h"

namespace sgcal {

struct DetectDatasetOptions {
  DetectorOptions detector;
  std::string overlay_dir;  // "" : no overlays; else one PNG per frame, named by its id
  int threads = 2;          // frames in parallel; the output does not depend on it
  std::string Validate() const;
};

struct DetectSummary {
  int frames = 0, legs = 0, legs_ok = 0;
  double seconds = 0.0;
  std::string BriefReport() const;
};

// Detects every frame of `dataset` with the a priori model of `scene`, and
// writes the observations to `out_json` (atomically). InputError naming the
// file and field for a bad frame; `progress(done, total)` after each frame,
// in frame order.
DetectSummary DetectDataset(const DatasetManifest& dataset, const Scene& scene, const DetectDatasetOptions& options,
                            const std::string& out_json, const std::function<void(int, int)>& progress = {});

// The same in parts, for frames detected as they arrive (`sgcal run` detects
// while the rest of the dataset renders, pipeline/background_detection.h):
//  - CreateOverlayFolder: the overlay folder, if any, before the first frame;
//  - DetectDatasetFrame: one frame whose files lie under dataset.dir (e.g. a
//    dataset's staging folder), from any thread; InputError as above; with
//    grey_at_file_depth, also the image it read (grey levels 0..255, CV_32F,
//    scaled by the file's bit depth; empty when the frame JSON gave another);
//    with `pixels`, the image file's content already in memory (as
//    ReadGrayImage returns it: WriteDataset's frame_written hands it over);
//  - SaveDatasetObservations: the observations file of frames[f] =
//    DetectDatasetFrame(dataset.frames[f]), the same bytes as DetectDataset.
void CreateOverlayFolder(const DetectDatasetOptions& options);
FrameObservation DetectDatasetFrame(const DatasetManifest& dataset, const DatasetEntry& entry, const Scene& scene,
                                    const DetectDatasetOptions& options, cv::Mat* grey_at_file_depth = nullptr,
                                    const GrayImage* pixels = nullptr);
DetectSummary SaveDatasetObservations(const DatasetManifest& dataset, std::vector<FrameObservation> frames,
                                      const DetectDatasetOptions& options, const std::string& out_json);

}  // namespace sgcal
