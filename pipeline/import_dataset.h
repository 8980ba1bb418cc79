// `sgcal import`: a dataset from a real camera's images, so that `sgcal
// detect` and `sgcal calibrate` run on it exactly as on a rendered one
// (docs/commands/import.md).
//
// In:
//  - a folder of images (PNG or TIFF, 8 or 16 bit, mono or colour; colour is
//    converted to its BT.601 luma);
//  - a CSV of encoder readings, one row per image, with a header naming at
//    least the columns image, camera_placement, pose_index, shot_index,
//    q1_m ... q6_m (image relative to the images folder; readings in metres);
//  - the camera's intrinsics as OpenCV's calibrateCamera tools write them
//    with cv::FileStorage (YAML or JSON): camera_matrix (3x3),
//    distortion_coefficients (4 or 5 values k1 k2 p1 p2 [k3]; more only when
//    the rest are zero), image_width / image_height (else taken from the
//    first image);
//  - the camera name of each placement (the scene's cameras, in order).
// Out: DATASET/manifest.json, DATASET/frames/<id>.json (format "sgcal-frame":
// camera, indices, encoder readings, image bits; io/dataset_file.h),
// DATASET/images/<camera>/p<pose>_s<shot>.png (grey, same bit depth) and,
// when a scene is given, DATASET/scene.yaml.
#pragma once

#include <string>
#include <vector>

#include "scenes/camera.h"
#include "scenes/scene.h"

namespace sgcal {

struct ImportOptions {
  std::string images_dir;
  std::string encoders_csv;
  std::string camera_file;              // cv::FileStorage YAML or JSON
  std::vector<std::string> placements;  // camera name of placement 0, 1, ...
  std::string Validate() const;
};

struct ImportSummary {
  int frames = 0;
  int placements = 0, poses = 0;
  PinholeIntrinsics intrinsics;
  std::string BriefReport() const;
};

// Reads the camera file (InputError naming the file and the field).
PinholeIntrinsics ReadOpenCvCamera(const std::string& path);

// Writes the dataset into `out_dir` (a folder the caller owns, e.g. a staging
// folder); `scene` (optional, may be null) is saved beside it as scene.yaml.
// InputError naming the file, row and column for bad input.
ImportSummary ImportDataset(const ImportOptions& options, const Scene* scene, const std::string& out_dir);

}  // namespace sgcal
