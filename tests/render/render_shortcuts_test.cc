// The renderer's exact shortcuts (RenderOptions::exact_shortcuts) must give
// the same image, bit for bit, as rendering without them:
// - each leg is ray-cast inside a box (render/scene_mesh.h) drawn through its
//   far faces only: its near faces cover the same pixels and cast the same
//   rays, which the depth test then rejected; the far faces turn their inner
//   side to the camera, so they also cover the box from inside it;
// - the floor is left out of the shadow maps when neither the camera nor a
//   light is below it (it can only shadow what lies below it).
// And the shadow maps hold every caster, whatever the platform's size.
#include <algorithm>
#include <cstdio>

#include <gtest/gtest.h>

#include "render/renderer.h"
#include "render/scene_mesh.h"
#include "scenes/kinematics.h"
#include "scenes/random_scene.h"
#include "tests/test_util.h"

namespace sgcal {
namespace {

// The number of pixels (over value, depth and mask) where the two renders differ.
size_t DifferingPixels(const RenderedImage& a, const RenderedImage& b) {
  EXPECT_EQ(a.value.size(), b.value.size());
  size_t n = 0;
  for (size_t i = 0; i < a.value.size() && i < b.value.size(); ++i)
    n += a.value[i] != b.value[i] || a.depth_m[i] != b.depth_m[i] || a.mask[i] != b.mask[i];
  return n;
}

RenderOptions Options(Shading shading, int samples, bool shortcuts) {
  RenderOptions o;
  o.shading = shading;
  o.samples_per_pixel = samples;
  o.depth = o.masks = true;
  o.exact_shortcuts = shortcuts;
  return o;
}

// Seeded random platforms and cameras (0.1-1.5 m, 4-16 mm lenses), photoreal and flat, one pass with exact
// coverage and 4 supersampling passes, at two poses each.
TEST(RenderShortcutsTest, GiveTheSameImageBitForBit) {
  int frames = 0;
  size_t leg_pixels = 0;
  for (const Shading shading : {Shading::kPhotoreal, Shading::kFlat})
    for (const int samples : {1, 4}) {
      Renderer culled(Options(shading, samples, true)), both(Options(shading, samples, false));
      for (std::uint64_t seed = 1; seed <= 3; ++seed) {
        const Scene scene = seed == 1 ? DefaultScene() : RandomScene(seed);
        PosePlan plan = scene.pose_plan;
        plan.count = 2;
        for (const Iso3& pose : ResolvePosePlan(scene.platform, plan, seed)) {
          const Camera& cam = scene.cameras[seed % scene.cameras.size()];
          const RenderedImage a = culled.Render(scene, cam, cam.intrinsics, pose);
          const RenderedImage b = both.Render(scene, cam, cam.intrinsics, pose);
          EXPECT_EQ(DifferingPixels(a, b), 0u) << ToString(shading) << ", " << samples << " samples, seed " << seed;
          for (std::uint8_t m : a.mask) leg_pixels += m != 0;
          ++frames;
        }
      }
    }
  std::printf("[ figures  ] %d frames, %zu leg pixels: the same bits with and without the shortcuts\n", frames,
              leg_pixels);
  EXPECT_EQ(frames, 24);
  EXPECT_GT(leg_pixels, 24u * 1000u);  // the legs are in the images
}

// A camera next to a leg, inside its ray-casting box, looking along it: every face of the box turns its
// inner side to the camera, so none is culled and the leg is drawn as without culling (culling the far
// faces instead, GL_FRONT, would drop them all and the leg would vanish).
TEST(RenderShortcutsTest, CameraInsideABoxStillSeesTheLeg) {
  Scene scene = DefaultScene();
  const Iso3 pose = scene.platform.T_base_effector_home();
  const int leg = 0;
  const Vec3 A = scene.platform.A_in_base(leg), B = pose * scene.platform.B_in_effector(leg);
  const Vec3 u = (B - A).normalized(), side = u.unitOrthogonal();
  const Vec3 eye = A + 0.1 * (B - A) + 1.01 * scene.platform.leg().radius_m * side;
  const std::optional<Iso3> T_base_camera = LookAt(eye, B, side.cross(u));
  ASSERT_TRUE(T_base_camera.has_value());
  Camera cam = scene.cameras[0];
  cam.intrinsics.distortion = {0, 0, 0, 0, 0};
  cam.T_base_camera = *T_base_camera;
  // Inside the observed section's box: within its length, nearer the axis than the box's half width
  // (at least 1.02 R, render/scene_mesh.cc).
  const double along = (eye - A).dot(u);
  ASSERT_GT(along, scene.platform.leg().section_start_m);
  ASSERT_LT(along, scene.platform.leg().section_end_m);
  ASSERT_LT(((eye - A) - along * u).norm(), 1.02 * scene.platform.leg().radius_m);
  for (const Shading shading : {Shading::kPhotoreal, Shading::kFlat}) {
    Renderer culled(Options(shading, 1, true)), both(Options(shading, 1, false));
    const RenderedImage a = culled.Render(scene, cam, cam.intrinsics, pose);
    const RenderedImage b = both.Render(scene, cam, cam.intrinsics, pose);
    size_t leg_pixels = 0;
    for (std::uint8_t v : a.mask) leg_pixels += v == leg + 1;
    EXPECT_GT(leg_pixels, a.mask.size() / 20) << ToString(shading);  // the leg fills much of the view
    EXPECT_EQ(DifferingPixels(a, b), 0u) << ToString(shading);
  }
}

// A light below the floor: the floor shadows everything above it from that light, so it stays in the
// shadow maps (left out, the legs would be lit through it).
TEST(RenderShortcutsTest, FloorStaysInTheShadowMapsOfALightBelowIt) {
  Scene scene = DefaultScene();
  scene.lights.erase(std::remove_if(scene.lights.begin(), scene.lights.end(),
                                    [](const Light& l) { return l.type != Light::Type::kPoint; }),
                     scene.lights.end());
  ASSERT_EQ(scene.lights.size(), 1u);
  scene.lights[0].position_in_base = Vec3(1.5, -1.0, FloorHeight(scene.platform) - 0.05);  // off the base plate
  const Iso3 pose = scene.platform.T_base_effector_home();
  const Camera& cam = scene.cameras[0];
  Renderer with(Options(Shading::kPhotoreal, 1, true)), without(Options(Shading::kPhotoreal, 1, false));
  const RenderedImage a = with.Render(scene, cam, cam.intrinsics, pose);
  const RenderedImage b = without.Render(scene, cam, cam.intrinsics, pose);
  EXPECT_EQ(DifferingPixels(a, b), 0u);
  // And the legs are dark: no light reaches them.
  double leg_sum = 0.0;
  size_t leg_pixels = 0;
  for (size_t i = 0; i < a.mask.size(); ++i)
    if (a.mask[i] != 0) leg_sum += static_cast<double>(a.value[i]), ++leg_pixels;
  ASSERT_GT(leg_pixels, 1000u);
  EXPECT_EQ(leg_sum, 0.0);
}

// Every shadow caster lies inside every light's shadow map, on seeded random platforms of 0.1-1.5 m at
// their planned poses: the map's frustum grows with the platform. The former fixed 0.7 m radius left
// parts of the larger ones outside (counted, and expected on at least one of them).
TEST(ShadowMapTest, HoldsEveryCasterOfPlatformsOfAnySize) {
  int scenes_missed_at_07 = 0, vertices = 0;
  for (std::uint64_t seed = 1; seed <= 12; ++seed) {
    const Scene scene = RandomScene(seed);
    PosePlan plan = scene.pose_plan;
    plan.count = 3;
    const Vec3 target = ShadowTarget(scene.platform);
    bool missed_at_07 = false;
    for (const Iso3& pose : ResolvePosePlan(scene.platform, plan, seed)) {
      const PlatformMesh casters = ShadowCasterMesh(scene, pose, scene.cameras[0].T_camera_base(), MeshOptions{}, false);
      const double radius = ShadowCasterRadius(casters, target);
      for (const Light& light : scene.lights) {
        if (light.type == Light::Type::kEnvironment) continue;
        if ((light.position_in_base - target).norm() * 0.95 <= radius) continue;  // a light amid the platform
        const Eigen::Matrix4f vp = ShadowViewProjection(light.position_in_base, target, radius, 2048);
        const Eigen::Matrix4f vp07 = ShadowViewProjection(light.position_in_base, target, 0.7, 2048);
        for (const MeshVertex& v : casters.vertices) {
          const Eigen::Vector4f p(v.p_base[0], v.p_base[1], v.p_base[2], 1.0f);
          const Eigen::Vector4f c = vp * p, c07 = vp07 * p;
          ASSERT_GT(c.w(), 0.0f) << "seed " << seed;
          EXPECT_LE(std::abs(c.x()), c.w()) << "seed " << seed;
          EXPECT_LE(std::abs(c.y()), c.w()) << "seed " << seed;
          missed_at_07 = missed_at_07 || std::abs(c07.x()) > c07.w() || std::abs(c07.y()) > c07.w();
          ++vertices;
        }
      }
    }
    scenes_missed_at_07 += missed_at_07;
  }
  std::printf("[ figures  ] %d caster vertices inside their shadow maps; with the former 0.7 m, %d of 12 scenes had "
              "casters outside\n", vertices, scenes_missed_at_07);
  EXPECT_GE(scenes_missed_at_07, 1);
}

}  // namespace
}  // namespace sgcal
