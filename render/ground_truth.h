// Exact, analytic ground truth of one rendered frame (conventions.md,
// "Per-frame truth JSON"): computed from the scene's geometry, never read
// back from the renderer.
//
// Visibility of each outline line is decided analytically: points along the
// outline segment of the observed section are projected (distortion
// included) and kept when inside the image, in front of the camera, and not
// hidden by another part: the ray from the camera centre to the point is
// intersected with every other leg's cylinders, every joint ball and both
// plates. A leg is `in_view` when both its outline lines are visible over a
// usable length: at least `min_visible_px` and at least `min_visible_fraction`
// of the outline segment.
#pragma once

#include <array>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "scenes/leg_projection.h"
#include "scenes/scene.h"

namespace sgcal {

struct VisibilityOptions {
  double min_visible_px = 50.0;
  double min_visible_fraction = 0.5;
  int samples_per_line = 256;
  double image_margin_px = 2.0;  // points closer than this to the border count as out of the image
};

struct LegTruth {
  int index = 0;  // 1..6
  double radius_m = 0.0;
  Vec3 A_camera, B_camera, u_camera;
  bool projected = false;     // the outline exists (camera outside the cylinder, section in front)
  LegImage image;             // valid when projected
  std::array<double, 2> visible_fraction{};  // per outline line
  std::array<double, 2> visible_length_px{};
  // Per outline line, the visible parts of its segment, [[u0, v0], [u1, v1]]
  // each: the runs of visible samples, from the start of the first sample's
  // cell to the end of the last one's (1 / samples_per_line of the section).
  std::array<std::vector<std::array<Vec2, 2>>, 2> visible_segments_px;
  // The same runs as fractions [t0, t1] of the observed section (0 at
  // section_start, 1 at section_end): the outline point at t is
  // A + (s0 + t (s1 - s0)) u - eps_i R h_i, eps = (+1, -1).
  std::array<std::vector<std::array<double, 2>>, 2> visible_runs;
  bool in_view = false;
  std::string status;         // "ok", "out_of_view", "occluded", "too_short", "behind_camera"
};

struct FrameTruth {
  std::string id;
  int camera_placement = 0;  // alpha, 0-based index into the scene's cameras
  int pose_index = 0;        // k, 0-based
  int shot_index = 0;
  Camera camera;
  Iso3 T_camera_base = Iso3::Identity();
  Iso3 T_base_effector = Iso3::Identity();
  PerLeg<double> encoder_readings_m{};  // what the sensor reports, noise included
  PerLeg<double> leg_lengths_m{};       // true, joint centre to joint centre
  std::array<LegTruth, 6> legs;
};

FrameTruth ComputeFrameTruth(const Scene& scene, int camera_placement, int pose_index, int shot_index,
                             const Iso3& T_base_effector, const PerLeg<double>& encoder_readings_m,
                             const VisibilityOptions& options = {});

// The truth JSON of conventions.md (format "sgcal-truth", version 1): the
// frame fields of io/dataset_file.h (FrameInfoJson) plus the exact geometry.
nlohmann::json TruthToJson(const FrameTruth& truth);

}  // namespace sgcal
