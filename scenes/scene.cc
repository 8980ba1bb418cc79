#include "scenes/scene.h"

#include <algorithm>
#include <cmath>

#include <fmt/format.h>

#include "scenes/kinematics.h"

namespace sgcal {

const char* ToString(Light::Type type) {
  switch (type) {
    case Light::Type::kPoint: return "point";
    case Light::Type::kArea: return "area";
    case Light::Type::kEnvironment: return "environment";
  }
  return "unknown";
}

const std::vector<std::string>& MaterialParts() {
  static const std::vector<std::string> parts = {"leg_body", "leg_rod",        "joints", "base_plate",
                                                 "effector_plate", "floor", "background"};
  return parts;
}

std::string ValidateScene(const Scene& scene) {
  const std::optional<ValidationError> e = FirstSceneProblem(scene);
  return e ? e->Message() : "";
}

std::optional<ValidationError> FirstSceneProblem(const Scene& scene) {
  if (scene.cameras.empty()) return ValidationError{"cameras", "at least one camera", "none"};
  const Platform& platform = scene.platform;
  const LegState legs = InverseKinematics(platform, platform.T_base_effector_home());
  for (size_t c = 0; c < scene.cameras.size(); ++c) {
    const Camera& cam = scene.cameras[c];
    const std::string where = fmt::format("cameras[{}]", c);
    const std::string intrinsics = cam.intrinsics.Validate();
    if (!intrinsics.empty()) {
      const auto colon = intrinsics.find(':');
      return ValidationError{where + ".intrinsics." + intrinsics.substr(0, colon), intrinsics.substr(colon + 2), ""};
    }
    for (size_t d = 0; d < c; ++d)
      if (scene.cameras[d].name == cam.name)
        return ValidationError{where + ".name", "a name no other camera has", "'" + cam.name + "'"};
    if (cam.observed_legs.empty())
      return ValidationError{where + ".observed_legs", "at least one leg index in 1..6", "none"};
    std::vector<int> seen;
    for (int leg : cam.observed_legs) {
      if (leg < 1 || leg > 6) return ValidationError{where + ".observed_legs", "leg indices in 1..6", std::to_string(leg)};
      if (std::find(seen.begin(), seen.end(), leg) != seen.end())
        return ValidationError{where + ".observed_legs", "each leg at most once", std::to_string(leg) + " twice"};
      seen.push_back(leg);
    }
    const Iso3 T_camera_base = cam.T_camera_base();
    const int w = cam.intrinsics.width, h = cam.intrinsics.height;
    for (int leg : cam.observed_legs) {
      const auto j = static_cast<size_t>(leg - 1);
      const Vec3& A = platform.A_in_base(leg - 1);
      for (double s : {platform.leg().section_start_m, platform.leg().section_end_m}) {
        const Vec3 p_camera = T_camera_base * (A + s * legs.u_in_base[j]);
        if (!(p_camera.z() > 0.01))
          return ValidationError{where + ".placement",
                                 fmt::format("a camera that looks at the platform (observed leg {} in front of it "
                                             "at the home pose)",
                                             leg),
                                 fmt::format("the leg {:.3f} m along the viewing axis (behind or at the camera)",
                                             p_camera.z())};
        const Vec2 px = cam.intrinsics.Project(p_camera);
        if (!(px.x() >= -0.5 && px.x() <= w - 0.5 && px.y() >= -0.5 && px.y() <= h - 0.5))
          return ValidationError{
              where + ".placement",
              fmt::format("observed leg {} inside the {}x{} image at the home pose", leg, w, h),
              fmt::format("its observed section reaching pixel ({:.1f}, {:.1f})", px.x(), px.y())};
      }
    }
  }
  for (size_t i = 0; i < scene.lights.size(); ++i) {
    const Light& l = scene.lights[i];
    const std::string where = fmt::format("lights[{}]", i);
    if (!(std::isfinite(l.intensity) && l.intensity >= 0.0))
      return ValidationError{where + ".intensity", "a number >= 0", fmt::format("{}", l.intensity)};
    if (!(l.color_rgb.allFinite() && l.color_rgb.minCoeff() >= 0.0 && l.color_rgb.maxCoeff() <= 1.0))
      return ValidationError{where + ".color_rgb", "three numbers in [0, 1]", ""};
    if (l.type == Light::Type::kArea && !(l.width_m > 0.0 && l.height_m > 0.0))
      return ValidationError{where + ".size_m", "a positive width and height",
                             fmt::format("[{}, {}]", l.width_m, l.height_m)};
    if (l.type == Light::Type::kArea && !(l.direction_in_base.norm() > 0.0))
      return ValidationError{where + ".direction", "a non-zero direction", "[0, 0, 0]"};
  }
  for (const auto& [part, m] : scene.materials) {
    const std::string where = "materials." + part;
    if (std::find(MaterialParts().begin(), MaterialParts().end(), part) == MaterialParts().end())
      return ValidationError{"materials", "parts among leg_body, leg_rod, joints, base_plate, effector_plate, floor, "
                                          "background", "'" + part + "'"};
    if (!(m.base_color_rgb.allFinite() && m.base_color_rgb.minCoeff() >= 0.0 && m.base_color_rgb.maxCoeff() <= 1.0))
      return ValidationError{where + ".base_color_rgb", "three numbers in [0, 1]", ""};
    if (!(m.metallic >= 0.0 && m.metallic <= 1.0))
      return ValidationError{where + ".metallic", "a number in [0, 1]", fmt::format("{}", m.metallic)};
    if (!(m.roughness >= 0.0 && m.roughness <= 1.0))
      return ValidationError{where + ".roughness", "a number in [0, 1]", fmt::format("{}", m.roughness)};
    static const std::vector<std::string> textures = {"none", "brushed", "checker", "noise"};
    if (std::find(textures.begin(), textures.end(), m.texture) == textures.end())
      return ValidationError{where + ".texture", "one of none, brushed, checker, noise", "'" + m.texture + "'"};
  }
  const std::string sensor = scene.sensor.Validate();
  if (!sensor.empty()) {
    const size_t colon = sensor.find(": expected ");
    return ValidationError{"sensor." + sensor.substr(0, colon), sensor.substr(colon + 11), ""};
  }
  return std::nullopt;
}

}  // namespace sgcal
