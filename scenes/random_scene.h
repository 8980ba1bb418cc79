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

#include "scenes/scene.h"

namespace sgcal {

struct RandomSceneOptions {
  double min_size_m = 0.1;  // base joint circle diameter
  double max_size_m = 1.5;
  std::string Validate() const;
};

// Deterministic in (seed, options). InputError for bad options; RunError when
// no valid scene comes out of 50 draws (never seen with the defaults).
Scene RandomScene(std::uint64_t seed, const RandomSceneOptions& options = {});

}  // namespace sgcal
