#include "scenes/identification.h"

#include <gtest/gtest.h>

#include "scenes/kinematics.h"
#include "scenes/errors.h"

#include "scenes/perturbation.h"
#include "tests/test_util.h"

namespace sgcal {
namespace {

// The platform described in arbitrary CAD frames: the default platform moved by
// random rigid transforms of its base and effector frames, then perturbed.
Platform RandomCadPlatform(std::uint64_t seed) {
  Rng rng(seed, 99);
  PlatformSpec spec = DeltalabPlatformSpec();
  const Iso3 T_base_new = testing::RandomRigid(rng, M_PI, 0.5);   // new base CAD frame <- old
  const Iso3 T_eff_new = testing::RandomRigid(rng, M_PI, 0.5);
  for (size_t j = 0; j < 6; ++j) {
    spec.A_in_base[j] = T_base_new * spec.A_in_base[j] + Vec3(rng.Uniform(-1, 1), rng.Uniform(-1, 1), rng.Uniform(-1, 1)) * 2e-3;
    spec.B_in_effector[j] = T_eff_new * spec.B_in_effector[j] + Vec3(rng.Uniform(-1, 1), rng.Uniform(-1, 1), rng.Uniform(-1, 1)) * 2e-3;
  }
  spec.T_base_effector_home = T_base_new * spec.T_base_effector_home * T_eff_new.inverse();
  spec.joint_limits.reset();  // the base frame's z is no longer the plate normal
  return Platform::Create(spec);
}

TEST(IdentificationTest, NamesFollowTable2AndConventions) {
  const std::array<std::string, 30> expected = {
      "x_A2", "y_A2", "z_A2", "x_A3", "x_A4", "y_A4", "z_A4", "x_A5", "y_A5", "x_A6", "y_A6", "z_A6",
      "x_B2", "y_B2", "z_B2", "x_B3", "x_B4", "y_B4", "z_B4", "x_B5", "y_B5", "x_B6", "y_B6", "z_B6",
      "q0_1", "q0_2", "q0_3", "q0_4", "q0_5", "q0_6"};
  EXPECT_EQ(ParameterNames(), expected);
  for (int i = 0; i < 30; ++i) EXPECT_EQ(ParameterIndex(expected[static_cast<size_t>(i)]), i);
  EXPECT_EQ(ParameterIndex("x_A1"), -1);  // fixed by the frame: not a parameter
}

TEST(IdentificationTest, FrameHasA1AtOriginA3OnXAndA5InXyWithPositiveY) {
  for (std::uint64_t seed = 0; seed < 50; ++seed) {
    const Platform p = RandomCadPlatform(seed);
    const IdentificationFrames f = ComputeIdentificationFrames(p);
    const Iso3 T_id_base = f.T_base_base_id.inverse();
    const Vec3 a1 = T_id_base * p.A_in_base(0), a3 = T_id_base * p.A_in_base(2), a5 = T_id_base * p.A_in_base(4);
    EXPECT_NEAR(a1.norm(), 0.0, 1e-15);
    EXPECT_NEAR(a3.y(), 0.0, 1e-15);
    EXPECT_NEAR(a3.z(), 0.0, 1e-15);
    EXPECT_GT(a3.x(), 0.0);
    EXPECT_NEAR(a5.z(), 0.0, 1e-15);
    EXPECT_GT(a5.y(), 0.0);
    const IdentificationParameters params = ParametersFromPlatform(p);
    EXPECT_DOUBLE_EQ(params.at("x_A3"), a3.x());
    EXPECT_DOUBLE_EQ(params.at("y_A5"), a5.y());
  }
}

TEST(IdentificationTest, CadToParametersAndBackIsExact) {
  double worst = 0.0, worst_pose_m = 0.0;
  for (std::uint64_t seed = 0; seed < 200; ++seed) {
    const Platform p = RandomCadPlatform(seed);
    const Platform back = PlatformFromParameters(ParametersFromPlatform(p), p, ComputeIdentificationFrames(p));
    for (int j = 0; j < 6; ++j) {
      worst = std::max(worst, (back.A_in_base(j) - p.A_in_base(j)).norm());
      worst = std::max(worst, (back.B_in_effector(j) - p.B_in_effector(j)).norm());
      EXPECT_DOUBLE_EQ(back.q0_m(j), p.q0_m(j));
    }
    worst_pose_m = std::max(worst_pose_m, testing::PositionError(back.T_base_effector_home(), p.T_base_effector_home()));
  }
  std::printf("[ figures  ] CAD -> 30 parameters -> CAD: worst joint error %.3g m, home pose %.3g m\n", worst,
              worst_pose_m);
  EXPECT_LT(worst, 1e-12);
  EXPECT_LT(worst_pose_m, 1e-12);
}

TEST(IdentificationTest, IdentityFramesGiveThePlatformInItsIdentificationFrames) {
  const Platform p = RandomCadPlatform(3);
  const Platform id = PlatformFromParameters(ParametersFromPlatform(p), p, IdentificationFrames{});
  EXPECT_NEAR(id.A_in_base(0).norm(), 0.0, 1e-15);
  EXPECT_NEAR(id.B_in_effector(0).norm(), 0.0, 1e-15);
  // Same leg lengths at the (carried-over) home pose: the physical platform is unchanged.
  const auto a = InverseKinematics(p, p.T_base_effector_home());
  const auto b = InverseKinematics(id, id.T_base_effector_home());
  for (size_t j = 0; j < 6; ++j) EXPECT_NEAR(a.length_m[j], b.length_m[j], 1e-12);
  // Its own identification frames are the identity.
  const IdentificationFrames f = ComputeIdentificationFrames(id);
  EXPECT_TRUE(f.T_base_base_id.isApprox(Iso3::Identity(), 1e-12));
  EXPECT_TRUE(f.T_effector_effector_id.isApprox(Iso3::Identity(), 1e-12));
}

TEST(IdentificationTest, UnknownNameIsAnInputError) {
  EXPECT_THROW(IdentificationParameters{}.at("x_A7"), InputError);
}

}  // namespace
}  // namespace sgcal
