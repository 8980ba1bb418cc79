// Before rendering a dataset: does light make every observed leg stand out of
// the sensor noise? A scene with no light, or legs as dark as their backdrop,
// otherwise renders for minutes and then finds no leg.
//
// The check renders the home pose once per camera (photoreal, 1 sample per
// pixel, no distortion: the contrast does not depend on it), takes the
// sensor's mean signal in DN (render/sensor_model.h, MeanSignalDn), and for
// each observed leg whose truth status is `ok` samples both outline lines at
// nine points of the observed section, d = min(2.5 px, 0.3 x the leg's image
// width) inside and outside each line (pixels where the truth mask shows the
// leg inside and not outside). A line's contrast is the median |inside -
// outside|; a leg's is the smaller of its two lines'. The noise is the
// temporal noise of the sensor at the mean of the two levels:
//   sigma_DN^2 = (K^2 (e + sigma_dark^2 + sigma_dsnu^2) + 1/12) / N,
// e = (level - black) / K electrons, K the gain, N the exposures averaged
// (quantisation only, 1/12 DN^2, when the sensor adds no noise).
#pragma once

#include <string>
#include <vector>

#include "render/renderer.h"
#include "scenes/scene.h"

namespace sgcal {

struct LegContrast {
  int camera = 0;            // 0-based placement
  int leg = 0;               // 1..6
  bool measured = false;     // false: hidden, out of view or too few clean samples at the home pose
  double contrast_dn = 0.0;  // the smaller of the two lines' median |inside - outside|
  double noise_dn = 0.0;     // temporal noise at the mean level
  double ratio() const { return noise_dn > 0.0 ? contrast_dn / noise_dn : 0.0; }
};

struct ContrastCheckOptions {
  double warn_below_ratio = 5.0;  // a warning for a leg under this contrast / noise
  double fail_below_ratio = 1.0;  // a camera none of whose legs reaches it is refused
  int shadow_map_size = 1024;
  GlBackend backend = GlBackend::kOsmesa;
  bool reflections = false;       // RenderOptions::reflections, as the dataset will be rendered
  std::string scene_file;         // for messages: the scene's file (empty: "scene 'NAME'")
  std::string Validate() const;   // empty when usable
};

struct ContrastReport {
  std::vector<LegContrast> legs;      // one per (camera, observed leg)
  std::vector<std::string> warnings;  // "leg 4 on camera cam2: ..."
};

// Photoreal scenes only (flat shading has fixed contrast). Throws InputError
// naming the scene file and its field 'lights' when on some camera no measured observed
// leg reaches fail_below_ratio (with the best leg's figures), RunError when
// the renderer is missing.
ContrastReport CheckOutlineContrast(const Scene& scene, const ContrastCheckOptions& options = {});

}  // namespace sgcal
