// The dataset files (conventions.md, "Rendered dataset"): the manifest that
// lists the frames, and each frame's JSON: the truth of a rendered frame
// ("sgcal-truth"), or the frame file of an imported real image
// ("sgcal-frame", docs/commands/import.md). Both hold what detection needs:
// the camera (name, K, distortion, size), the placement, pose and shot
// indices and the encoder readings; a truth file holds the exact geometry too.
//
// This is the one reader (and writer) of these files: `sgcal render`,
// `sgcal import` and `sgcal detect` all go through it.
#pragma once

#include <cstdint>
#include <optional>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "scenes/camera.h"
#include "scenes/geometry.h"

namespace sgcal {

// What every frame JSON says about its image.
struct FrameInfo {
  std::string id;
  std::string camera_name;
  PinholeIntrinsics intrinsics;
  int camera_placement = 0;  // alpha, 0-based
  int pose_index = 0;        // k, 0-based
  int shot_index = 0;
  PerLeg<double> encoder_readings_m{};
  std::optional<int> image_bits;  // "image": {"bits": N}, the significant bits of the stored values
};

// One frame of a manifest; paths relative to the dataset folder.
struct DatasetEntry {
  std::string id;
  std::string image;
  std::string frame;  // the frame JSON: "truth" for rendered frames, "frame" for imported ones
  bool frame_is_truth = true;
  std::string camera;
  int camera_placement = 0, pose_index = 0, shot_index = 0;
  std::string depth, mask, exr;  // optional extras of rendered frames ("" when absent)
};

struct DatasetManifest {
  std::string dir;     // the dataset folder, as given
  std::uint64_t seed = 0;
  std::string scene;   // the scene file beside the manifest ("scene.yaml")
  double joint_clearance_m = 0.0;  // rendered with joint clearance (render/dataset.h); written only when > 0
  std::vector<DatasetEntry> frames;
  std::string manifest_path() const;
  std::string Path(const std::string& relative) const;  // dir / relative
};

// Reads DIR/manifest.json; InputError naming the file and field.
DatasetManifest ReadDatasetManifest(const std::string& dataset_dir);
nlohmann::json DatasetManifestJson(const DatasetManifest& manifest);

// Reads the camera, indices and encoder readings of a frame JSON (either kind).
FrameInfo ReadFrameInfo(const std::string& path);

// The camera as frame JSONs hold it: {"name", "K", "distortion", "width", "height"}.
nlohmann::json CameraJson(const std::string& name, const PinholeIntrinsics& intrinsics);
// The fields of FrameInfo as a frame JSON holds them, with the given "format"
// ("sgcal-truth" adds its geometry to this; "sgcal-frame" is this alone).
nlohmann::json FrameInfoJson(const FrameInfo& frame, const std::string& format);

}  // namespace sgcal
