#include "scenes/pose_plan.h"

#include <gtest/gtest.h>

#include "scenes/errors.h"
#include "tests/test_util.h"

namespace sgcal {
namespace {

TEST(PosePlanTest, ExtremeLegLengthsPutEveryLegInAnOuterBand) {
  const Scene scene = DefaultScene();
  const Platform& p = scene.platform;
  const PosePlan& plan = scene.pose_plan;
  const std::vector<Iso3> poses = ResolvePosePlan(p, plan, scene.seed);
  ASSERT_EQ(poses.size(), 15u);
  const double margin = plan.workspace.stroke_margin_m;
  const double band = plan.band_fraction * (p.q_max_m() - p.q_min_m() - 2 * margin);
  int high = 0;
  for (const Iso3& T : poses) {
    EXPECT_EQ(WorkspaceViolation(p, T, plan.workspace), "");
    for (double q : InverseKinematics(p, T).encoder_m) {
      const bool near_min = q >= p.q_min_m() + margin - 1e-12 && q <= p.q_min_m() + margin + band + 1e-12;
      const bool near_max = q <= p.q_max_m() - margin + 1e-12 && q >= p.q_max_m() - margin - band - 1e-12;
      EXPECT_TRUE(near_min || near_max) << "encoder reading " << q;
      high += near_max;
    }
  }
  EXPECT_GT(high, 15);       // both ends are used
  EXPECT_LT(high, 6 * 15 - 15);
  // Same seed, same poses; another seed, others.
  const auto again = ResolvePosePlan(p, plan, scene.seed);
  const auto other = ResolvePosePlan(p, plan, scene.seed + 1);
  for (size_t k = 0; k < poses.size(); ++k) EXPECT_EQ(poses[k].matrix(), again[k].matrix());
  EXPECT_NE(poses[0].matrix(), other[0].matrix());
}

TEST(PosePlanTest, RandomWorkspacePosesAreInsideTheBoxAndTheWorkspace) {
  const Scene scene = DefaultScene();
  PosePlan plan;
  plan.kind = PosePlan::Kind::kRandomWorkspace;
  plan.count = 50;
  const auto poses = ResolvePosePlan(scene.platform, plan, 3);
  ASSERT_EQ(poses.size(), 50u);
  const Iso3& home = scene.platform.T_base_effector_home();
  for (const Iso3& T : poses) {
    EXPECT_EQ(WorkspaceViolation(scene.platform, T, plan.workspace), "");
    const Vec3 d = T.translation() - home.translation();
    for (int i = 0; i < 3; ++i) EXPECT_LE(std::abs(d[i]), plan.translation_half_range_m[i]);
  }
}

TEST(PosePlanTest, ExplicitPoseOutsideTheStrokeNamesIt) {
  const Scene scene = DefaultScene();
  PosePlan plan;
  plan.kind = PosePlan::Kind::kExplicit;
  plan.poses.push_back({.T_base_effector = scene.platform.T_base_effector_home(), .encoder_m = std::nullopt});
  plan.poses.push_back({.T_base_effector = MakeIso3(Mat3::Identity(), Vec3(0, 0, 0.45)), .encoder_m = std::nullopt});
  try {
    ResolvePosePlan(scene.platform, plan, 1);
    FAIL() << "expected an InputError";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("poses.list[1]"), std::string::npos) << e.what();
    EXPECT_NE(std::string(e.what()).find("outside the stroke"), std::string::npos) << e.what();
  }
  // Readings outside the stroke.
  PosePlan readings;
  readings.kind = PosePlan::Kind::kExplicit;
  readings.poses.push_back({.T_base_effector = std::nullopt, .encoder_m = PerLeg<double>{0.05, 0.05, 0.05, 0.05, 0.05, 0.2}});
  EXPECT_THROW(ResolvePosePlan(scene.platform, readings, 1), InputError);
}

TEST(PosePlanTest, ImpossiblePlanIsARunErrorNotAHang) {
  const Scene scene = DefaultScene();
  PosePlan plan;
  plan.kind = PosePlan::Kind::kRandomWorkspace;
  plan.count = 3;
  plan.workspace.min_rcond = 0.99;  // no pose is that well conditioned
  plan.max_attempts_per_pose = 50;
  EXPECT_THROW(ResolvePosePlan(scene.platform, plan, 1), RunError);
}

// The fuzz finding tests/fuzz/crashes/scene_yaml/pose_plan_slow_min_rcond.yaml:
// about 1 extreme-length pose in 7,500 passes min_rcond 0.095, so 100 poses
// would take ~750,000 draws (20 s). The plan fails fast, quoting the rate,
// after far fewer draws than the budget.
TEST(PosePlanTest, PlanThatWouldExceedTheDrawBudgetFailsFastWithTheRate) {
  const Scene scene = DefaultScene();
  PosePlan plan = scene.pose_plan;
  plan.count = 100;
  plan.workspace.stroke_margin_m = 0.001;
  plan.workspace.min_rcond = 0.095;
  plan.max_attempts_per_pose = 100000;
  try {
    ResolvePosePlan(scene.platform, plan, scene.seed);
    FAIL() << "expected a RunError";
  } catch (const RunError& e) {
    const std::string what = e.what();
    EXPECT_NE(what.find("of 100 poses found in"), std::string::npos) << what;
    EXPECT_NE(what.find("accepted"), std::string::npos) << what;
    EXPECT_NE(what.find("min_rcond"), std::string::npos) << what;
    const size_t at = what.find("found in ") + 9;
    const long draws = std::stol(what.substr(at));
    EXPECT_GE(draws, 10000);                                // a rate worth projecting from
    EXPECT_LT(draws, MaxTotalPoseAttempts(plan.count) / 4);  // ... long before the budget
  }
  EXPECT_EQ(MaxTotalPoseAttempts(100), 201000);
}

}  // namespace
}  // namespace sgcal
