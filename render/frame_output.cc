#include "render/frame_output.h"

#include <algorithm>
#include <cmath>

#include <limits>

#include "render/distortion.h"
#include "render/scene_mesh.h"
#include "scenes/outline_visibility.h"
#include "render/sensor_model.h"

namespace sgcal {
namespace {

struct ExactHit {
  std::uint8_t label = 0;  // leg index, 0 for none
  float depth_m = 0.0f;    // camera z of the hit, 0 for none
};

// The first solid the ray d (unit, camera frame) through a pixel centre meets,
// the floor included: the mask's and the depth's exact values there.
ExactHit ExactLabel(const std::vector<CameraSolid>& solids, const Vec3& d, const Vec3& floor_point,
                    const Vec3& floor_normal, double floor_half_m, const Iso3& T_base_camera) {
  double best = std::numeric_limits<double>::infinity();
  std::uint8_t label = 0;
  for (const CameraSolid& s : solids) {
    const double t = RayDistance(s, d);
    if (t < best) {
      best = t;
      label = static_cast<std::uint8_t>(s.leg);
    }
  }
  const double denom = floor_normal.dot(d);
  if (std::abs(denom) > 1e-12) {
    const double t = floor_normal.dot(floor_point) / denom;
    const Vec3 p = T_base_camera * (t * d);
    if (t > 0.0 && t < best && std::abs(p.x()) <= floor_half_m && std::abs(p.y()) <= floor_half_m) {
      label = 0;
      best = t;
    }
  }
  return {label, std::isfinite(best) ? static_cast<float>(best * d.z()) : 0.0f};
}

// Nearest-neighbour resampling puts a distorted mask's edges up to ~0.7 px
// off; every pixel with another label in its 3 x 3 neighbourhood (all that can
// be wrong) gets the exact label of its centre's ray instead, and its depth
// too (so that the mask and the depth agree there).
void RefineDistortedMask(const Scene& scene, const Camera& camera, const Iso3& T_base_effector,
                         const DistortionRemap& remap, RenderedImage& image, const MeshOptions& mesh) {
  const int W = image.width, H = image.height;
  const Iso3 T_camera_base = camera.T_camera_base();
  const std::vector<CameraSolid> solids =
      SolidsInCamera(scene.platform, T_base_effector, T_camera_base, scene.distractors);
  const Vec3 floor_point = T_camera_base * Vec3(0.0, 0.0, FloorHeight(scene.platform));
  const Vec3 floor_normal = T_camera_base.linear() * Vec3::UnitZ();
  const std::vector<std::uint8_t> nearest = image.mask;
  const PinholeIntrinsics& w = remap.wide;
  for (int v = 0; v < H; ++v)
    for (int u = 0; u < W; ++u) {
      const std::uint8_t m = nearest[static_cast<size_t>(v) * static_cast<size_t>(W) + static_cast<size_t>(u)];
      bool edge = false;
      for (int dv = -1; dv <= 1 && !edge; ++dv)
        for (int du = -1; du <= 1 && !edge; ++du) {
          const int uu = u + du, vv = v + dv;
          if (uu >= 0 && uu < W && vv >= 0 && vv < H)
            edge = nearest[static_cast<size_t>(vv) * static_cast<size_t>(W) + static_cast<size_t>(uu)] != m;
        }
      if (!edge) continue;
      const double xn = (static_cast<double>(remap.map_x.at<float>(v, u)) - w.cx) / w.fx;
      const double yn = (static_cast<double>(remap.map_y.at<float>(v, u)) - w.cy) / w.fy;
      const ExactHit hit = ExactLabel(solids, Vec3(xn, yn, 1.0).normalized(), floor_point, floor_normal,
                                      mesh.floor_half_size_m, camera.T_base_camera);
      const size_t i = static_cast<size_t>(v) * static_cast<size_t>(W) + static_cast<size_t>(u);
      image.mask[i] = hit.label;
      if (!image.depth_m.empty()) image.depth_m[i] = hit.depth_m;
    }
}

}  // namespace

RenderedImage RenderCameraImage(Renderer& renderer, const Scene& scene, const Camera& camera,
                                const Iso3& T_base_effector) {
  if (!camera.intrinsics.has_distortion()) return renderer.Render(scene, camera, camera.intrinsics, T_base_effector);
  const DistortionRemap remap = MakeDistortionRemap(camera.intrinsics);
  RenderedImage image = renderer.Render(scene, camera, remap.wide, T_base_effector);
  image.value = Remap(remap, image.value, false);
  if (!image.depth_m.empty()) image.depth_m = Remap(remap, image.depth_m, true);
  if (!image.mask.empty()) {
    const std::vector<float> m = Remap(remap, std::vector<float>(image.mask.begin(), image.mask.end()), true);
    image.mask.assign(m.size(), 0);
    for (size_t i = 0; i < m.size(); ++i) image.mask[i] = static_cast<std::uint8_t>(std::lround(m[i]));
    image.material.clear();
  }
  image.width = camera.intrinsics.width;
  image.height = camera.intrinsics.height;
  if (!image.mask.empty()) RefineDistortedMask(scene, camera, T_base_effector, remap, image, renderer.options().mesh);
  return image;
}

StoredValues ToStoredValues(const RenderedImage& image, const Scene& scene, bool with_sensor,
                            std::uint64_t frame_key, int threads) {
  StoredValues out;
  if (with_sensor) {
    SensorImage s = ApplySensor(image.value, image.width, image.height, scene.sensor, scene.seed, frame_key, threads);
    out.values = std::move(s.dn);
    out.bits = s.bits;
    return out;
  }
  out.values.resize(image.value.size());
  for (size_t i = 0; i < out.values.size(); ++i)
    out.values[i] = static_cast<std::uint16_t>(std::lround(std::clamp(image.value[i], 0.0f, 1.0f) * 65535.0f));
  return out;
}

nlohmann::json SensorToJson(const SensorOptions& s) {
  return {{"enabled", s.enabled},
          {"exposure_photons", s.exposure_photons},
          {"quantum_efficiency", s.quantum_efficiency},
          {"full_well_e", s.full_well_e},
          {"dark_noise_e", s.dark_noise_e},
          {"dsnu_e", s.dsnu_e},
          {"prnu", s.prnu},
          {"gain_dn_per_e", s.gain_dn_per_e},
          {"black_level_dn", s.black_level_dn},
          {"bits", s.bits},
          {"gamma", s.gamma},
          {"vignetting", s.vignetting},
          {"defocus_sigma_px", s.defocus_sigma_px},
          {"exposures_averaged", s.exposures_averaged},
          {"noise", s.noise}};
}

nlohmann::json ImageTruthJson(const std::string& image_path, int bits, const RenderOptions& options) {
  nlohmann::json j = {{"path", image_path},
                      {"bits", bits},
                      {"shading", ToString(options.shading)},
                      {"samples_per_pixel", options.samples_per_pixel},
                      {"backend", ToString(options.backend)}};
  if (options.edge_samples > 0) j["edge_samples"] = options.edge_samples, j["edge_band_px"] = options.edge_band_px;
  if (options.reflections && options.shading == Shading::kPhotoreal) j["reflections"] = true;
  if (options.shading == Shading::kFlat) {
    nlohmann::json values = nlohmann::json::object();
    for (int m = 0; m < kNumMaterialSlots; ++m) values[MaterialParts()[static_cast<size_t>(m)]] = kFlatValues[m];
    j["flat_values"] = values;
    j["value_scale"] = 65535;
  }
  return j;
}

}  // namespace sgcal
