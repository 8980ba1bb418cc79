// Varied scenes for the generalisation suite (`sgcal scene random`): a seeded
// draw of platform, cameras, lens, lights, materials and pose plan, so that
// the whole chain is tried on set-ups it was never tuned on.
//
// With D the base joint circle's diameter (log-uniform in [min, max]_size_m),
// r = D / 2 and every length of deltalab's proportions (scenes/default_scene.h)
// scaled by r and jittered:
//  - base joints in three pairs around 0/120/240 deg (half-gap 6-25 deg),
//    effector joints on 0.45-0.75 r in pairs around 60/180/300 deg; with
//    probability 1/2 non-planar joints (z jitter up to 0.08 r per joint);
//  - home height 1.2-1.8 r; stroke 0.5 r, q0_j = |B_j - A_j| at home - stroke/2;
//  - leg radius 0.035-0.065 r, observed section 10 %-68 % of the home length;
//  - 3-6 cameras on a ring (azimuth offset random), lens 4-16 mm on a 4.65 um
//    1024x768 sensor, at the distance that frames the platform, each measuring
//    its 4 nearest legs (3 with 5-6 cameras); with probability 1/2 OpenCV
//    distortion (k1 in [-0.12, 0.04], k2 in [-0.02, 0.03], p1, p2 within 5e-4);
//  - deltalab's lights scaled to the platform, intensities x 0.5-2, positions
//    jittered; leg, floor, background and plate materials drawn;
//  - the paper's extreme-leg plan (15 poses) or a random-workspace plan (20).
// Every draw passes ValidateScene (a camera that does not see its legs at home
// is moved back until it does).
#pragma once

#include <cstdint>
#include <string>
#include <vector>

#include "scenes/scene.h"

namespace sgcal {

// A closed range [min, max] of one drawn quantity (uniform unless said).
struct DrawRange {
  double min = 0.0, max = 0.0;
};

// Every range of the draw; the defaults are the ones above (and the
// randomisation spec's of `sgcal dataset`, scenes/dataset_spec.h).
struct RandomSceneOptions {
  double min_size_m = 0.1;  // base joint circle diameter D, log-uniform in [min, max]
  double max_size_m = 1.5;
  DrawRange joint_half_gap_deg{6.0, 25.0};         // half the angle between the two joints of a pair
  DrawRange effector_radius_fraction{0.45, 0.75};  // of r = D / 2
  double non_planar_probability = 0.5;             // joints off their plate's plane
  double non_planar_z_fraction = 0.08;             // up to this times r, per joint
  DrawRange home_height_fraction{1.2, 1.8};        // of r
  DrawRange leg_radius_fraction{0.035, 0.065};     // of r
  DrawRange rod_radius_ratio{0.5, 0.5};            // piston rod radius over leg radius (drawn only when min < max)
  int min_cameras = 3, max_cameras = 6;
  DrawRange focal_length_mm{4.0, 16.0};
  double pixel_pitch_um = 4.65;
  int width = 1024, height = 768;
  double distortion_probability = 0.5;
  DrawRange k1{-0.12, 0.04}, k2{-0.02, 0.03};
  double tangential_max = 5e-4;                    // |p1|, |p2|
  DrawRange camera_height_fraction{0.3, 0.9};      // of the home height
  DrawRange light_intensity_scale{0.5, 2.0};
  double light_position_jitter_fraction = 1.0;     // of r, per axis (half in z)
  DrawRange leg_grey{0.3, 0.9}, leg_metallic{0.0, 1.0}, leg_roughness{0.2, 0.8};
  DrawRange floor_grey{0.1, 0.7}, background_grey{0.02, 0.3};
  std::vector<std::string> leg_textures{"none", "brushed", "noise"};    // drawn uniformly
  std::vector<std::string> floor_textures{"none", "checker", "noise"};
  std::string Validate() const;
};

// Deterministic in (seed, options). InputError for bad options; RunError when
// no valid scene comes out of 50 draws (never seen with the defaults).
Scene RandomScene(std::uint64_t seed, const RandomSceneOptions& options = {});

}  // namespace sgcal
