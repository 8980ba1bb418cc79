// What `sgcal render` and `sgcal dataset` do alike with one frame: render it
// through a camera (a distorted camera is rendered wide and undistorted, then
// resampled: render/distortion.h), turn the radiance into stored values (the
// sensor model, or the noiseless 16-bit value), and describe image and sensor
// in the truth JSON.
#pragma once

#include <cstdint>
#include <vector>

#include <nlohmann/json.hpp>

#include "render/renderer.h"
#include "scenes/scene.h"

namespace sgcal {

// The frame of `scene` through `camera` at T_base_effector, at the camera's
// own resolution and distortion. A distorted camera's mask and depth are
// resampled nearest from the wide render (edges within ~0.7 px), then made
// exact along every edge of the mask by casting the pixel centres' rays at the
// scene's solids and floor (scenes/outline_visibility.h).
RenderedImage RenderCameraImage(Renderer& renderer, const Scene& scene, const Camera& camera,
                                const Iso3& T_base_effector);

struct StoredValues {
  std::vector<std::uint16_t> values;
  int bits = 16;
};

// The sensor model of `scene` (seeded by scene.seed and frame_key) when
// `with_sensor`, else round(clamp(value) x 65535) at 16 bits.
// `threads` only splits the work: the values do not depend on it.
StoredValues ToStoredValues(const RenderedImage& image, const Scene& scene, bool with_sensor,
                            std::uint64_t frame_key, int threads = 1);

nlohmann::json SensorToJson(const SensorOptions& sensor);

// The truth JSON's "image" object: path, bits, shading, samples, backend (and,
// for flat shading, the parts' values and the value scale).
nlohmann::json ImageTruthJson(const std::string& image_path, int bits, const RenderOptions& options);

}  // namespace sgcal
