#include "scenes/geometry.h"

#include <gtest/gtest.h>

#include "tests/test_util.h"

namespace sgcal {
namespace {

TEST(GeometryTest, ExpLogRoundTripOverAllAngles) {
  Rng rng(11, 0);
  for (int i = 0; i < 2000; ++i) {
    Vec3 axis(rng.Normal(), rng.Normal(), rng.Normal());
    axis.normalize();
    const double angle = i == 0 ? 0.0 : i == 1 ? 1e-9 : i == 2 ? M_PI - 1e-7 : rng.Uniform(0.0, M_PI - 1e-9);
    const Vec3 w = angle * axis;
    const Mat3 R = ExpSO3(w);
    EXPECT_NEAR((R.transpose() * R - Mat3::Identity()).norm(), 0.0, 1e-14);
    EXPECT_NEAR(R.determinant(), 1.0, 1e-14);
    EXPECT_NEAR((LogSO3(R) - w).norm(), 0.0, 1e-8 + 1e-13 / std::max(angle, 1e-3)) << "angle " << angle;
    // Agrees with Eigen's angle-axis.
    EXPECT_NEAR((R - Eigen::AngleAxisd(angle, axis).toRotationMatrix()).norm(), 0.0, 1e-14);
  }
}

TEST(GeometryTest, RpyRoundTrip) {
  Rng rng(12, 0);
  for (int i = 0; i < 1000; ++i) {
    const Vec3 rpy(rng.Uniform(-3, 3), rng.Uniform(-1.5, 1.5), rng.Uniform(-3, 3));
    EXPECT_NEAR((RpyFromRotation(RotationFromRpy(rpy)) - rpy).norm(), 0.0, 1e-12);
  }
  // Roll about x comes first: Rx(roll) then Ry then Rz.
  const Mat3 R = RotationFromRpy(Vec3(0.1, 0.0, 0.0));
  EXPECT_NEAR((R * Vec3::UnitY() - Vec3(0, std::cos(0.1), std::sin(0.1))).norm(), 0.0, 1e-15);
}

TEST(GeometryTest, NearestRotationRepairsRoundedMatrices) {
  Rng rng(13, 0);
  const Mat3 R = testing::RandomRotation(rng, 3.0);
  Mat3 noisy = R;
  noisy(0, 1) += 1e-7;
  const Mat3 fixed = NearestRotation(noisy);
  EXPECT_NEAR((fixed.transpose() * fixed - Mat3::Identity()).norm(), 0.0, 1e-14);
  EXPECT_LT((fixed - R).norm(), 1e-7);
}

// Kabsch: random rigid motions of random point sets are recovered exactly,
// and a mirrored set gets a proper rotation (det +1), never the reflection.
TEST(GeometryTest, BestRigidMotionRecoversRandomMotionsAndStaysProper) {
  Rng rng(14, 0);
  for (int trial = 0; trial < 200; ++trial) {
    const Iso3 T = testing::RandomRigid(rng, 3.1, 2.0);
    std::vector<Vec3> src, dst;
    const int n = 3 + trial % 8;
    for (int i = 0; i < n; ++i) {
      src.emplace_back(rng.Uniform(-1, 1), rng.Uniform(-1, 1), rng.Uniform(-1, 1));
      dst.push_back(T * src.back());
    }
    const Iso3 E = BestRigidMotion(src, dst);
    EXPECT_LT(testing::PositionError(E, T), 1e-12) << trial;
    EXPECT_LT(testing::RotationError(E, T), 1e-12) << trial;
    std::vector<Vec3> mirrored = dst;
    for (Vec3& p : mirrored) p.z() = -p.z();
    EXPECT_NEAR(BestRigidMotion(src, mirrored).linear().determinant(), 1.0, 1e-12);
  }
}

}  // namespace
}  // namespace sgcal
