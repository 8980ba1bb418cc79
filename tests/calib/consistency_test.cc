// The likelihood-ratio check of an identified model against the data, on the
// paper protocol with the injected noise (Table 1 in degrees): the truth
// passes as often as chi^2_30 says, ml's own estimate passes, a model 2 mm off
// (the a priori) fails every time.
#include "calib/consistency.h"

#include <cmath>
#include <cstdio>

#include <gtest/gtest.h>

#include "calib/simulation.h"
#include "scenes/default_scene.h"
#include "scenes/errors.h"
#include "scenes/identification.h"

namespace sgcal {
namespace {

TEST(ConsistencyTest, TruthPassesLikeChiSquareWrongModelsFail) {
  const Scene scene = DefaultScene();
  SimulationOptions o;
  o.calibration.method = CalibrationMethod::kMaximumLikelihood;
  const int trials = 16;
  double sum_lr_truth = 0.0;
  int truth_rejected = 0;
  for (int t = 0; t < trials; ++t) {
    const TrialResult r = RunTrial(scene, 31, t, o);
    ASSERT_TRUE(r.ok) << r.error;
    const auto grouped = GroupByPose(r.observations, AxisPoint::kLs, "test");
    BundleAdjustmentOptions bo;
    bo.encoder_sigma_m = o.encoder_noise_m / std::sqrt(3.0);
    const ConsistencyCheck own = CheckConsistency(grouped, *r.a_priori, r.identified, r.calibration.ml, bo);
    EXPECT_LT(own.likelihood_ratio, 1.0) << own.Verdict();
    EXPECT_TRUE(own.consistent);
    const ConsistencyCheck truth = CheckConsistency(grouped, *r.a_priori, r.ground_truth, r.calibration.ml, bo);
    sum_lr_truth += truth.likelihood_ratio;
    truth_rejected += !truth.consistent;
    const ConsistencyCheck a_priori = CheckConsistency(grouped, *r.a_priori, r.initial, r.calibration.ml, bo);
    EXPECT_FALSE(a_priori.consistent) << a_priori.Verdict();
    EXPECT_GT(a_priori.plane_rms_m, own.plane_rms_m);
  }
  // chi^2_30: mean 30, the mean of 16 draws has std sqrt(60 / 16) = 1.9; at the 0.999 quantile a
  // rejection has probability 0.001 per trial, so 2 of 16 is already far beyond chance.
  std::printf("mean likelihood ratio at the truth %.1f over %d trials (chi^2_30: 30), %d rejected\n", sum_lr_truth / trials,
              trials, truth_rejected);
  EXPECT_NEAR(sum_lr_truth / trials, 30.0, 9.0);
  EXPECT_LE(truth_rejected, 1);
}

// A method whose model puts the home pose outside the stroke (a poor method's
// q0, as the paper method's on photoreal images) is still judged, and fails.
TEST(ConsistencyTest, ModelOutsideTheStrokeIsJudgedNotRefused) {
  const Scene scene = DefaultScene();
  SimulationOptions o;
  o.calibration.method = CalibrationMethod::kMaximumLikelihood;
  const TrialResult r = RunTrial(scene, 31, 0, o);
  ASSERT_TRUE(r.ok) << r.error;
  const auto grouped = GroupByPose(r.observations, AxisPoint::kLs, "test");
  BundleAdjustmentOptions bo;
  bo.encoder_sigma_m = o.encoder_noise_m / std::sqrt(3.0);
  IdentificationParameters off = r.identified;
  const double stroke_m = r.a_priori->q_max_m() - r.a_priori->q_min_m();
  off[ParameterIndex("q0_2")] -= 0.6 * stroke_m;  // leg 2's home reading beyond q_max
  EXPECT_THROW(PlatformFromParameters(off, *r.a_priori, IdentificationFrames{}), InputError);
  const ConsistencyCheck c = CheckConsistency(grouped, *r.a_priori, off, r.calibration.ml, bo);
  EXPECT_FALSE(c.consistent) << c.Verdict();
  EXPECT_GT(c.plane_rms_m, 10 * c.free_plane_rms_m);
}

}  // namespace
}  // namespace sgcal
