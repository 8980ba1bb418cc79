#include "render/contrast_check.h"

#include <algorithm>
#include <cmath>

#include <fmt/format.h>

#include "render/ground_truth.h"
#include "render/sensor_model.h"
#include "scenes/errors.h"
#include "scenes/kinematics.h"

namespace sgcal {
namespace {

// Bilinear value of a row-major image at pixel (u, v) (pixel centres at integers).
double Bilinear(const std::vector<float>& img, int w, int h, double u, double v) {
  const int u0 = static_cast<int>(std::floor(u)), v0 = static_cast<int>(std::floor(v));
  const double fu = u - u0, fv = v - v0;
  auto at = [&](int x, int y) {
    return static_cast<double>(img[static_cast<size_t>(std::clamp(y, 0, h - 1)) * w + std::clamp(x, 0, w - 1)]);
  };
  return (1 - fv) * ((1 - fu) * at(u0, v0) + fu * at(u0 + 1, v0)) + fv * ((1 - fu) * at(u0, v0 + 1) + fu * at(u0 + 1, v0 + 1));
}

double NoiseDn(const SensorOptions& s, double level_dn) {
  if (!s.enabled) return std::sqrt(1.0 / 12.0);  // 16-bit luminance, quantised
  double var = 1.0 / 12.0;
  if (s.noise) {
    const double electrons = std::max(0.0, (level_dn - s.black_level_dn) / s.gain_dn_per_e);
    var += s.gain_dn_per_e * s.gain_dn_per_e * (electrons + s.dark_noise_e * s.dark_noise_e + s.dsnu_e * s.dsnu_e);
  }
  return std::sqrt(var / std::max(1, s.exposures_averaged));
}

double Median(std::vector<double> v) {
  std::nth_element(v.begin(), v.begin() + static_cast<long>(v.size() / 2), v.end());
  return v[v.size() / 2];
}

}  // namespace

std::string ContrastCheckOptions::Validate() const {
  if (!(fail_below_ratio >= 0.0 && warn_below_ratio >= fail_below_ratio && std::isfinite(warn_below_ratio)))
    return fmt::format("expected 0 <= fail_below_ratio <= warn_below_ratio, got {} and {}", fail_below_ratio,
                       warn_below_ratio);
  if (shadow_map_size < 64 || shadow_map_size > 8192)
    return fmt::format("shadow_map_size: expected 64..8192, got {}", shadow_map_size);
  return "";
}

ContrastReport CheckOutlineContrast(const Scene& scene, const ContrastCheckOptions& options) {
  SGCAL_CHECK(options.Validate().empty(), options.Validate());
  RenderOptions ro;
  ro.shading = Shading::kPhotoreal;
  ro.samples_per_pixel = 1;
  ro.masks = true;
  ro.shadow_map_size = options.shadow_map_size;
  ro.backend = options.backend;
  ro.reflections = options.reflections;
  Renderer renderer(ro);
  const Iso3& home = scene.platform.T_base_effector_home();
  const PerLeg<double> q = InverseKinematics(scene.platform, home).encoder_m;
  ContrastReport report;
  for (size_t c = 0; c < scene.cameras.size(); ++c) {
    Camera cam = scene.cameras[c];
    cam.intrinsics.distortion = {};
    Scene undistorted = scene;
    undistorted.cameras[c] = cam;
    const FrameTruth truth = ComputeFrameTruth(undistorted, static_cast<int>(c), 0, 0, home, q);
    const RenderedImage image = renderer.Render(scene, cam, cam.intrinsics, home);
    const int w = image.width, h = image.height;
    std::vector<float> dn;
    if (scene.sensor.enabled) {
      dn = MeanSignalDn(image.value, w, h, scene.sensor);
    } else {
      dn.resize(image.value.size());
      for (size_t i = 0; i < dn.size(); ++i) dn[i] = std::clamp(image.value[i], 0.0f, 1.0f) * 65535.0f;
    }
    auto mask_at = [&](const Vec2& p) {
      const int u = static_cast<int>(std::lround(p.x())), v = static_cast<int>(std::lround(p.y()));
      if (u < 0 || v < 0 || u >= w || v >= h) return -1;
      return static_cast<int>(image.mask[static_cast<size_t>(v) * w + u]);
    };
    for (int leg : cam.observed_legs) {
      LegContrast lc;
      lc.camera = static_cast<int>(c);
      lc.leg = leg;
      const LegTruth& lt = truth.legs[static_cast<size_t>(leg - 1)];
      if (lt.projected && lt.status == "ok") {
        double contrast = 1e300, level_sum = 0.0;
        int levels = 0;
        bool both = true;
        for (int i = 0; i < 2 && both; ++i) {
          const Eigen::Vector3d& l = lt.image.lines_px[static_cast<size_t>(i)];
          const Eigen::Vector3d& other = lt.image.lines_px[static_cast<size_t>(1 - i)];
          const auto& seg = lt.image.segments_px[static_cast<size_t>(i)];
          const auto& oseg = lt.image.segments_px[static_cast<size_t>(1 - i)];
          const Vec2 n(l.x(), l.y());
          const Vec2 mid_other = 0.5 * (oseg[0] + oseg[1]);
          const double side = l.x() * mid_other.x() + l.y() * mid_other.y() + l.z();
          const Vec2 inward = side >= 0.0 ? n : Vec2(-n);
          const Vec2 mid = 0.5 * (seg[0] + seg[1]);
          const double width_px = std::abs(other.x() * mid.x() + other.y() * mid.y() + other.z());
          const double d = std::min(2.5, 0.3 * width_px);
          std::vector<double> diffs;
          for (int s = 1; s <= 9; ++s) {
            const Vec2 p = seg[0] + (s / 10.0) * (seg[1] - seg[0]);
            const Vec2 pin = p + d * inward, pout = p - d * inward;
            if (mask_at(pin) != leg || mask_at(pout) == leg || mask_at(pout) < 0) continue;
            const double vin = Bilinear(dn, w, h, pin.x(), pin.y()), vout = Bilinear(dn, w, h, pout.x(), pout.y());
            diffs.push_back(std::abs(vin - vout));
            level_sum += 0.5 * (vin + vout);
            ++levels;
          }
          if (diffs.size() < 3) both = false;
          else contrast = std::min(contrast, Median(diffs));
        }
        if (both) {
          lc.measured = true;
          lc.contrast_dn = contrast;
          lc.noise_dn = NoiseDn(scene.sensor, level_sum / levels);
        }
      }
      report.legs.push_back(lc);
    }
    // A camera none of whose measured legs stands out of the noise dooms the run.
    const LegContrast* best = nullptr;
    for (const LegContrast& lc : report.legs)
      if (lc.camera == static_cast<int>(c) && lc.measured && (!best || lc.ratio() > best->ratio())) best = &lc;
    if (best && best->ratio() < options.fail_below_ratio)
      throw InputError(fmt::format(
          "{}: field 'lights': expected light that makes the observed legs stand out of the sensor noise on "
          "camera {}, got at most {:.2f} DN of outline contrast (leg {}) against {:.2f} DN of noise at the home pose "
          "({} light(s)): add or brighten lights, or give the legs a material that differs from the backdrop; a "
          "scene without a 'lights' key gets default lights scaled to the platform (docs/scene-format.md)",
          options.scene_file.empty() ? fmt::format("scene '{}'", scene.name) : options.scene_file, cam.name,
          best->contrast_dn, best->leg, best->noise_dn, scene.lights.size()));
    for (const LegContrast& lc : report.legs)
      if (lc.camera == static_cast<int>(c) && lc.measured && lc.ratio() < options.warn_below_ratio)
        report.warnings.push_back(fmt::format(
            "leg {} on camera {}: outline contrast {:.2f} DN at the home pose, {:.1f}x the noise ({:.2f} DN), below "
            "{:.0f}x: detection may miss it",
            lc.leg, cam.name, lc.contrast_dn, lc.ratio(), lc.noise_dn, options.warn_below_ratio));
  }
  return report;
}

}  // namespace sgcal
