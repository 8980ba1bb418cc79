#include "calib/paper_calibration.h"

#include <cmath>
#include <cstdio>

#include <gtest/gtest.h>

#include "calib/simulation.h"
#include "scenes/default_scene.h"
#include "scenes/errors.h"
#include "scenes/perturbation.h"
#include "scenes/random.h"
#include "tests/test_util.h"

namespace sgcal {
namespace {

SimulationOptions NoiseFree() {
  SimulationOptions o;
  o.noise = AxisNoise{0, 0, 0, 0, 0, 0, 0};
  o.encoder_noise_m = 0.0;
  o.shots = 1;
  o.trials = 1;
  return o;
}

// A scene whose true platform is off the nominal (non-planar plates, like a real one).
Scene PerturbedTruthScene(std::uint64_t seed) {
  Scene scene = DefaultScene();
  scene.platform = PerturbPlatform(scene.platform, seed);
  return scene;
}

TEST(PaperCalibrationTest, NoiseFreeObservationsGiveTheTrueParameters) {
  for (std::uint64_t seed : {1u, 2u, 3u}) {
    const Scene scene = PerturbedTruthScene(seed);
    for (AxisPoint point : {AxisPoint::kLs, AxisPoint::kSvd}) {
      SimulationOptions o = NoiseFree();
      o.calibration.axis_point = point;
      const TrialResult r = RunTrial(scene, 100 + seed, 0, o);
      ASSERT_TRUE(r.ok) << r.error;
      double worst = 0.0;
      for (int i = 0; i < kNumParameters; ++i) worst = std::max(worst, std::abs(r.identified[i] - r.ground_truth[i]));
      EXPECT_LT(worst, 1e-9) << "seed " << seed << " point " << ToString(point) << "\n"
                             << r.calibration.FullReport();
      EXPECT_LT(r.position_error_after_m, 1e-9);
      for (const PlacementReport& p : r.calibration.placements)
        for (const JointCentreFit& f : p.joints) EXPECT_LT(f.rms_m, 1e-12);
    }
  }
}

}  // namespace
}  // namespace sgcal

namespace sgcal {
namespace {

// Each cost function's Jacobian (as Ceres evaluates it) against central
// differences of its residual (step 1e-6 relative; agreement to 1e-6 relative).
// (ceres::GradientChecker's own numeric Jacobian in Ceres 2.1 disagrees with
// exact central differences by ~0.2 % on these functions, so it is not used.)
template <typename Functor, int... Sizes>
void ExpectDerivativesMatch(ceres::CostFunction* cost, std::vector<std::vector<double>> params) {
  std::unique_ptr<ceres::CostFunction> owned(cost);
  std::vector<double*> ptrs;
  for (auto& p : params) ptrs.push_back(p.data());
  std::vector<std::vector<double>> jac(params.size());
  std::vector<double*> jptrs;
  for (size_t b = 0; b < params.size(); ++b) {
    jac[b].resize(params[b].size());
    jptrs.push_back(jac[b].data());
  }
  double r0 = 0.0;
  ASSERT_TRUE(cost->Evaluate(ptrs.data(), &r0, jptrs.data()));
  for (size_t b = 0; b < params.size(); ++b)
    for (size_t i = 0; i < params[b].size(); ++i) {
      const double x = params[b][i], h = 1e-6 * std::max(1.0, std::abs(x));
      double rp = 0.0, rm = 0.0;
      params[b][i] = x + h;
      cost->Evaluate(ptrs.data(), &rp, nullptr);
      params[b][i] = x - h;
      cost->Evaluate(ptrs.data(), &rm, nullptr);
      params[b][i] = x;
      const double numeric = (rp - rm) / (2 * h);
      EXPECT_NEAR(jac[b][i], numeric, 1e-6 * std::max(1.0, std::abs(numeric))) << "block " << b << " parameter " << i;
    }
}

std::vector<double> Plate(std::uint64_t seed, double scale) {
  std::vector<double> p(12);
  Rng rng(seed, 1);
  for (double& v : p) v = scale * rng.Uniform(-1.0, 1.0);
  p[3] = std::abs(p[3]) + scale;  // x3 > 0
  return p;
}

TEST(PaperCalibrationTest, CostFunctionsMatchNumericDerivatives) {
  for (std::uint64_t seed = 1; seed <= 5; ++seed) {
    Rng rng(seed, 2);
    const int j = 1 + static_cast<int>(rng.UniformInt(5)), g = j + 1 + static_cast<int>(rng.UniformInt(static_cast<std::uint64_t>(6 - j)));
    ExpectDerivativesMatch<PairDistanceResidual>(PairDistanceResidual::Create(j, g, 0.2), {Plate(seed, 0.2)});
    DistanceChangeResidual::Leg lj{Vec3(0.1, 0.2, 0.8), Vec3(0.1, 0.9, 0.2).normalized(), Vec3(0.2, 0.9, 0.1).normalized(), 0.02, 0.07};
    DistanceChangeResidual::Leg lg{Vec3(-0.1, 0.2, 0.7), Vec3(-0.1, 0.9, 0.3).normalized(), Vec3(0.1, 0.95, 0.2).normalized(), 0.05, 0.01};
    ExpectDerivativesMatch<DistanceChangeResidual>(DistanceChangeResidual::Create(j, g, lj, lg),
                                                   {{0.27, 0.271, 0.269, 0.272, 0.268, 0.27}});
    const Vec3 h = Vec3(rng.Uniform(-1, 1), rng.Uniform(-1, 1), rng.Uniform(-1, 1)).normalized();
    std::vector<double> camera = {0.1, -0.2, 0.3, 0.05, -0.1, 0.7}, effector = {0.02, 0.01, -0.03, 0.0, 0.01, 0.3};
    ExpectDerivativesMatch<PlaneOnBaseJointResidual>(PlaneOnBaseJointResidual::Create(j, h, 0.01, 1e4),
                                                     {Plate(seed, 0.2), camera, {1e-4, 3e-5}});
    ExpectDerivativesMatch<PlaneOnEffectorJointResidual>(PlaneOnEffectorJointResidual::Create(g, h, -0.01, 1e4),
                                                         {Plate(seed + 10, 0.12), camera, effector, {-2e-4, -1e-5}});
    ExpectDerivativesMatch<LegLengthResidual>(LegLengthResidual::Create(g, 0.05, 1e5),
                                              {Plate(seed, 0.2), Plate(seed + 10, 0.12),
                                               {0.27, 0.271, 0.269, 0.272, 0.268, 0.27}, effector});
  }
}

TEST(PaperCalibrationTest, MaximumLikelihoodIsExactOnNoiseFreeObservations) {
  for (std::uint64_t seed : {1u, 2u}) {
    const Scene scene = PerturbedTruthScene(seed);
    SimulationOptions o = NoiseFree();
    o.calibration.method = CalibrationMethod::kMaximumLikelihood;
    o.calibration.ml.estimate_outline_bias = seed == 2;  // with the bias unknown too, it comes back as 0
    const TrialResult r = RunTrial(scene, 200 + seed, 0, o);
    ASSERT_TRUE(r.ok) << r.error;
    double worst = 0.0;
    for (int i = 0; i < kNumParameters; ++i) worst = std::max(worst, std::abs(r.identified[i] - r.ground_truth[i]));
    EXPECT_LT(worst, 1e-9) << r.calibration.FullReport();
    ASSERT_TRUE(r.calibration.ml.has_value());
    EXPECT_LT(std::abs(r.calibration.ml->outline_bias_rad), 1e-12);
  }
}

// Axes through a fixed point with small noise: the centre comes back, and the
// clearance verdict says "no clearance"; a joint that moves by 0.5 mm between
// poses (clearance) is flagged.
TEST(PaperCalibrationTest, JointCentreAndClearanceCheck) {
  const Vec3 A(0.05, 0.1, 0.8);
  Rng rng(3, 3);
  const double sigma_m = 10e-6;
  for (double clearance_m : {0.0, 0.5e-3}) {
    std::vector<AxisMeasurement> axes;
    std::vector<int> idx;
    for (int k = 0; k < 20; ++k) {
      const Vec3 u = Vec3(rng.Uniform(-0.3, 0.3), -1.0, rng.Uniform(-0.3, 0.3)).normalized();
      const Vec3 play = clearance_m * Vec3(rng.Uniform(-1, 1), rng.Uniform(-1, 1), rng.Uniform(-1, 1));
      AxisMeasurement m;
      m.u = u;
      m.M = A + play + 0.15 * u + sigma_m * Vec3(rng.Normal(), rng.Normal(), rng.Normal());
      m.M_covariance = sigma_m * sigma_m * Eigen::Matrix3d::Identity();
      m.u_covariance = Eigen::Matrix3d::Zero();
      axes.push_back(m);
      idx.push_back(k);
    }
    const JointCentreFit fit = FitJointCentre(1, axes, idx);
    if (clearance_m == 0.0) {
      EXPECT_LT((fit.centre - A).norm(), 5 * sigma_m);
      EXPECT_EQ(fit.verdict, ClearanceVerdict::kNoClearance) << fit.noise_ratio;
      EXPECT_NEAR(fit.noise_ratio, 1.0, 0.4);
    } else {
      EXPECT_EQ(fit.verdict, ClearanceVerdict::kClearance) << fit.noise_ratio;
    }
  }
}

// The joint-clearance test on the paper protocol (Table 1 noise read in degrees, 3 shots, 15 poses, 3
// placements): without clearance it flags about alpha = 5 % of the base joints (20 trials x 6 joints; at
// most 10 % allowed for the sampling of 120 tests: P(>= 12 | 5 %) = 0.02), with 300 um of clearance
// every one; the statistic is the data's, so both methods report the same test. Measured here (seed 5):
// 6/120 at 0, 120/120 at 300 um; `sgcal simulate --joint-clearance-um C` (seed 1, 20 trials): 4/120 at 0,
// 3/120 at 20 um (the axis noise, ~40-90 um, hides it), 26/120 at 100 um (scripts/clearance_study.py).
TEST(PaperCalibrationTest, JointClearanceTestHoldsItsFalseAlarmRateAndFindsClearance) {
  const Scene scene = DefaultScene();
  for (double clearance_m : {0.0, 300e-6}) {
    SimulationOptions o;
    o.joint_clearance_m = clearance_m;
    int tested = 0, flagged = 0;
    for (int t = 0; t < 20; ++t) {
      o.calibration.method = CalibrationMethod::kPaper;
      const TrialResult paper = RunTrial(scene, 5, t, o);
      ASSERT_TRUE(paper.ok) << paper.error;
      o.calibration.method = CalibrationMethod::kMaximumLikelihood;
      const TrialResult ml = RunTrial(scene, 5, t, o);
      ASSERT_TRUE(ml.ok) << ml.error;
      ASSERT_EQ(paper.calibration.clearance.size(), 6u);
      ASSERT_EQ(ml.calibration.clearance.size(), 6u);
      for (size_t j = 0; j < 6; ++j) {
        const JointClearanceTest& c = paper.calibration.clearance[j];
        EXPECT_EQ(c.placements, 2);  // each base joint is seen from two of the three placements
        EXPECT_EQ(c.dof, 2 * (2 * 15 - 3));
        EXPECT_NEAR(ml.calibration.clearance[j].chi2, c.chi2, 1e-9 * c.chi2);
        ++tested;
        flagged += c.clearance;
      }
    }
    std::printf("[ figures  ] joint clearance %.0f um: %d of %d base joints flagged\n", clearance_m * 1e6, flagged,
                tested);
    if (clearance_m == 0.0)
      EXPECT_LE(flagged, tested / 10);
    else
      EXPECT_EQ(flagged, tested);
  }
}

TEST(PaperCalibrationTest, OutlierAxesAreReportedAndLeftOut) {
  const Vec3 A(0.0, 0.1, 0.7);
  Rng rng(4, 4);
  std::vector<AxisMeasurement> axes;
  std::vector<int> idx;
  for (int k = 0; k < 15; ++k) {
    const Vec3 u = Vec3(rng.Uniform(-0.3, 0.3), -1.0, rng.Uniform(-0.3, 0.3)).normalized();
    AxisMeasurement m;
    m.u = u;
    m.M = A + 0.1 * u + 10e-6 * Vec3(rng.Normal(), rng.Normal(), rng.Normal()) + (k == 6 ? Vec3(3e-3, 0, 0) : Vec3::Zero());
    m.M_covariance = 1e-10 * Eigen::Matrix3d::Identity();
    axes.push_back(m);
    idx.push_back(100 + k);
  }
  const JointCentreFit fit = FitJointCentre(2, axes, idx);
  ASSERT_EQ(fit.outlier_poses.size(), 1u);
  EXPECT_EQ(fit.outlier_poses[0], 106);
  EXPECT_EQ(fit.poses_used, 14);
  EXPECT_LT((fit.centre - A).norm(), 50e-6);
}

TEST(PaperCalibrationTest, RefusesWhatTheIdentifiabilityConditionsForbid) {
  const PerLeg<Vec3> plate = Platform::Create(DeltalabPlatformSpec()).spec().A_in_base;
  std::vector<PairDistance> d;
  // Two placements seeing {1,2,3,6} and {2,3,4,5}: 12 equations but joint... all seen; drop joint 6 entirely.
  for (int j = 1; j <= 5; ++j)
    for (int g = j + 1; g <= 5; ++g) d.push_back({j, g, 0, (plate[static_cast<size_t>(j - 1)] - plate[static_cast<size_t>(g - 1)]).norm()});
  for (int j = 1; j <= 5; ++j)
    for (int g = j + 1; g <= 5; ++g) d.push_back({j, g, 1, (plate[static_cast<size_t>(j - 1)] - plate[static_cast<size_t>(g - 1)]).norm()});
  StepSummary s;
  try {
    PlateFromDistances(d, plate, SolverOptions{}, "base joints", &s);
    FAIL() << "expected a refusal";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("no distance involves joint(s) 6"), std::string::npos) << e.what();
  }
  d.resize(10);
  EXPECT_THROW(PlateFromDistances(d, plate, SolverOptions{}, "base joints", &s), InputError);  // eq. 8: 10 < 12
}

// The paper's protocol (section 4.3.2) with a fixed seed: with Table 1's angles
// read in degrees the base plate's x and y gains are the paper's (Table 2:
// 83.8 % to 95.2 %; we test their median, single gains scatter by +-10 points
// over 100 trials); read in radians as printed, calibration makes them worse.
TEST(PaperCalibrationTest, PaperProtocolReproducesTable2WithTheDegreeReading) {
  const Scene scene = DefaultScene();
  SimulationOptions o;
  o.trials = 100;
  o.reading = AngleReading::kDegrees;
  const ReadingSummary deg = RunSimulation(scene, 2003, o);
  o.reading = AngleReading::kRadians;
  const ReadingSummary rad = RunSimulation(scene, 2003, o);
  EXPECT_LE(deg.trials_failed, 2);
  auto median = [](std::vector<double> v) {
    std::sort(v.begin(), v.end());
    return v.size() % 2 ? v[v.size() / 2] : 0.5 * (v[v.size() / 2 - 1] + v[v.size() / 2]);
  };
  std::vector<double> base_deg, effector_deg, xy_rad;
  for (int i = 0; i < 24; ++i) {
    const char c = ParameterNames()[static_cast<size_t>(i)][0];
    if (c != 'x' && c != 'y') continue;
    (i < 12 ? base_deg : effector_deg).push_back(deg.parameters[static_cast<size_t>(i)].mean_gain);
    if (rad.trials_ok > 0) xy_rad.push_back(rad.parameters[static_cast<size_t>(i)].median_gain);
  }
  EXPECT_GT(median(base_deg), 0.838);
  EXPECT_LT(median(base_deg), 0.952);
  EXPECT_GT(median(effector_deg), 0.5);  // lower than the paper's on this geometry (docs/calibration.md)
  ASSERT_FALSE(xy_rad.empty());
  EXPECT_LT(median(xy_rad), 0.0);
  // Before calibration the 2 mm a priori errors move the end effector by millimetres.
  EXPECT_GT(deg.position_error_before_m, 1e-3);
}

}  // namespace
}  // namespace sgcal

namespace sgcal {
namespace {

TEST(ObservationsTest, SaveThenLoadKeepsEveryValue) {
  SimulationOptions o;
  o.trials = 1;
  const TrialResult r = RunTrial(DefaultScene(), 5, 0, o);
  ASSERT_TRUE(r.ok) << r.error;
  const std::string path = ::testing::TempDir() + "/sgcal_obs_roundtrip.json";
  SaveObservations(r.observations, path);
  const ObservationSet back = LoadObservations(path);
  ASSERT_EQ(back.frames.size(), r.observations.frames.size());
  for (size_t f = 0; f < back.frames.size(); ++f) {
    const FrameObservation &a = r.observations.frames[f], &b = back.frames[f];
    EXPECT_EQ(a.camera, b.camera);
    EXPECT_EQ(a.pose_index, b.pose_index);
    for (size_t j = 0; j < 6; ++j) EXPECT_EQ(a.encoder_readings_m[j], b.encoder_readings_m[j]);
    ASSERT_EQ(a.legs.size(), b.legs.size());
    for (size_t l = 0; l < a.legs.size(); ++l) {
      EXPECT_EQ(a.legs[l].u_camera, b.legs[l].u_camera);
      EXPECT_EQ(a.legs[l].M_svd, b.legs[l].M_svd);
      EXPECT_EQ(a.legs[l].M_ls.has_value(), b.legs[l].M_ls.has_value());
      EXPECT_EQ(a.legs[l].h_camera.size(), b.legs[l].h_camera.size());
    }
  }
  // The detector's plane covariance round-trips exactly; an asymmetric one is refused, naming the field.
  ObservationSet with = r.observations;
  Eigen::Matrix<double, 6, 6> C;
  for (int i = 0; i < 6; ++i)
    for (int k = 0; k < 6; ++k) C(i, k) = 1e-8 * (1.0 + i + k) + (i == k ? 1e-6 : 0.0);
  with.frames[0].legs[0].h_covariance = C;
  SaveObservations(with, path);
  const ObservationSet again = LoadObservations(path);
  ASSERT_TRUE(again.frames[0].legs[0].h_covariance.has_value());
  EXPECT_EQ(*again.frames[0].legs[0].h_covariance, C);
  EXPECT_FALSE(again.frames[0].legs[1].h_covariance.has_value());
  C(0, 1) += 1e-7;
  with.frames[0].legs[0].h_covariance = C;
  SaveObservations(with, path);
  try {
    LoadObservations(path);
    ADD_FAILURE() << "an asymmetric h_camera_covariance was accepted";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("frames[0].legs[0].h_camera_covariance"), std::string::npos) << e.what();
    EXPECT_NE(std::string(e.what()).find("symmetric"), std::string::npos) << e.what();
  }
}

}  // namespace
}  // namespace sgcal
