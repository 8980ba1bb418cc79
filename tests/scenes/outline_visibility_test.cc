#include "scenes/outline_visibility.h"

#include <cmath>
#include <limits>

#include "scenes/random.h"

#include <gtest/gtest.h>

#include "scenes/errors.h"
#include "scenes/kinematics.h"
#include "scenes/random_scene.h"
#include "tests/test_util.h"

namespace sgcal {
namespace {

// The point of the 3D outline line {Q + t u} nearest to the ray s d from the camera centre.
Vec3 OutlinePointOnRay(const Vec3& Q, const Vec3& u, const Vec3& d) {
  // Minimise |Q + t u - s d|: the 2x2 normal equations.
  const double a = u.dot(u), b = u.dot(d), c = d.dot(d), e = u.dot(Q), f = d.dot(Q);
  const double den = a * c - b * b;
  const double t = (b * f - c * e) / den;
  return Q + t * u;
}

// Seeded property test over varied scenes: a sample ClassifyOutline calls
// clear is never hidden by the ground truth's exact test, and the samples it
// calls hidden are hidden (but those within half a pixel of an occluder's
// silhouette, where the two tests look at points 0.5 px apart).
TEST(OutlineVisibilityTest, ClassificationAgreesWithTheTruthsVisibilityTest) {
  int clear = 0, hidden = 0, hidden_confirmed = 0, cluttered = 0;
  for (std::uint64_t seed = 1; seed <= 6; ++seed) {
    const Scene scene = RandomScene(seed);
    const Platform& p = scene.platform;
    PosePlan plan = scene.pose_plan;
    plan.count = 4;
    const double R = p.leg().radius_m;
    for (const Iso3& T : ResolvePosePlan(p, plan, seed)) {
      const LegState legs = InverseKinematics(p, T);
      for (const Camera& cam : scene.cameras) {
        const Iso3 T_camera_base = cam.T_camera_base();
        const std::vector<CameraSolid> solids = SolidsInCamera(p, T, T_camera_base);
        const PinholeIntrinsics& k = cam.intrinsics;
        for (int leg : cam.observed_legs) {
          const Vec3 A = T_camera_base * p.A_in_base(leg - 1);
          const Vec3 u = T_camera_base.linear() * legs.u_in_base[static_cast<size_t>(leg - 1)];
          const auto img = ProjectLeg(k, A, u, R, p.leg().section_start_m, p.leg().section_end_m);
          if (!img) continue;
          const auto classes = ClassifyOutline(solids, k, leg, *img, {64, 8.0});
          for (size_t i = 0; i < 2; ++i) {
            const double eps = i == 0 ? 1.0 : -1.0;
            const Vec3 Q = A - eps * R * img->h_camera[i];  // on the 3D outline line (leg_projection.h)
            const auto& seg = img->segments_px[i];
            ASSERT_EQ(classes[i].size(), 64u);
            for (size_t s = 0; s < 64; ++s) {
              const Vec2 px = seg[0] + ((static_cast<double>(s) + 0.5) / 64.0) * (seg[1] - seg[0]);
              const Vec3 d = Vec3((px.x() - k.cx) / k.fx, (px.y() - k.cy) / k.fy, 1.0).normalized();
              const bool truth_hidden = HiddenByOtherPart(solids, OutlinePointOnRay(Q, u, d), leg);
              switch (classes[i][s]) {
                case OutlineSample::kClear:
                  ++clear;
                  EXPECT_FALSE(truth_hidden) << "seed " << seed << " " << cam.name << " leg " << leg << " line " << i
                                             << " sample " << s;
                  break;
                case OutlineSample::kHidden:
                  ++hidden;
                  hidden_confirmed += truth_hidden;
                  break;
                case OutlineSample::kCluttered: ++cluttered; break;
              }
            }
          }
        }
      }
    }
  }
  std::printf("[ figures  ] 6 random scenes x 4 poses: %d clear, %d hidden (%d confirmed by the truth's test), %d "
              "crowded outline samples\n", clear, hidden, hidden_confirmed, cluttered);
  EXPECT_GT(clear, 1000);
  EXPECT_GT(hidden, 0);  // the scenes do overlap legs: the test can fail
  EXPECT_GE(hidden_confirmed, 0.9 * hidden);
}

TEST(OutlineVisibilityTest, ALegInFrontHidesTheOutlineBehindIt) {
  // Two parallel vertical legs, one 1 m behind the other on the same line of sight.
  PinholeIntrinsics k = PinholeIntrinsics::FromFocalLength(6.0, 4.65, 1024, 768);
  const Vec3 u(0, -1, 0);
  const double R = 0.01;
  std::vector<CameraSolid> solids = {
      {Solid::Kind::kCylinder, Vec3(0.0, 0.1, 1.0), u, 0.2, R, 1, Vec3::Zero(), 0.0},    // in front
      {Solid::Kind::kCylinder, Vec3(0.0, 0.1, 2.0), u, 0.2, R, 2, Vec3::Zero(), 0.0}};   // behind
  const auto behind = ProjectLeg(k, Vec3(0.0, 0.1, 2.0), u, R, 0.0, 0.2);
  const auto front = ProjectLeg(k, Vec3(0.0, 0.1, 1.0), u, R, 0.0, 0.2);
  ASSERT_TRUE(behind && front);
  for (const auto& line : ClassifyOutline(solids, k, 2, *behind))
    for (OutlineSample s : line) EXPECT_EQ(s, OutlineSample::kHidden);
  // The front leg's outlines have the leg behind well inside: its silhouette is
  // half as wide, more than W = 8 px from the front outlines (fx R / z = 12.9 vs 6.5 px).
  for (const auto& line : ClassifyOutline(solids, k, 1, *front))
    for (OutlineSample s : line) EXPECT_EQ(s, OutlineSample::kClear);
  // Moved sideways so that the silhouette behind starts 4 px beside the front one's outline: crowded.
  const double front_half_px = k.fx * R / 1.0, back_half_px = k.fx * R / 2.0;
  solids[1].p = Vec3((front_half_px + 4.0 + back_half_px) * 2.0 / k.fx, 0.1, 2.0);
  int crowded = 0;
  for (const auto& line : ClassifyOutline(solids, k, 1, *front))
    for (OutlineSample s : line) crowded += s == OutlineSample::kCluttered;
  // One outline of the front leg, over the half of its length that the leg behind (twice as far, so half
  // as long in the image) spans: 48 of 96 samples, +-1 for where the ends fall.
  EXPECT_NEAR(crowded, 48, 1);
}

// A box 0.2 m long (along x) by 2 a = 0.1 m (along y) by 2 b = 0.06 m (along z), its near face at z = 2 - 0.03.
TEST(OutlineVisibilityTest, RaysMeetABoxAtItsFaces) {
  const CameraSolid box{Solid::Kind::kBox, Vec3(-0.1, 0.0, 2.0), Vec3::UnitX(), 0.2, 0.05, 0, Vec3::UnitY(), 0.03};
  EXPECT_NEAR(RayDistance(box, Vec3::UnitZ()), 1.97, 1e-12);  // straight at the near face
  const Vec3 d = Vec3(0.09, -0.045, 1.97).normalized();       // near a corner of that face, inside it
  EXPECT_NEAR(RayDistance(box, d), Vec3(0.09, -0.045, 1.97).norm(), 1e-12);
  EXPECT_TRUE(std::isinf(RayDistance(box, Vec3(0.11, 0.0, 1.97).normalized())));  // beside it
  EXPECT_TRUE(std::isinf(RayDistance(box, -Vec3::UnitZ())));  // behind the camera
  // A grazing ray along the side face x = 0.1 beyond the near face's corner meets the side face.
  const Vec3 s = Vec3(0.1, 0.0, 2.0).normalized();
  EXPECT_NEAR(RayDistance(box, s), 1.97 * s.norm() / s.z(), 1e-9);
  // The slab answer against brute-force marching along the ray, for random rays through the box's neighbourhood.
  Rng rng(3, 7);
  int hits = 0;
  for (int i = 0; i < 2000; ++i) {
    const Vec3 dir = Vec3(rng.Uniform(-0.15, 0.15), rng.Uniform(-0.08, 0.08), 2.0).normalized();
    double march = std::numeric_limits<double>::infinity();
    for (double t = 1.9; t < 2.2; t += 1e-5) {
      const Vec3 p = t * dir;
      if (p.x() >= -0.1 && p.x() <= 0.1 && std::abs(p.y()) <= 0.05 && std::abs(p.z() - 2.0) <= 0.03) {
        march = t;
        break;
      }
    }
    const double slab = RayDistance(box, dir);
    if (std::isinf(march)) {
      EXPECT_TRUE(std::isinf(slab)) << i;
    } else {
      ++hits;
      EXPECT_NEAR(slab, march, 2e-5) << i;
    }
  }
  EXPECT_GT(hits, 500);
}

TEST(RandomSceneTest, SeededDrawsAreValidVariedAndReproducible) {
  double smallest = 1e9, largest = 0.0;
  int distorted = 0, non_planar = 0;
  for (std::uint64_t seed = 1; seed <= 12; ++seed) {
    const Scene a = RandomScene(seed), b = RandomScene(seed);
    EXPECT_EQ(ValidateScene(a), "") << seed;
    EXPECT_EQ(a.platform.A_in_base(0), b.platform.A_in_base(0));
    EXPECT_EQ(a.cameras.size(), b.cameras.size());
    EXPECT_GE(a.cameras.size(), 3u);
    EXPECT_LE(a.cameras.size(), 6u);
    double r = 0.0;
    for (int j = 0; j < 6; ++j) r = std::max(r, a.platform.A_in_base(j).head<2>().norm());
    smallest = std::min(smallest, 2 * r);
    largest = std::max(largest, 2 * r);
    EXPECT_GE(2 * r, 0.1 * 0.99);
    EXPECT_LE(2 * r, 1.5 * 1.01);
    distorted += a.cameras[0].intrinsics.has_distortion();
    non_planar += std::abs(a.platform.A_in_base(0).z()) > 0.0;
    EXPECT_NO_THROW(ResolvePosePlan(a.platform, a.pose_plan, a.seed)) << seed;
  }
  EXPECT_LT(smallest, 0.3);
  EXPECT_GT(largest, 0.6);
  EXPECT_GT(distorted, 0);
  EXPECT_LT(distorted, 12);
  EXPECT_GT(non_planar, 0);
  RandomSceneOptions bad;
  bad.min_size_m = 0.0;
  EXPECT_THROW(RandomScene(1, bad), InputError);
}

}  // namespace
}  // namespace sgcal
