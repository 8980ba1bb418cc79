#include "scenes/camera.h"

#include <gtest/gtest.h>

#include "tests/test_util.h"

namespace sgcal {
namespace {

TEST(CameraTest, FocalLengthAndPitchGiveK) {
  const auto k = PinholeIntrinsics::FromFocalLength(6.0, 4.65, 1024, 768);
  EXPECT_NEAR(k.fx, 6e-3 / 4.65e-6, 1e-9);
  EXPECT_EQ(k.fx, k.fy);
  // Pixel (0, 0) is the centre of the top-left pixel: the image centre is at ((w-1)/2, (h-1)/2).
  EXPECT_EQ(k.cx, 511.5);
  EXPECT_EQ(k.cy, 383.5);
  EXPECT_EQ(k.Validate(), "");
}

TEST(CameraTest, ProjectionIsKTimesTheNormalisedPoint) {
  PinholeIntrinsics k;
  k.fx = 1000;
  k.fy = 1100;
  k.cx = 300.25;
  k.cy = 200.75;
  const Vec2 px = k.Project(Vec3(0.1, -0.2, 2.0));
  EXPECT_DOUBLE_EQ(px.x(), 1000 * 0.05 + 300.25);
  EXPECT_DOUBLE_EQ(px.y(), 1100 * -0.1 + 200.75);
  const Vec3 h = k.K() * Vec3(0.1, -0.2, 2.0);
  EXPECT_NEAR((h.head<2>() / h.z() - px).norm(), 0.0, 1e-12);
}

TEST(CameraTest, LookAtPutsTheTargetOnTheOpticalAxisWithYDown) {
  const Vec3 eye(0.75, 0.1, 0.2), target(0, 0, 0.15);
  const auto T = LookAt(eye, target, Vec3::UnitZ());
  ASSERT_TRUE(T.has_value());
  const Vec3 t_camera = T->inverse() * target;
  EXPECT_NEAR(t_camera.x(), 0.0, 1e-15);
  EXPECT_NEAR(t_camera.y(), 0.0, 1e-15);
  EXPECT_NEAR(t_camera.z(), (target - eye).norm(), 1e-15);
  // A point above the target images above the centre: smaller v (y down).
  const Vec3 above = T->inverse() * (target + Vec3(0, 0, 0.1));
  EXPECT_LT(above.y(), 0.0);
  EXPECT_NEAR(T->linear().determinant(), 1.0, 1e-15);
  EXPECT_FALSE(LookAt(eye, eye + Vec3::UnitZ(), Vec3::UnitZ()).has_value());  // up along the view
}

TEST(CameraTest, ValidateRejectsNonsense) {
  PinholeIntrinsics k = PinholeIntrinsics::FromFocalLength(6, 4.65, 1024, 768);
  k.fx = -1;
  EXPECT_NE(k.Validate().find("fx"), std::string::npos);
  k = PinholeIntrinsics::FromFocalLength(6, 4.65, 0, 768);
  EXPECT_NE(k.Validate().find("width"), std::string::npos);
}

}  // namespace
}  // namespace sgcal
