// Joint clearance (scenes/joint_clearance.h): offsets uniform in the ball, and
// the platform as it stands with them.
#include "scenes/joint_clearance.h"

#include <cmath>

#include <gtest/gtest.h>

#include "scenes/default_scene.h"
#include "scenes/kinematics.h"
#include "tests/test_util.h"

namespace sgcal {
namespace {

TEST(JointClearanceTest, OffsetsAreUniformInTheBallAndTheSeedDecides) {
  const double c = 20e-6;
  Rng rng(7, 1);
  double max_norm = 0.0, sum_sq = 0.0, inner = 0.0;
  Vec3 mean = Vec3::Zero();
  const int draws = 2000;
  for (int d = 0; d < draws; ++d)
    for (const Vec3& v : DrawJointOffsets(rng, c)) {
      max_norm = std::max(max_norm, v.norm());
      sum_sq += v.squaredNorm();
      mean += v;
      inner += v.norm() < 0.5 * c;
    }
  const double n = 12.0 * draws;
  EXPECT_LE(max_norm, c * (1.0 + 1e-12));
  EXPECT_GT(max_norm, 0.99 * c);
  // Uniform in a ball of radius c: E|v|^2 = 3/5 c^2, P(|v| < c/2) = 1/8, mean 0. With 24000 offsets one
  // sigma is 0.28 % of the first, 0.0021 of the second and 0.0029 c of each mean component; the bounds
  // are 3.5 sigma.
  EXPECT_NEAR(sum_sq / n, 0.6 * c * c, 0.01 * 0.6 * c * c);
  EXPECT_NEAR(inner / n, 0.125, 0.0075);
  EXPECT_LT((mean / n).cwiseAbs().maxCoeff(), 0.01 * c);
  // Deterministic in (seed, pose); other poses, other offsets; 0 clearance, none.
  EXPECT_EQ(DatasetJointOffsets(3, 4, c), DatasetJointOffsets(3, 4, c));
  EXPECT_NE(DatasetJointOffsets(3, 4, c)[0], DatasetJointOffsets(3, 5, c)[0]);
  EXPECT_NE(DatasetJointOffsets(3, 4, c)[0], DatasetJointOffsets(4, 4, c)[0]);
  for (const Vec3& v : DatasetJointOffsets(3, 4, 0.0)) EXPECT_EQ(v, Vec3::Zero());
}

TEST(JointClearanceTest, DisplacedPlatformMovesEachJointCentreByItsOffsetInTheBaseFrame) {
  const Platform nominal = Platform::Create(DeltalabPlatformSpec());
  Iso3 T = nominal.T_base_effector_home();
  T.rotate(Eigen::AngleAxisd(0.2, Vec3(0.3, -0.5, 0.8).normalized()));
  T.translation() += Vec3(0.01, -0.02, 0.015);
  const JointOffsets off = DatasetJointOffsets(11, 2, 0.5e-3);
  const Platform p = DisplacedPlatform(nominal, T, off);
  const LegState nominal_legs = InverseKinematics(nominal, T), legs = InverseKinematics(p, T);
  for (int j = 0; j < 6; ++j) {
    const size_t J = static_cast<size_t>(j);
    EXPECT_NEAR((p.A_in_base(j) - nominal.A_in_base(j) - off[J]).norm(), 0.0, 1e-15);
    EXPECT_NEAR((T * p.B_in_effector(j) - T * nominal.B_in_effector(j) - off[6 + J]).norm(), 0.0, 1e-15);
    // The leg, and so the encoder reading, follows the displaced centres; the offsets q0 stay.
    const Vec3 A = nominal.A_in_base(j) + off[J], B = T * nominal.B_in_effector(j) + off[6 + J];
    EXPECT_NEAR(legs.length_m[J], (B - A).norm(), 1e-14);
    EXPECT_NEAR(legs.encoder_m[J], (B - A).norm() - nominal.q0_m(j), 1e-14);
    EXPECT_NEAR((legs.u_in_base[J] - (B - A).normalized()).norm(), 0.0, 1e-14);
    EXPECT_EQ(p.q0_m(j), nominal.q0_m(j));
    // Each leg moves by no more than the two offsets allow.
    EXPECT_LE(std::abs(legs.length_m[J] - nominal_legs.length_m[J]), off[J].norm() + off[6 + J].norm() + 1e-15);
  }
  EXPECT_EQ(p.leg().radius_m, nominal.leg().radius_m);
}

}  // namespace
}  // namespace sgcal
