// Helpers shared by the tests.
#pragma once

#include <string>

#include "scenes/default_scene.h"
#include "scenes/geometry.h"
#include "scenes/random.h"

namespace sgcal::testing {

inline std::string SourcePath(const std::string& relative) { return std::string(SGCAL_SOURCE_DIR) + "/" + relative; }

// A random rotation: axis uniform on the sphere, angle uniform in [0, max_angle].
inline Mat3 RandomRotation(Rng& rng, double max_angle_rad) {
  Vec3 axis(rng.Normal(), rng.Normal(), rng.Normal());
  axis.normalize();
  return ExpSO3(axis * rng.Uniform(0.0, max_angle_rad));
}

inline Iso3 RandomRigid(Rng& rng, double max_angle_rad, double max_translation_m) {
  return MakeIso3(RandomRotation(rng, max_angle_rad),
                  Vec3(rng.Uniform(-1, 1), rng.Uniform(-1, 1), rng.Uniform(-1, 1)) * max_translation_m);
}

inline double PositionError(const Iso3& a, const Iso3& b) { return (a.translation() - b.translation()).norm(); }
inline double RotationError(const Iso3& a, const Iso3& b) { return RotationAngleBetween(a.linear(), b.linear()); }

}  // namespace sgcal::testing
