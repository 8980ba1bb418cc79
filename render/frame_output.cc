#include "render/frame_output.h"

#include <algorithm>
#include <cmath>

#include "render/distortion.h"
#include "render/sensor_model.h"

namespace sgcal {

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
  if (options.shading == Shading::kFlat) {
    nlohmann::json values = nlohmann::json::object();
    for (int m = 0; m < kNumMaterialSlots; ++m) values[MaterialParts()[static_cast<size_t>(m)]] = kFlatValues[m];
    j["flat_values"] = values;
    j["value_scale"] = 65535;
  }
  return j;
}

}  // namespace sgcal
