#include "calib/evaluation.h"

#include <gtest/gtest.h>

#include "calib/calibration_report.h"
#include "scenes/perturbation.h"
#include "tests/test_util.h"

namespace sgcal {
namespace {

TEST(EvaluationTest, CalibrationGainIsEquation12) {
  EXPECT_DOUBLE_EQ(CalibrationGain(1.0, 3.0, 1.0), 1.0);   // perfect
  EXPECT_DOUBLE_EQ(CalibrationGain(3.0, 3.0, 1.0), 0.0);   // no better
  EXPECT_DOUBLE_EQ(CalibrationGain(1.2, 3.0, 1.0), 0.9);   // error 0.2 of 2
  EXPECT_DOUBLE_EQ(CalibrationGain(-7.0, 3.0, 1.0), -3.0); // worse: negative, as Table 2's z_B6
}

TEST(EvaluationTest, AccuracyIsZeroForTheTruthAndGrowsWithTheError) {
  const Platform nominal = Platform::Create(DeltalabPlatformSpec());
  const IdentificationParameters truth = ParametersFromPlatform(PerturbPlatform(nominal, 1));
  const IdentificationParameters apriori = ParametersFromPlatform(nominal);
  std::vector<PerLeg<double>> readings;
  PosePlan plan;
  plan.kind = PosePlan::Kind::kRandomWorkspace;
  plan.count = 10;
  for (const Iso3& T : ResolvePosePlan(nominal, plan, 2)) readings.push_back(InverseKinematics(nominal, T).encoder_m);
  const AccuracySummary same = EvaluateAccuracy(truth, truth, nominal, readings);
  EXPECT_EQ(same.poses, 10);
  EXPECT_LT(same.max_position_error_m, 1e-12);
  EXPECT_LT(same.max_orientation_error_rad, 1e-12);
  const AccuracySummary before = EvaluateAccuracy(truth, apriori, nominal, readings);
  EXPECT_EQ(before.poses, 10);
  // 2 mm parameter errors move the end effector by millimetres, not micrometres or metres.
  EXPECT_GT(before.mean_position_error_m, 1e-4);
  EXPECT_LT(before.mean_position_error_m, 2e-2);
  EXPECT_GT(before.mean_orientation_error_rad, 1e-4);
  // A model halfway to the truth is better than the a priori one.
  IdentificationParameters half = apriori;
  for (int i = 0; i < kNumParameters; ++i) half[i] = 0.5 * (apriori[i] + truth[i]);
  EXPECT_LT(EvaluateAccuracy(truth, half, nominal, readings).mean_position_error_m, before.mean_position_error_m);
}

// Where forward kinematics failed at every pose there is no error: null in
// the report, never a 0.0 that reads as a perfect model.
TEST(EvaluationTest, AccuracyJsonIsNullWhereForwardKinematicsFailedEverywhere) {
  AccuracySummary before;
  before.poses = 10;
  before.mean_position_error_m = 8e-3;
  before.max_orientation_error_rad = 0.02;
  AccuracySummary after;
  after.failed = 10;
  const nlohmann::json j = AccuracyJson(before, after);
  EXPECT_EQ(j["poses"], 0);
  EXPECT_EQ(j["failed_poses"], 10);
  EXPECT_DOUBLE_EQ(j["position_error_before_m"].get<double>(), 8e-3);
  EXPECT_DOUBLE_EQ(j["max_orientation_error_before_rad"].get<double>(), 0.02);
  for (const char* key : {"position_error_after_m", "orientation_error_after_rad", "max_position_error_after_m",
                          "max_orientation_error_after_rad"})
    EXPECT_TRUE(j[key].is_null()) << key;
}

}  // namespace
}  // namespace sgcal
