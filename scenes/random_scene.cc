#include "scenes/random_scene.h"

#include <cmath>

#include <fmt/format.h>

#include "scenes/default_scene.h"
#include "scenes/errors.h"
#include "scenes/kinematics.h"
#include "scenes/random.h"

namespace sgcal {
namespace {

constexpr std::uint64_t kRandomSceneStream = 0x5c3e;

double Deg(double d) { return d * M_PI / 180.0; }
double Draw(Rng& rng, const DrawRange& range) { return rng.Uniform(range.min, range.max); }
// Drawn only when the range is open, so that the default draws stay those of earlier versions.
double RodRatio(Rng& rng, const RandomSceneOptions& o) {
  return o.rod_radius_ratio.min < o.rod_radius_ratio.max ? Draw(rng, o.rod_radius_ratio) : o.rod_radius_ratio.min;
}
const std::string& Pick(Rng& rng, const std::vector<std::string>& choices) {
  return choices[rng.UniformInt(choices.size())];
}

std::optional<Scene> DrawScene(std::uint64_t seed, int attempt, const RandomSceneOptions& o) {
  Rng rng(CounterHash(seed, kRandomSceneStream, static_cast<std::uint64_t>(attempt)), kRandomSceneStream);
  const double D = std::exp(rng.Uniform(std::log(o.min_size_m), std::log(o.max_size_m)));
  const double r = 0.5 * D;
  PlatformSpec s;
  s.name = fmt::format("random-{}", seed);
  const double base_gap = Draw(rng, o.joint_half_gap_deg), eff_gap = Draw(rng, o.joint_half_gap_deg);
  const double re = r * Draw(rng, o.effector_radius_fraction);
  const bool non_planar = rng.Uniform01() < o.non_planar_probability;
  const double h = r * Draw(rng, o.home_height_fraction);
  for (size_t j = 0; j < 6; ++j) {
    const double pair = 120.0 * static_cast<double>(j / 2), side = j % 2 == 0 ? -1.0 : 1.0;
    const double a = Deg(pair + side * base_gap + rng.Uniform(-2.0, 2.0));
    // Effector joints pair up across neighbouring base pairs, as deltalab's (B_1 at 300 + gap, B_2 at 60 - gap, ...).
    const double e_pair = 60.0 + 120.0 * static_cast<double>(((j + 5) % 6) / 2);
    const double b = Deg(e_pair + (j % 2 == 0 ? 1.0 : -1.0) * eff_gap + rng.Uniform(-2.0, 2.0));
    const double za = non_planar ? rng.Uniform(-o.non_planar_z_fraction, o.non_planar_z_fraction) * r : 0.0;
    const double zb = non_planar ? rng.Uniform(-o.non_planar_z_fraction, o.non_planar_z_fraction) * r : 0.0;
    s.A_in_base[j] = Vec3(r * std::cos(a), r * std::sin(a), za);
    s.B_in_effector[j] = Vec3(re * std::cos(b), re * std::sin(b), zb);
  }
  s.T_base_effector_home = MakeIso3(Mat3::Identity(), Vec3(0.0, 0.0, h));
  const double stroke = 0.5 * r;
  double min_home_length = 1e9;
  for (size_t j = 0; j < 6; ++j) {
    const double L = (s.T_base_effector_home * s.B_in_effector[j] - s.A_in_base[j]).norm();
    s.q0_m[j] = L - 0.5 * stroke;
    min_home_length = std::min(min_home_length, L);
  }
  s.q_min_m = 0.0;
  s.q_max_m = stroke;
  const double leg_radius = r * Draw(rng, o.leg_radius_fraction);
  s.leg = LegShape{.radius_m = leg_radius, .section_start_m = 0.10 * min_home_length,
                   .section_end_m = 0.68 * min_home_length, .rod_radius_m = RodRatio(rng, o) * leg_radius,
                   .joint_radius_m = 0.06 * r};
  s.plates = PlateShape{.base_radius_m = 1.3 * r, .base_thickness_m = 0.06 * r, .effector_radius_m = 1.25 * re,
                        .effector_thickness_m = 0.05 * r};
  s.joint_limits = JointLimits{.base_max_rad = 0.9, .effector_max_rad = 0.9};
  if (s.FirstProblem()) return std::nullopt;
  const Platform platform = Platform::Create(s);

  // Cameras: frame the platform's bounding sphere in ~75 % of the image height.
  const int count = o.min_cameras + static_cast<int>(rng.UniformInt(static_cast<std::uint64_t>(o.max_cameras - o.min_cameras + 1)));
  const double focal_mm = Draw(rng, o.focal_length_mm);
  PinholeIntrinsics k = PinholeIntrinsics::FromFocalLength(focal_mm, o.pixel_pitch_um, o.width, o.height);
  if (rng.Uniform01() < o.distortion_probability)
    k.distortion = {Draw(rng, o.k1), Draw(rng, o.k2), rng.Uniform(-o.tangential_max, o.tangential_max),
                    rng.Uniform(-o.tangential_max, o.tangential_max), 0.0};
  const double bound = std::hypot(1.3 * r, 0.6 * h);
  const double half_fov = std::atan(0.5 * k.height / k.fy);
  double distance = bound / std::tan(0.75 * half_fov);
  const double height = h * Draw(rng, o.camera_height_fraction), azimuth = Deg(rng.Uniform(0.0, 360.0));
  const int legs_per_camera = count >= 5 ? 3 : 4;
  Scene scene{.name = s.name, .seed = seed, .platform = platform, .cameras = {}, .lights = {}, .materials = {},
              .pose_plan = PosePlan{}, .sensor = SensorOptions{}, .distractors = {}};
  const double light_gain = Draw(rng, o.light_intensity_scale);
  for (Light l : DefaultLights(LightScale(platform))) {
    l.intensity *= light_gain;
    if (l.type != Light::Type::kEnvironment)
      l.position_in_base += o.light_position_jitter_fraction * r *
                           Vec3(rng.Uniform(-1.0, 1.0), rng.Uniform(-1.0, 1.0), rng.Uniform(-0.5, 0.5));
    scene.lights.push_back(l);
  }
  const double leg_grey = Draw(rng, o.leg_grey), floor_grey = Draw(rng, o.floor_grey), bg = Draw(rng, o.background_grey);
  scene.materials = {
      {"leg_body", {.base_color_rgb = Vec3::Constant(leg_grey), .metallic = Draw(rng, o.leg_metallic),
                    .roughness = Draw(rng, o.leg_roughness), .texture = Pick(rng, o.leg_textures)}},
      {"leg_rod", {.base_color_rgb = {0.95, 0.95, 0.95}, .metallic = 1.0, .roughness = 0.12, .texture = "none"}},
      {"joints", {.base_color_rgb = {0.55, 0.55, 0.58}, .metallic = 1.0, .roughness = 0.30, .texture = "none"}},
      {"base_plate", {.base_color_rgb = Vec3::Constant(rng.Uniform(0.05, 0.5)), .metallic = 0.0,
                      .roughness = 0.6, .texture = "noise"}},
      {"effector_plate", {.base_color_rgb = {rng.Uniform(0.05, 0.6), rng.Uniform(0.05, 0.6), rng.Uniform(0.05, 0.6)},
                          .metallic = 0.0, .roughness = 0.45, .texture = "none"}},
      {"floor", {.base_color_rgb = Vec3::Constant(floor_grey), .metallic = 0.0, .roughness = 0.85,
                 .texture = Pick(rng, o.floor_textures)}},
      {"background", {.base_color_rgb = Vec3::Constant(bg), .metallic = 0.0, .roughness = 1.0, .texture = "none"}},
  };
  PosePlan plan;
  if (rng.Uniform01() < 0.5) {
    plan.kind = PosePlan::Kind::kExtremeLegLengths;
    plan.count = 15;
    plan.band_fraction = 0.1;
  } else {
    plan.kind = PosePlan::Kind::kRandomWorkspace;
    plan.count = 20;
    plan.translation_half_range_m = Vec3(0.15 * r, 0.15 * r, 0.15 * r);
    plan.rotation_half_range_rad = Vec3(0.12, 0.12, 0.2);
  }
  plan.workspace.stroke_margin_m = 0.005 * stroke;
  plan.workspace.min_rcond = 1e-3;
  scene.pose_plan = plan;
  scene.sensor = SensorOptions{};
  for (int tries = 0; tries < 8; ++tries, distance *= 1.15) {
    scene.cameras = CameraRing(platform, k, count, azimuth, distance, height, Vec3(0.0, 0.0, 0.5 * h), legs_per_camera);
    if (!FirstSceneProblem(scene)) return scene;
  }
  return std::nullopt;
}

}  // namespace

std::string RandomSceneOptions::Validate() const {
  if (!(min_size_m > 0.0 && max_size_m >= min_size_m && max_size_m < 100.0))
    return fmt::format("sizes: expected 0 < min <= max < 100 m, got {} and {}", min_size_m, max_size_m);
  auto range = [](const char* name, const DrawRange& r, double lo, double hi) -> std::string {
    if (!(std::isfinite(r.min) && std::isfinite(r.max) && r.min <= r.max))
      return fmt::format("{}: expected min <= max, got [{}, {}]", name, r.min, r.max);
    if (r.min < lo || r.max > hi) return fmt::format("{}: expected within [{}, {}], got [{}, {}]", name, lo, hi, r.min, r.max);
    return "";
  };
  auto probability = [](const char* name, double p) -> std::string {
    return p >= 0.0 && p <= 1.0 ? "" : fmt::format("{}: expected a probability in [0, 1], got {}", name, p);
  };
  const std::string problems[] = {
      range("joint_half_gap_deg", joint_half_gap_deg, 0.5, 29.0),
      range("effector_radius_fraction", effector_radius_fraction, 0.1, 1.5),
      probability("non_planar_probability", non_planar_probability),
      range("non_planar_z_fraction", {0.0, non_planar_z_fraction}, 0.0, 0.5),
      range("home_height_fraction", home_height_fraction, 0.3, 5.0),
      range("leg_radius_fraction", leg_radius_fraction, 0.005, 0.2),
      range("rod_radius_ratio", rod_radius_ratio, 0.1, 0.95),
      min_cameras >= 1 && max_cameras >= min_cameras && max_cameras <= 12
          ? "" : fmt::format("cameras: expected 1 <= min <= max <= 12, got {} and {}", min_cameras, max_cameras),
      range("focal_length_mm", focal_length_mm, 0.5, 500.0),
      range("pixel_pitch_um", {pixel_pitch_um, pixel_pitch_um}, 0.5, 50.0),
      width >= 16 && width <= 8192 && height >= 16 && height <= 8192
          ? "" : fmt::format("image size: expected 16..8192 px each, got {} x {}", width, height),
      probability("distortion_probability", distortion_probability),
      range("k1", k1, -1.0, 1.0), range("k2", k2, -1.0, 1.0),
      range("tangential_max", {0.0, tangential_max}, 0.0, 0.05),
      range("camera_height_fraction", camera_height_fraction, -2.0, 5.0),
      range("light_intensity_scale", light_intensity_scale, 0.0, 100.0),
      range("light_position_jitter_fraction", {0.0, light_position_jitter_fraction}, 0.0, 10.0),
      range("leg_grey", leg_grey, 0.0, 1.0), range("leg_metallic", leg_metallic, 0.0, 1.0),
      range("leg_roughness", leg_roughness, 0.0, 1.0), range("floor_grey", floor_grey, 0.0, 1.0),
      range("background_grey", background_grey, 0.0, 1.0),
  };
  for (const std::string& p : problems)
    if (!p.empty()) return p;
  for (const auto* list : {&leg_textures, &floor_textures}) {
    if (list->empty()) return "textures: expected at least one of none, brushed, checker, noise";
    for (const std::string& t : *list)
      if (t != "none" && t != "brushed" && t != "checker" && t != "noise")
        return fmt::format("textures: expected none, brushed, checker or noise, got '{}'", t);
  }
  return "";
}

Scene RandomScene(std::uint64_t seed, const RandomSceneOptions& o) {
  if (std::string e = o.Validate(); !e.empty()) throw InputError("random scene: " + e);
  for (int attempt = 0; attempt < 50; ++attempt)
    if (auto scene = DrawScene(seed, attempt, o)) return *scene;
  throw RunError(fmt::format("random scene {}: no valid scene in 50 draws", seed));
}

}  // namespace sgcal
