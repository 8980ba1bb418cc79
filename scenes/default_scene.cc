#include "scenes/default_scene.h"

#include <algorithm>
#include <cmath>
#include <numeric>

#include "scenes/errors.h"
#include "scenes/kinematics.h"

namespace sgcal {
namespace {
double Deg(double d) { return d * M_PI / 180.0; }
Vec3 OnCircle(double radius, double angle_deg, double z = 0.0) {
  return {radius * std::cos(Deg(angle_deg)), radius * std::sin(Deg(angle_deg)), z};
}
}  // namespace

PlatformSpec DeltalabPlatformSpec() {
  PlatformSpec s;
  s.name = kDefaultSceneName;
  const double base_deg[6] = {-15, 15, 105, 135, 225, 255};
  const double effector_deg[6] = {-45, 45, 75, 165, 195, 285};
  for (size_t j = 0; j < 6; ++j) {
    s.A_in_base[j] = OnCircle(0.200, base_deg[j]);
    s.B_in_effector[j] = OnCircle(0.120, effector_deg[j]);
    s.q0_m[j] = 0.270;
  }
  s.q_min_m = 0.0;
  s.q_max_m = 0.100;
  s.leg = LegShape{.radius_m = 0.010, .section_start_m = 0.030, .section_end_m = 0.220,
                   .rod_radius_m = 0.005, .joint_radius_m = 0.012};
  s.plates = PlateShape{.base_radius_m = 0.26, .base_thickness_m = 0.012, .effector_radius_m = 0.15,
                        .effector_thickness_m = 0.010};
  s.joint_limits = JointLimits{.base_max_rad = 0.8, .effector_max_rad = 0.8};
  s.T_base_effector_home = MakeIso3(Mat3::Identity(), Vec3(0.0, 0.0, 0.300));
  return s;
}

std::vector<Camera> CameraRing(const Platform& platform, const PinholeIntrinsics& intrinsics, int count,
                               double azimuth_start_rad, double distance_m, double height_m,
                               const Vec3& target_in_base, int legs_per_camera) {
  SGCAL_CHECK(count >= 1 && legs_per_camera >= 1 && legs_per_camera <= 6, "bad camera ring");
  const LegState legs = InverseKinematics(platform, platform.T_base_effector_home());
  std::vector<Camera> cameras;
  for (int c = 0; c < count; ++c) {
    const double az = azimuth_start_rad + 2.0 * M_PI * c / count;
    const Vec3 eye(distance_m * std::cos(az), distance_m * std::sin(az), height_m);
    const auto T = LookAt(eye, target_in_base, Vec3::UnitZ());
    SGCAL_CHECK(T.has_value(), "camera ring looks straight up or down");
    // Nearest legs by the distance from the eye to the middle of the observed section.
    std::array<double, 6> dist{};
    const double mid = 0.5 * (platform.leg().section_start_m + platform.leg().section_end_m);
    for (size_t j = 0; j < 6; ++j)
      dist[j] = (platform.A_in_base(static_cast<int>(j)) + mid * legs.u_in_base[j] - eye).norm();
    std::array<int, 6> order{};
    std::iota(order.begin(), order.end(), 0);
    std::stable_sort(order.begin(), order.end(), [&](int a, int b) { return dist[static_cast<size_t>(a)] < dist[static_cast<size_t>(b)]; });
    Camera cam;
    cam.name = "cam" + std::to_string(c + 1);
    cam.intrinsics = intrinsics;
    cam.T_base_camera = *T;
    for (int i = 0; i < legs_per_camera; ++i) cam.observed_legs.push_back(order[static_cast<size_t>(i)] + 1);
    std::sort(cam.observed_legs.begin(), cam.observed_legs.end());
    cameras.push_back(cam);
  }
  return cameras;
}

double LightScale(const Platform& platform) {
  double r = 0.0;
  for (int j = 0; j < 6; ++j) r = std::max(r, platform.A_in_base(j).head<2>().norm());
  return r / 0.200;  // deltalab's base joint circle
}

std::vector<Light> DefaultLights(double scale) {
  SGCAL_CHECK(scale > 0.0 && std::isfinite(scale), "light scale must be positive");
  const double s = scale;
  std::vector<Light> lights;
  lights.push_back(Light{.type = Light::Type::kPoint, .position_in_base = s * Vec3(0.6, -0.4, 1.2),
                         .direction_in_base = {0, 0, -1}, .width_m = 0, .height_m = 0,
                         .color_rgb = {1.0, 0.97, 0.92}, .intensity = 4.0 * s * s});
  lights.push_back(Light{.type = Light::Type::kArea, .position_in_base = s * Vec3(-0.5, 0.5, 1.5),
                         .direction_in_base = {0.3, -0.3, -1.0}, .width_m = 0.6 * s, .height_m = 0.6 * s,
                         .color_rgb = {0.9, 0.95, 1.0}, .intensity = 6.0});
  lights.push_back(Light{.type = Light::Type::kEnvironment, .position_in_base = {0, 0, 0},
                         .direction_in_base = {0, 0, -1}, .width_m = 0, .height_m = 0,
                         .color_rgb = {1.0, 1.0, 1.0}, .intensity = 1.0});
  return lights;
}

Scene DefaultScene() {
  Platform platform = Platform::Create(DeltalabPlatformSpec());
  const PinholeIntrinsics intrinsics = PinholeIntrinsics::FromFocalLength(6.0, 4.65, 1024, 768);
  std::vector<Camera> cameras = CameraRing(platform, intrinsics, 3, 0.0, 0.75, 0.20, Vec3(0.0, 0.0, 0.15), 4);

  const std::vector<Light> lights = DefaultLights(1.0);

  std::map<std::string, Material> materials = {
      {"leg_body", {.base_color_rgb = {0.80, 0.80, 0.82}, .metallic = 0.9, .roughness = 0.35, .texture = "brushed"}},
      {"leg_rod", {.base_color_rgb = {0.95, 0.95, 0.95}, .metallic = 1.0, .roughness = 0.12, .texture = "none"}},
      {"joints", {.base_color_rgb = {0.55, 0.55, 0.58}, .metallic = 1.0, .roughness = 0.30, .texture = "none"}},
      {"base_plate", {.base_color_rgb = {0.12, 0.12, 0.13}, .metallic = 0.0, .roughness = 0.60, .texture = "noise"}},
      {"effector_plate", {.base_color_rgb = {0.10, 0.22, 0.55}, .metallic = 0.0, .roughness = 0.45, .texture = "none"}},
      {"floor", {.base_color_rgb = {0.45, 0.45, 0.43}, .metallic = 0.0, .roughness = 0.85, .texture = "checker"}},
      {"background", {.base_color_rgb = {0.06, 0.06, 0.065}, .metallic = 0.0, .roughness = 1.0, .texture = "none"}},
  };

  PosePlan plan;
  plan.kind = PosePlan::Kind::kExtremeLegLengths;
  plan.count = 15;
  plan.band_fraction = 0.1;
  plan.workspace.stroke_margin_m = 0.001;
  plan.workspace.min_rcond = 1e-3;

  return Scene{.name = kDefaultSceneName, .seed = 1, .platform = platform, .cameras = cameras,
               .lights = lights, .materials = materials, .pose_plan = plan, .sensor = SensorOptions{}, .distractors = {}};
}

}  // namespace sgcal
