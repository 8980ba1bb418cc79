// The plausibility of an identified model, without the truth, on the paper
// protocol with injected noise: ml's own estimate is plausible; offsets
// beyond a quarter of the stroke from the a priori, a leg shorter than its own
// body, and a model that cannot reach the observed poses are implausible and
// named; the a priori (2 mm off) is only inconsistent with the data.
#include "calib/solution_check.h"

#include <cmath>
#include <cstdio>
#include <string>

#include <gtest/gtest.h>

#include "calib/simulation.h"
#include "scenes/default_scene.h"
#include "scenes/identification.h"

namespace sgcal {
namespace {

struct Fixture {
  TrialResult trial;
  std::vector<PlacementMeasurements> grouped;
  SolutionCheckOptions options;
};

Fixture MakeTrial(std::uint64_t seed) {
  SimulationOptions o;
  o.calibration.method = CalibrationMethod::kMaximumLikelihood;
  Fixture f;
  f.trial = RunTrial(DefaultScene(), seed, 0, o);
  f.grouped = GroupByPose(f.trial.observations, AxisPoint::kLs, "test");
  f.options.ml.encoder_sigma_m = o.encoder_noise_m / std::sqrt(3.0);
  return f;
}

bool AnyProblemNames(const SolutionCheck& c, const std::string& what) {
  for (const std::string& p : c.problems)
    if (p.find(what) != std::string::npos) return true;
  return false;
}

TEST(SolutionCheckTest, OwnEstimateIsPlausibleAndReachesEveryPose) {
  for (std::uint64_t seed : {31u, 32u, 33u}) {
    const Fixture f = MakeTrial(seed);
    ASSERT_TRUE(f.trial.ok) << f.trial.error;
    const SolutionCheck c =
        CheckSolution(f.grouped, *f.trial.a_priori, f.trial.identified, f.trial.calibration.ml, f.options);
    EXPECT_EQ(c.verdict, SolutionVerdict::kPlausible) << c.Verdict();
    EXPECT_TRUE(c.problems.empty());
    EXPECT_EQ(c.poses_checked, 45);  // 3 placements x 15 poses, the a priori reaches all of them
    EXPECT_EQ(c.poses_fk_failed, 0);
    ASSERT_TRUE(c.consistency.has_value()) << c.consistency_note;
    EXPECT_EQ(c.Json()["verdict"], "plausible");
  }
}

TEST(SolutionCheckTest, APrioriIsInconsistentNotImplausible) {
  const Fixture f = MakeTrial(31);
  ASSERT_TRUE(f.trial.ok) << f.trial.error;
  const SolutionCheck c = CheckSolution(f.grouped, *f.trial.a_priori, f.trial.initial, f.trial.calibration.ml, f.options);
  EXPECT_EQ(c.verdict, SolutionVerdict::kInconsistent) << c.Verdict();
  EXPECT_TRUE(c.problems.empty());
  EXPECT_EQ(c.poses_fk_failed, 0);
}

TEST(SolutionCheckTest, OffsetsOutsideTheStrokeAreNamed) {
  const Fixture f = MakeTrial(31);
  ASSERT_TRUE(f.trial.ok) << f.trial.error;
  const Platform& a_priori = *f.trial.a_priori;
  const double stroke_m = a_priori.q_max_m() - a_priori.q_min_m();
  SolutionCheckOptions no_lr = f.options;
  no_lr.check_consistency = false;
  // Just inside and just outside a quarter of the stroke from the a priori offset.
  IdentificationParameters inside = f.trial.identified, outside = f.trial.identified;
  inside[ParameterIndex("q0_3")] = a_priori.q0_m(2) + 0.24 * stroke_m;
  outside[ParameterIndex("q0_3")] = a_priori.q0_m(2) - 0.26 * stroke_m;
  const SolutionCheck ci = CheckSolution(f.grouped, a_priori, inside, std::nullopt, no_lr);
  EXPECT_FALSE(AnyProblemNames(ci, "q0_3")) << ci.Verdict();
  const SolutionCheck co = CheckSolution(f.grouped, a_priori, outside, std::nullopt, no_lr);
  EXPECT_EQ(co.verdict, SolutionVerdict::kImplausible);
  EXPECT_TRUE(AnyProblemNames(co, "q0_3 = ")) << co.Verdict();
  EXPECT_FALSE(AnyProblemNames(co, "q0_1 = ")) << co.Verdict();
  // The paper method's failure on Cycles images: q0 of -14 mm for a true 270 mm, a leg shorter than its body.
  IdentificationParameters negative = f.trial.identified;
  negative[ParameterIndex("q0_5")] = -0.014;
  const SolutionCheck cn = CheckSolution(f.grouped, a_priori, negative, std::nullopt, no_lr);
  EXPECT_EQ(cn.verdict, SolutionVerdict::kImplausible);
  EXPECT_TRUE(AnyProblemNames(cn, "expected longer than its observed body")) << cn.Verdict();
  EXPECT_EQ(cn.consistency_note, "switched off");
}

TEST(SolutionCheckTest, ModelThatCannotReachTheObservedPosesIsImplausible) {
  const Fixture f = MakeTrial(31);
  ASSERT_TRUE(f.trial.ok) << f.trial.error;
  // The base joints three times as far from A1: no effector pose gives the observed leg lengths.
  IdentificationParameters far = f.trial.identified;
  for (int i = 0; i < kNumParameters; ++i)
    if (ParameterNames()[static_cast<size_t>(i)].find("_A") != std::string::npos) far[i] *= 3.0;
  const SolutionCheck c = CheckSolution(f.grouped, *f.trial.a_priori, far, f.trial.calibration.ml, f.options);
  EXPECT_EQ(c.verdict, SolutionVerdict::kImplausible) << c.Verdict();
  EXPECT_FALSE(AnyProblemNames(c, "q0_")) << c.Verdict();  // the offsets are fine: only the geometry fails
  EXPECT_TRUE(c.poses_fk_failed == c.poses_checked || AnyProblemNames(c, "not a platform")) << c.Verdict();
  EXPECT_NE(c.Verdict().find("implausible: "), std::string::npos);
  std::printf("%s\n", c.Verdict().c_str());
}

TEST(SolutionCheckTest, OptionsAreValidated) {
  SolutionCheckOptions o;
  EXPECT_EQ(o.Validate(), "");
  o.offset_margin_of_stroke = 0.0;
  EXPECT_NE(o.Validate().find("offset_margin_of_stroke"), std::string::npos);
}

}  // namespace
}  // namespace sgcal
