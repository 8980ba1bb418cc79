// The world as data: a platform, camera placements, lights, materials and a
// pose plan. Loaded from YAML (scene_yaml.h) or built in (default_scene.h).
#pragma once

#include <cstdint>
#include <map>
#include <string>
#include <vector>

#include "scenes/camera.h"
#include "scenes/platform.h"
#include "scenes/platform_solids.h"
#include "scenes/pose_plan.h"
#include "scenes/sensor.h"

namespace sgcal {

struct Light {
  enum class Type { kPoint, kArea, kEnvironment };
  Type type = Type::kPoint;
  Vec3 position_in_base{0.0, 0.0, 1.0};  // point, area (centre)
  Vec3 direction_in_base{0.0, 0.0, -1.0};  // area: the way it shines
  double width_m = 0.0, height_m = 0.0;  // area
  Vec3 color_rgb{1.0, 1.0, 1.0};         // linear RGB, each in [0, 1]
  double intensity = 1.0;                // W/sr (point), W/(m^2 sr) (area, environment)
};

const char* ToString(Light::Type type);

// A physically based (metallic-roughness) material, linear RGB.
struct Material {
  Vec3 base_color_rgb{0.5, 0.5, 0.5};
  double metallic = 0.0;   // [0, 1]
  double roughness = 0.5;  // [0, 1]
  std::string texture = "none";  // none | brushed | checker | noise
};

// The parts a scene gives materials to.
const std::vector<std::string>& MaterialParts();

struct Scene {
  std::string name;
  std::uint64_t seed = 1;
  Platform platform;
  std::vector<Camera> cameras;
  std::vector<Light> lights;
  std::map<std::string, Material> materials;  // keyed by MaterialParts()
  PosePlan pose_plan;
  SensorOptions sensor;  // one sensor model for every camera of the scene
  // Objects that are not the platform, fixed in the base frame (leg 0; materials among the
  // platform's parts): drawn, and hiding outlines in the truth, but unknown to the detector's
  // model. Drawn by `sgcal dataset` (scenes/dataset_spec.h); scene files do not hold them.
  std::vector<Solid> distractors;
};

// Checks what the pieces cannot check alone: at least one camera, legs named
// 1..6 once per camera, every observed leg's observed section in front of its
// camera and inside its image at the home pose (a camera looking away fails
// here), materials and lights in range. Returns {field, expected, got} of the
// first problem, with fields named as in the YAML file (the scene reader
// points at the YAML line with it).
std::optional<ValidationError> FirstSceneProblem(const Scene& scene);
// Like every Options struct's Validate(): empty when usable, else the message.
std::string ValidateScene(const Scene& scene);

}  // namespace sgcal
