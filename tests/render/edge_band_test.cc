// Supersampling near the outlines (RenderOptions::edge_samples): the one pass
// with exact coverage everywhere, except in the band of pixels whose centre lies
// within edge_band_px of a cylinder's outline segment, where the image is the
// mean of edge_samples point-sampled passes, as samples_per_pixel =
// edge_samples renders it. The band is recomputed here from the cylinders'
// outlines (scenes/leg_projection.h), independently of the renderer's mask.
#include <algorithm>
#include <cstdio>

#include <gtest/gtest.h>

#include "render/renderer.h"
#include "render/scene_mesh.h"
#include "scenes/default_scene.h"
#include "scenes/kinematics.h"
#include "scenes/leg_projection.h"
#include "scenes/random_scene.h"

namespace sgcal {
namespace {

RenderOptions Options(Shading shading, int samples, int edge_samples) {
  RenderOptions o;
  o.shading = shading;
  o.samples_per_pixel = samples;
  o.edge_samples = edge_samples;
  o.depth = o.masks = true;
  return o;
}

// 1 where the pixel centre lies within `band` px of an outline segment of one of the scene's cylinders.
std::vector<std::uint8_t> Band(const Scene& scene, const Camera& cam, const Iso3& pose, double band) {
  const PinholeIntrinsics& k = cam.intrinsics;
  const PlatformMesh mesh = BuildPlatformMesh(scene.platform, pose, cam.T_camera_base(), MeshOptions{}, scene.distractors);
  std::vector<std::uint8_t> in(static_cast<size_t>(k.width) * static_cast<size_t>(k.height), 0);
  for (const CylinderImpostor& c : mesh.cylinders) {
    const std::optional<LegImage> image = ProjectLeg(k, c.start_camera, c.u_camera, c.radius_m, 0.0, c.length_m);
    if (!image) continue;
    for (const auto& s : image->segments_px)
      for (int v = std::max(0, static_cast<int>(std::min(s[0].y(), s[1].y()) - band - 1));
           v < std::min(k.height, static_cast<int>(std::max(s[0].y(), s[1].y()) + band + 2)); ++v)
        for (int u = std::max(0, static_cast<int>(std::min(s[0].x(), s[1].x()) - band - 1));
             u < std::min(k.width, static_cast<int>(std::max(s[0].x(), s[1].x()) + band + 2)); ++u) {
          const Vec2 p(u, v), d = s[1] - s[0];
          const double t = std::clamp((p - s[0]).dot(d) / std::max(d.squaredNorm(), 1e-12), 0.0, 1.0);
          if ((p - s[0] - t * d).norm() <= band) in[static_cast<size_t>(v) * static_cast<size_t>(k.width) + static_cast<size_t>(u)] = 1;
        }
  }
  return in;
}

// The default scene seen from inside leg 1's bounding box, near its body and looking along it: the body
// starts behind the camera, so the band passes draw it over every band tile (no bounded image).
Camera InsideLegBox(const Scene& scene, const Iso3& pose) {
  const Vec3 A = scene.platform.A_in_base(0), B = pose * scene.platform.B_in_effector(0);
  const Vec3 u = (B - A).normalized(), side = u.unitOrthogonal();
  const Vec3 eye = A + 0.1 * (B - A) + 1.01 * scene.platform.leg().radius_m * side;
  Camera cam = scene.cameras[0];
  cam.intrinsics.distortion = {0, 0, 0, 0, 0};
  cam.T_base_camera = LookAt(eye, B, side.cross(u)).value();
  return cam;
}

// Seeded platforms and cameras (the default scene and two random ones, and a camera inside a leg's box),
// photoreal and flat.
TEST(EdgeBandTest, IsTheOnePassAwayFromTheOutlinesAndTheSupersampledImageNearThem) {
  const int N = 4;
  size_t band_pixels = 0, band_exact = 0, differs_from_one_pass = 0, outside_pixels = 0;
  for (const Shading shading : {Shading::kPhotoreal, Shading::kFlat}) {
    Renderer edge(Options(shading, 1, N)), one(Options(shading, 1, 0)), full(Options(shading, N, 0));
    for (std::uint64_t seed = 1; seed <= 4; ++seed) {
      const Scene scene = seed == 1 || seed == 4 ? DefaultScene() : RandomScene(seed);
      PosePlan plan = scene.pose_plan;
      plan.count = 1;
      const Iso3 pose = seed == 4 ? scene.platform.T_base_effector_home() : ResolvePosePlan(scene.platform, plan, seed).front();
      const Camera cam = seed == 4 ? InsideLegBox(scene, pose) : scene.cameras[seed % scene.cameras.size()];
      const RenderedImage e = edge.Render(scene, cam, cam.intrinsics, pose);
      const RenderedImage o = one.Render(scene, cam, cam.intrinsics, pose);
      const RenderedImage f = full.Render(scene, cam, cam.intrinsics, pose);
      const std::vector<std::uint8_t> band = Band(scene, cam, pose, edge.options().edge_band_px);
      size_t outside_differ = 0;
      for (size_t i = 0; i < e.value.size(); ++i) {
        // Depth and masks are the one pass's (drawn at the pixel centres).
        ASSERT_EQ(e.depth_m[i], o.depth_m[i]);
        ASSERT_EQ(e.mask[i], o.mask[i]);
        if (band[i]) {
          ++band_pixels;
          band_exact += e.value[i] == f.value[i];
          differs_from_one_pass += e.value[i] != o.value[i];
        } else {
          ++outside_pixels;
          outside_differ += e.value[i] != o.value[i];
        }
      }
      EXPECT_EQ(outside_differ, 0u) << ToString(shading) << ", seed " << seed;
    }
  }
  std::printf("[ figures  ] edge band: %zu pixels, %zu (%.4f %%) the %d-pass value bit for bit; %zu differ from the "
              "one pass; %zu pixels outside\n",
              band_pixels, band_exact, 100.0 * static_cast<double>(band_exact) / static_cast<double>(band_pixels), N,
              differs_from_one_pass, outside_pixels);
  EXPECT_GT(band_pixels, 6u * 2000u);                  // the outlines are in every image
  EXPECT_GT(differs_from_one_pass, band_pixels / 4);   // the band passes did change the image there
  EXPECT_EQ(band_exact, band_pixels);  // the supersampled image, bit for bit
}

TEST(EdgeBandTest, OptionsSayWhatIsWrong) {
  RenderOptions o;
  o.edge_samples = 12;
  EXPECT_EQ(o.Validate(), "");
  o.samples_per_pixel = 4;
  EXPECT_NE(o.Validate().find("edge_samples: expected samples_per_pixel = 1"), std::string::npos) << o.Validate();
  o.samples_per_pixel = 1;
  o.edge_band_px = 0.0;
  EXPECT_NE(o.Validate().find("edge_band_px: expected in (0, 1000], got 0"), std::string::npos) << o.Validate();
  o.edge_band_px = 6.0;
  o.edge_samples = -1;
  EXPECT_NE(o.Validate().find("edge_samples: expected 0..4096, got -1"), std::string::npos) << o.Validate();
}

}  // namespace
}  // namespace sgcal
