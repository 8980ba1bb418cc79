// RenderOptions::reflections: a mirror-smooth metal leg (roughness 0.02, white, metallic) under the sky
// alone shows, at each pixel, what its mirror direction meets, times the split sum's environment BRDF:
// the floor's square, the base plate's top or the effector plate's underside (their diffuse radiance
// under the sky, through Burley's lobe, plus their own Fresnel reflection of the sky), else the sky
// 0.35 + 0.65 (0.5 + 0.5 z). The expected value is computed here in double precision from the pose's
// geometry (camera ray, the depth the renderer reports, the leg's axis from the kinematics), not from
// the shader's code: the test checks the reflection's geometry (frames, the planes, the discs' sizes,
// which reflector is nearest) and the radiometry documented in render/shaders.cc. Without
// reflections the same pixels show the sky at the normal, F0 (1 - roughness / 2), whatever the view.
#include <algorithm>
#include <cmath>

#include <gtest/gtest.h>

#include "render/renderer.h"
#include "render/scene_mesh.h"
#include "scenes/default_scene.h"
#include "scenes/kinematics.h"
#include "scenes/random_scene.h"

namespace sgcal {
namespace {

double EnvBrdf(double F0, double rough, double nv) {  // Karis 2014's analytic fit, as documented
  const double r0 = -rough + 1.0, r1 = -0.0275 * rough + 0.0425, r2 = -0.572 * rough + 1.04, r3 = 0.022 * rough - 0.04;
  const double a004 = std::min(r0 * r0, std::exp2(-9.28 * nv)) * r0 + r1;
  return F0 * (-1.04 * a004 + r2) + (1.04 * a004 + r3);
}

struct Reflector {
  Vec3 point, normal;  // base frame
  double size_m;
  bool square;
  Material material;
};

class MirrorLeg {
 public:
  MirrorLeg(const Scene& scene, const Iso3& T_base_effector) : env_(scene.lights.front().intensity) {
    const Platform& p = scene.platform;
    const double joint_r = p.leg().joint_radius_m;
    const auto material = [&scene](const char* part) { return scene.materials.at(part); };
    reflectors_.push_back({Vec3(0, 0, FloorHeight(p)), Vec3::UnitZ(), MeshOptions{}.floor_half_size_m, true,
                           material("floor")});
    reflectors_.push_back({Vec3(0, 0, -joint_r), Vec3::UnitZ(), p.plates().base_radius_m, false, material("base_plate")});
    reflectors_.push_back({T_base_effector * Vec3(0, 0, joint_r), -(T_base_effector.linear() * Vec3::UnitZ()),
                           p.plates().effector_radius_m, false, material("effector_plate")});
  }
  double Sky(const Vec3& d) const { return env_ * (0.35 + 0.65 * std::clamp(0.5 + 0.5 * d.z(), 0.0, 1.0)); }
  // What a ray from p along d (unit, base frame) brings back; `which` is the reflector met (-1: the sky).
  double Incoming(const Vec3& p, const Vec3& d, int* which) const {
    double best = 1e30;
    *which = -1;
    for (size_t i = 0; i < reflectors_.size(); ++i) {
      const Reflector& r = reflectors_[i];
      const double den = r.normal.dot(d);
      if (den >= -1e-6) continue;
      const double t = (r.point - p).dot(r.normal) / den;
      if (t <= 1e-6 || t >= best) continue;
      const Vec3 e = p + t * d - r.point;
      if (r.square ? std::max(std::abs(e.x()), std::abs(e.y())) > r.size_m : e.norm() > r.size_m) continue;
      best = t;
      *which = static_cast<int>(i);
    }
    if (*which < 0) return Sky(d);
    const Reflector& r = reflectors_[static_cast<size_t>(*which)];
    const double albedo = r.material.base_color_rgb.x(), metal = r.material.metallic, rough = r.material.roughness;
    const double nv = std::clamp(-r.normal.dot(d), 0.0, 1.0), fv = 1.0 - nv, fd90 = 0.5 + rough * (1.0 + nv);
    const double irradiance = env_ * (0.675 + (2.0 / 3.0) * 0.325 * r.normal.z());
    const double burley = (1.0 + (fd90 - 1.0) / 21.0) * (1.0 + (fd90 - 1.0) * std::pow(fv, 5));
    const Vec3 mirrored = d - 2.0 * d.dot(r.normal) * r.normal;
    return irradiance * burley * albedo * (1.0 - metal) +
           Sky(mirrored) * EnvBrdf(0.04 + (albedo - 0.04) * metal, rough, nv);
  }

 private:
  double env_;
  std::vector<Reflector> reflectors_;
};

// Grey materials (so that luminance is the value), no textures, the sky alone.
Scene MirrorScene(Scene scene) {
  Light sky;
  sky.type = Light::Type::kEnvironment;
  sky.intensity = 0.8;
  scene.lights = {sky};
  const auto grey = [](double albedo, double metallic, double roughness) {
    Material m;
    m.base_color_rgb = Vec3::Constant(albedo);
    m.metallic = metallic;
    m.roughness = roughness;
    return m;
  };
  scene.materials["leg_body"] = grey(1.0, 1.0, 0.02);
  scene.materials["floor"] = grey(0.5, 0.0, 0.8);
  scene.materials["base_plate"] = grey(0.3, 0.0, 0.6);
  scene.materials["effector_plate"] = grey(0.6, 0.2, 0.4);
  for (Camera& c : scene.cameras) c.intrinsics.distortion = {};
  return scene;
}

TEST(ReflectionsTest, AMirrorLegShowsWhatItsMirrorDirectionMeets) {
  RenderOptions with;
  with.reflections = true;
  with.depth = with.masks = true;
  RenderOptions without = with;
  without.reflections = false;
  Renderer renderer(with), former(without);
  int hits[4] = {0, 0, 0, 0};  // sky, floor, base plate, effector plate
  double worst = 0.0;
  int compared = 0, former_far = 0;
  for (std::uint64_t seed = 1; seed <= 3; ++seed) {
    const Scene scene = MirrorScene(seed == 1 ? DefaultScene() : RandomScene(seed));
    PosePlan plan = scene.pose_plan;
    plan.count = 2;
    for (const Iso3& T_base_effector : ResolvePosePlan(scene.platform, plan, seed)) {
      const MirrorLeg model(scene, T_base_effector);
      for (const Camera& cam : scene.cameras) {
        const PinholeIntrinsics& k = cam.intrinsics;
        const RenderedImage img = renderer.Render(scene, cam, k, T_base_effector);
        const RenderedImage old = former.Render(scene, cam, k, T_base_effector);
        const int W = img.width, H = img.height;
        const auto at = [W](int u, int v) { return static_cast<size_t>(v) * static_cast<size_t>(W) + static_cast<size_t>(u); };
        for (int v = 4; v < H - 4; v += 6)
          for (int u = 4; u < W - 4; u += 6) {
            const int leg = img.mask[at(u, v)];
            if (leg == 0 || img.material[at(u, v)] != kLegBody) continue;
            bool interior = true;  // 4 px from any other part: the pixel is shaded at its centre
            for (int dv = -4; dv <= 4 && interior; ++dv)
              for (int du = -4; du <= 4 && interior; ++du)
                interior = img.mask[at(u + du, v + dv)] == leg && img.material[at(u + du, v + dv)] == kLegBody;
            if (!interior) continue;
            const Vec3 ray_camera((u - k.cx) / k.fx, (v - k.cy) / k.fy, 1.0);
            const Vec3 p = cam.T_base_camera * (ray_camera * static_cast<double>(img.depth_m[at(u, v)]));
            const Vec3 d = (cam.T_base_camera.linear() * ray_camera).normalized();
            const Vec3 A = scene.platform.A_in_base(leg - 1);
            const Vec3 axis = (T_base_effector * scene.platform.B_in_effector(leg - 1) - A).normalized();
            Vec3 n = (p - A) - (p - A).dot(axis) * axis;
            const double along = (p - A).dot(axis);  // the body's side, not its end caps
            if (along < scene.platform.leg().section_start_m + 2e-3 || along > scene.platform.leg().section_end_m - 2e-3)
              continue;
            ASSERT_NEAR(n.norm(), scene.platform.leg().radius_m, 2e-5) << "the depth puts the pixel on the leg";
            n.normalize();
            const double nv = -d.dot(n);
            const Vec3 R = d + 2.0 * nv * n;
            // The lobe (8 directions within ~0.01 rad of R): away from the reflectors' edges only.
            int which = -1, w2 = -1;
            const double incoming = model.Incoming(p, R, &which);
            const Vec3 side = R.cross(axis).normalized(), up = R.cross(side);
            bool smooth = true;
            for (const Vec3& tilt : {side, Vec3(-side), up, Vec3(-up)}) {
              const double other = model.Incoming(p, (R + 0.02 * tilt).normalized(), &w2);
              smooth = smooth && w2 == which && std::abs(other - incoming) < 0.01 * incoming;
            }
            if (!smooth) continue;
            const double expected = incoming * EnvBrdf(1.0, 0.02, std::max(nv, 1e-4));
            const double got = img.value[at(u, v)];
            EXPECT_NEAR(got, expected, 2e-3 * expected + 1e-4)
                << "seed " << seed << ", camera " << cam.name << ", pixel (" << u << ", " << v << "), leg " << leg
                << ", mirror direction meets " << which;
            worst = std::max(worst, std::abs(got - expected) / expected);
            ++hits[which + 1];
            ++compared;
            // Without reflections: the sky at the normal, F0 (1 - roughness / 2).
            const double sky_at_normal = model.Sky(n) * (1.0 - 0.5 * 0.02);
            EXPECT_NEAR(old.value[at(u, v)], sky_at_normal, 2e-3 * sky_at_normal + 1e-4);
            former_far += std::abs(sky_at_normal - expected) > 0.05 * expected;
          }
      }
    }
  }
  std::printf("%d leg pixels: mirror directions meet the sky %d, floor %d, base plate %d, effector plate %d times; "
              "worst relative error %.2e; %d where the former term is over 5 %% off\n",
              compared, hits[0], hits[1], hits[2], hits[3], worst, former_far);
  EXPECT_GE(hits[0], 50);
  EXPECT_GE(hits[1], 50);
  EXPECT_GE(hits[2], 10);
  EXPECT_GT(former_far, compared / 4) << "the two terms must differ where it matters, or the test shows nothing";
}

}  // namespace
}  // namespace sgcal
