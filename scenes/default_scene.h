// The built-in default scene `deltalab`: a small educational 6-6 platform of
// the Deltalab kind used in the paper (Renaud et al. 2003, Fig. 3), whose
// geometry is not published. The dimensions below are our choice, documented
// in docs/default-scene.md:
//  - base joints A_j on a 0.200 m circle at -15, 15, 105, 135, 225, 255 deg;
//  - effector joints B_j on a 0.120 m circle at -45, 45, 75, 165, 195, 285 deg;
//  - home pose 0.300 m above the base, legs about 0.321 m between joint centres;
//  - encoder offsets q0 = 0.270 m, stroke [0, 0.100] m, joint limits 0.8 rad;
//  - observed leg section: the actuator body, radius 0.010 m, from 0.030 to
//    0.220 m along the leg from A_j;
//  - L = 3 cameras (1024x768, 6 mm lens, 4.65 um pixels, fx = fy = 1290.3 px)
//    0.75 m from the axis at azimuths 0, 120, 240 deg, 0.20 m high, aimed at
//    (0, 0, 0.15) m, each measuring the four legs that face it;
//  - the paper's pose plan: 15 poses with extreme leg lengths.
#pragma once

#include "scenes/scene.h"

namespace sgcal {

inline constexpr const char* kDefaultSceneName = "deltalab";

PlatformSpec DeltalabPlatformSpec();
Scene DefaultScene();

// deltalab's three lights (a point light, an area light, the environment) for
// a platform `scale` times its size: positions and area-light sizes times
// scale, point intensity times scale^2, so the irradiance on the legs stays
// the same. A scene file without a `lights` key gets
// DefaultLights(LightScale(platform)).
std::vector<Light> DefaultLights(double scale);
// The platform's base joint circle (largest |A_j| in the base plane) over deltalab's 0.200 m.
double LightScale(const Platform& platform);

// The paper's set-up (section 4.1): `count` cameras evenly spaced in azimuth
// (starting at azimuth_start_rad), each at `distance_m` from the vertical axis
// and `height_m` above the base, aimed at `target_in_base`, each measuring the
// `legs_per_camera` legs whose observed sections are nearest to it.
std::vector<Camera> CameraRing(const Platform& platform, const PinholeIntrinsics& intrinsics, int count,
                               double azimuth_start_rad, double distance_m, double height_m,
                               const Vec3& target_in_base, int legs_per_camera);

}  // namespace sgcal
