#include "scenes/leg_projection.h"

#include <gtest/gtest.h>

#include "scenes/kinematics.h"
#include "tests/test_util.h"

namespace sgcal {
namespace {

// Seeded property test over the default scene's cameras and random workspace poses.
TEST(LegProjectionTest, OutlinesAreTangentToTheCylinderAndOrderedAsConventions) {
  const Scene scene = DefaultScene();
  const Platform& p = scene.platform;
  const double R = p.leg().radius_m;
  PosePlan plan;
  plan.kind = PosePlan::Kind::kRandomWorkspace;
  plan.count = 20;
  const auto poses = ResolvePosePlan(p, plan, 4);
  Rng rng(5, 0);
  for (const Camera& cam : scene.cameras) {
    const Iso3 T_camera_base = cam.T_camera_base();
    for (const Iso3& T : poses) {
      const LegState legs = InverseKinematics(p, T);
      for (int leg : cam.observed_legs) {
        const auto j = static_cast<size_t>(leg - 1);
        const Vec3 A = T_camera_base * p.A_in_base(leg - 1);
        const Vec3 u = T_camera_base.linear() * legs.u_in_base[j];
        const auto img = ProjectLeg(cam.intrinsics, A, u, R, p.leg().section_start_m, p.leg().section_end_m);
        ASSERT_TRUE(img.has_value());
        for (int i = 0; i < 2; ++i) {
          const Vec3& h = img->h_camera[static_cast<size_t>(i)];
          EXPECT_NEAR(h.norm(), 1.0, 1e-15);
          EXPECT_NEAR(h.dot(u), 0.0, 1e-15);
          // eq. 5: h1.M = +R, h2.M = -R for any axis point M.
          const Vec3 M = A + rng.Uniform(-0.5, 0.5) * u;
          EXPECT_NEAR(h.dot(M), i == 0 ? R : -R, 1e-15);
          // The pixel line is K^-T h, normalised, same sign.
          const auto& l = img->lines_px[static_cast<size_t>(i)];
          EXPECT_NEAR(l.head<2>().norm(), 1.0, 1e-15);
          EXPECT_GT(l.dot(cam.intrinsics.K().inverse().transpose() * h), 0.0);
          // Segment ends lie on the line.
          for (const Vec2& e : img->segments_px[static_cast<size_t>(i)]) EXPECT_NEAR(l.dot(Vec3(e.x(), e.y(), 1)), 0.0, 1e-9);
        }
        // eq. 4: u = normalize(h1 x h2).
        EXPECT_NEAR((img->h_camera[0].cross(img->h_camera[1]).normalized() - u).norm(), 0.0, 1e-12);
        // Tangency: points of the cylinder surface near the outline lie on one side of each plane
        // (h.X - 0) has the sign of eps * ... : every surface point X has |h.X - h.M| <= R, touching at R.
        for (int s = 0; s < 36; ++s) {
          const Vec3 e1 = u.unitOrthogonal(), e2 = u.cross(e1);
          const double phi = s * M_PI / 18;
          const Vec3 X = A + 0.1 * u + R * (std::cos(phi) * e1 + std::sin(phi) * e2);
          EXPECT_GE(img->h_camera[0].dot(X), -1e-15);  // the whole cylinder is on the side h1.X >= 0
          EXPECT_LE(img->h_camera[1].dot(X), 1e-15);   // ... and h2.X <= 0
        }
      }
    }
  }
}

TEST(LegProjectionTest, CameraInsideTheCylinderHasNoOutline) {
  const PinholeIntrinsics k = PinholeIntrinsics::FromFocalLength(6, 4.65, 1024, 768);
  EXPECT_FALSE(ProjectLeg(k, Vec3(0.005, 0, 1), Vec3(0, 0, 1), 0.01, 0, 0.1).has_value());
}

}  // namespace
}  // namespace sgcal
