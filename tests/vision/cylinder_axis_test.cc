#include "vision/cylinder_axis.h"

#include <gtest/gtest.h>

#include "scenes/leg_projection.h"
#include "tests/test_util.h"

namespace sgcal {
namespace {

// The axis recovered from exact lines equals the truth to 1e-12 (eq. 4-5).
TEST(CylinderAxisTest, ExactOutlinesGiveTheExactAxis) {
  const PinholeIntrinsics k = PinholeIntrinsics::FromFocalLength(6, 4.65, 1024, 768);
  Rng rng(21, 0);
  double worst_u = 0, worst_svd = 0, worst_ls = 0;
  for (int i = 0; i < 1000; ++i) {
    const Vec3 A(rng.Uniform(-0.2, 0.2), rng.Uniform(-0.1, 0.2), rng.Uniform(0.5, 1.0));
    Vec3 u(rng.Uniform(-0.5, 0.5), rng.Uniform(-1, -0.5), rng.Uniform(-0.5, 0.5));
    u.normalize();
    const double R = 0.01;
    const auto img = ProjectLeg(k, A, u, R, 0.0, 0.2);
    ASSERT_TRUE(img.has_value());
    const auto axis = AxisFromOutlines(img->h_camera[0], img->h_camera[1], R);
    ASSERT_TRUE(axis.has_value());
    worst_u = std::max(worst_u, (axis->u_camera - u).norm());
    // M_svd: the axis point closest to the camera centre.
    const Vec3 closest = A - A.dot(u) * u;
    worst_svd = std::max(worst_svd, (axis->M_svd - closest).norm());
    // M_ls: on the axis, with y = 0.
    ASSERT_TRUE(axis->M_ls.has_value());
    EXPECT_EQ(axis->M_ls->y(), 0.0);
    worst_ls = std::max(worst_ls, (*axis->M_ls - A).cross(u).norm());
  }
  EXPECT_LT(worst_u, 1e-12);
  EXPECT_LT(worst_svd, 1e-12);
  EXPECT_LT(worst_ls, 1e-12);
}

TEST(CylinderAxisTest, ParallelNormalsHaveNoAxis) {
  EXPECT_FALSE(AxisFromOutlines(Vec3(1, 0, 0), Vec3(1, 0, 0), 0.01).has_value());
}

}  // namespace
}  // namespace sgcal
