// A rendered dataset (conventions.md, "Rendered dataset"): for every camera
// placement, every pose of the scene's plan and every shot, an image, its
// exact truth JSON, optionally depth and leg masks and a linear EXR; then
// manifest.json and the resolved scene (scene.yaml) beside it.
//
// Nothing half-written: everything goes to a staging folder beside OUT,
// which replaces OUT only when the whole dataset is complete (a failed run
// leaves OUT as it was); a folder that is not an earlier `sgcal render`
// output is not replaced (io/output_dir.h). Every file inside is itself
// written atomically.
#pragma once

#include <cstdint>
#include <cstddef>
#include <functional>
#include <string>

#include "io/dataset_file.h"
#include "io/image_io.h"
#include "io/output_dir.h"
#include "render/renderer.h"

namespace sgcal {

struct DatasetOptions {
  RenderOptions render;
  int shots = 1;                 // images per pose and placement (shot_index 0..shots-1)
  std::string image_format = "png";  // png | tiff
  bool exr = false;              // also the linear luminance as 32-bit float EXR
  int threads = 2;               // sensor + encoding workers; the bytes do not depend on it
  double encoder_noise_m = 0.0;  // encoder readings = true + uniform noise in [-e, e]
  // Joint clearance (scenes/joint_clearance.h): at each pose every joint centre is displaced within a ball of
  // this radius (seeded by the scene's seed and the pose, the same for every placement and shot); the images,
  // the truth (A_camera, B_camera, leg lengths) and the encoder readings follow the displaced centres. 0: none.
  double joint_clearance_m = 0.0;
  OutputOptions output{"--out", "render", false, {}};  // the output folder's rules (io/output_dir.h)
  // For a caller that reads frames while the rest still render (`sgcal run`
  // detects them meanwhile). frame_written(index, root_dir, entry, image) is
  // called once per frame, from a worker thread and in any order, as soon as
  // the frame's image and truth are on disk under root_dir (the staging
  // folder; index = the frame's place in the manifest); `image` holds the
  // pixels as ReadGrayImage gives them back from the file (bits 8 or 16;
  // the caller may keep them), so it need not decode the file again. before_commit() is called
  // once, after the last frame_written and before the staging folder becomes
  // out_dir: whatever reads the staged files must be done when it returns.
  // It is not called when rendering fails. Both may be empty.
  std::function<void(std::size_t index, const std::string& root_dir, const DatasetEntry& entry, GrayImage&& image)>
      frame_written;
  std::function<void()> before_commit;
  std::string Validate() const;  // empty when usable
};

struct DatasetSummary {
  int frames = 0;
  int legs_in_view = 0;
  int legs_total = 0;
  double seconds = 0.0;
  std::string renderer;
  std::string BriefReport() const;
};

// Renders `scene` (its seed drives the pose plan and all noise) into out_dir.
// Throws InputError for an unusable out_dir or options, RunError when
// rendering fails; `progress(done, total)` is called after each frame.
DatasetSummary WriteDataset(const Scene& scene, const DatasetOptions& options, const std::string& out_dir,
                            const std::function<void(int, int)>& progress = {});

}  // namespace sgcal
