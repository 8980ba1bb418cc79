// Method ml's weighting and bound: the propagated covariance of the outline
// planes against Monte Carlo, the whitened residual's derivatives, and on the
// paper protocol, efficiency against the Cramer-Rao bound and predicted
// against observed scatter.
#include "calib/bundle_adjustment.h"

#include <cmath>
#include <cstdio>

#include <gtest/gtest.h>

#include "calib/outline_plane_covariance.h"
#include "calib/parameter_uncertainty.h"
#include "calib/simulation.h"
#include "scenes/default_scene.h"
#include "scenes/errors.h"
#include "scenes/perturbation.h"
#include "scenes/pose_plan.h"
#include "scenes/random.h"

namespace sgcal {
namespace {

Vec3 RandomUnit(Rng& rng) { return Vec3(rng.Normal(), rng.Normal(), rng.Normal()).normalized(); }

// A leg axis in front of a camera: point M about 1 m away, direction mostly across the view.
struct Axis {
  Vec3 u, M;
  double R;
  std::array<Vec3, 2> h;
};

Axis RandomAxis(Rng& rng) {
  Axis a;
  a.M = Vec3(rng.Uniform(-0.3, 0.3), rng.Uniform(-0.3, 0.3), rng.Uniform(0.6, 1.4));
  a.u = (Vec3(rng.Uniform(-1, 1), rng.Uniform(-1, 1), rng.Uniform(-0.3, 0.3))).normalized();
  a.R = rng.Uniform(0.005, 0.03);
  // Reference sides: both on the +w side (the two distinct tangent planes; opposite sides would be one
  // plane with its normal reversed).
  const Vec3 m = a.M - a.M.dot(a.u) * a.u;
  const Vec3 w = a.u.cross(m).normalized();
  a.h = *TangentPlaneNormals(a.u, a.M, a.R, {w, w});
  return a;
}

TEST(OutlinePlaneCovarianceTest, TangentPlanesSatisfyEquationFive) {
  Rng rng(11, 0);
  for (int t = 0; t < 50; ++t) {
    const Axis a = RandomAxis(rng);
    for (int i = 0; i < 2; ++i) {
      const Vec3& h = a.h[static_cast<size_t>(i)];
      EXPECT_NEAR(h.norm(), 1.0, 1e-12);
      EXPECT_NEAR(h.dot(a.u), 0.0, 1e-12);
      // Every axis point X = M + s u: h.X = eps R.
      for (double s : {-0.5, 0.0, 0.7}) EXPECT_NEAR(h.dot(a.M + s * a.u), (i == 0 ? 1 : -1) * a.R, 1e-12);
    }
    EXPECT_LT(std::abs(a.h[0].dot(a.h[1])), 1.0 - 1e-6);  // two planes, not one
    EXPECT_FALSE(TangentPlaneNormals(a.u, Vec3(0, 0, 0.5 * a.R), a.R, a.h).has_value());  // centre inside
  }
}

// First-order covariance against the sample covariance of the normals of
// 20000 noisy axes (noise 1e-4 of the geometry: the linearisation error is
// far below the sampling error, ~1.4 % of a variance at this size).
TEST(OutlinePlaneCovarianceTest, MatchesMonteCarlo) {
  Rng rng(12, 0);
  for (int t = 0; t < 4; ++t) {
    const Axis a = RandomAxis(rng);
    const Vec3 su(2e-4, 1e-4, 3e-4), sM(1e-4, 2e-4, 1.5e-4);
    const Eigen::Matrix3d Cu = su.cwiseAbs2().asDiagonal(), CM = sM.cwiseAbs2().asDiagonal();
    const auto C = OutlinePlaneCovariance(a.u, a.M, a.h, Cu, CM);
    ASSERT_TRUE(C.has_value());
    Matrix6d S = Matrix6d::Zero();
    Eigen::Matrix<double, 6, 1> mean = Eigen::Matrix<double, 6, 1>::Zero();
    const int n = 20000;
    std::vector<Eigen::Matrix<double, 6, 1>> xs;
    for (int k = 0; k < n; ++k) {
      const Vec3 du(su[0] * rng.Normal(), su[1] * rng.Normal(), su[2] * rng.Normal());
      const Vec3 dM(sM[0] * rng.Normal(), sM[1] * rng.Normal(), sM[2] * rng.Normal());
      const auto h = TangentPlaneNormals(a.u + du, a.M + dM, a.R, a.h);
      ASSERT_TRUE(h.has_value());
      Eigen::Matrix<double, 6, 1> x;
      x << (*h)[0], (*h)[1];
      xs.push_back(x);
      mean += x / n;
    }
    for (const auto& x : xs) S += (x - mean) * (x - mean).transpose() / (n - 1);
    // Compare in the covariance's own metric: the whitened sample covariance is I on its range.
    Eigen::SelfAdjointEigenSolver<Matrix6d> eig(*C);
    for (int k = 0; k < 6; ++k) {
      const double lambda = eig.eigenvalues()(k);
      if (lambda < 1e-6 * eig.eigenvalues()(5)) continue;  // the 2 dof the constraints remove
      const Eigen::Matrix<double, 6, 1> v = eig.eigenvectors().col(k);
      EXPECT_NEAR(v.dot(S * v) / lambda, 1.0, 0.06) << "trial " << t << " direction " << k;
    }
  }
}

TEST(LegPlanesResidualTest, MatchesNumericDerivativesAndPlaneResiduals) {
  Rng rng(13, 0);
  for (int t = 0; t < 5; ++t) {
    std::vector<std::vector<double>> params = {std::vector<double>(12), std::vector<double>(12),
                                               {0.1, -0.2, 0.3, 0.05, -0.1, 0.7}, {0.02, 0.01, -0.03, 0.0, 0.01, 0.3}, {1e-4, 2e-5}};
    for (double& v : params[0]) v = 0.2 * rng.Uniform(-1, 1);
    for (double& v : params[1]) v = 0.12 * rng.Uniform(-1, 1);
    const std::array<Vec3, 2> h = {RandomUnit(rng), RandomUnit(rng)};
    Eigen::Matrix4d W = Eigen::Matrix4d::Zero();
    for (int i = 0; i < 4; ++i)
      for (int k = 0; k <= i; ++k) W(i, k) = (i == k ? 1e4 : 0.0) + 1e3 * rng.Uniform(-1, 1);
    const int joint = 1 + t;
    std::unique_ptr<ceres::CostFunction> cost(LegPlanesResidual::Create(joint, h, 0.01, W));
    std::vector<double*> ptrs;
    for (auto& p : params) ptrs.push_back(p.data());
    double r[4];
    std::vector<std::vector<double>> jac(params.size());
    std::vector<double*> jptrs;
    for (size_t b = 0; b < params.size(); ++b) jac[b].resize(4 * params[b].size()), jptrs.push_back(jac[b].data());
    ASSERT_TRUE(cost->Evaluate(ptrs.data(), r, jptrs.data()));
    // The raw residuals are the scalar functors' (W = I there).
    std::unique_ptr<ceres::CostFunction> c1(LegPlanesResidual::Create(joint, h, 0.01, Eigen::Matrix4d::Identity()));
    double raw[4];
    ASSERT_TRUE(c1->Evaluate(ptrs.data(), raw, nullptr));
    double base_1 = 0, eff_2 = 0;
    PlaneOnBaseJointResidual(joint, h[0], 0.01, 1.0)(params[0].data(), params[2].data(), params[4].data(), &base_1);
    PlaneOnEffectorJointResidual(joint, h[1], -0.01, 1.0)(params[1].data(), params[2].data(), params[3].data(),
                                                          params[4].data(), &eff_2);
    EXPECT_NEAR(raw[0], base_1, 1e-15);
    EXPECT_NEAR(raw[3], eff_2, 1e-15);
    for (int i = 0; i < 4; ++i) {
      double w = 0;
      for (int k = 0; k < 4; ++k) w += W(i, k) * raw[k];
      EXPECT_NEAR(r[i], w, 1e-9 * std::max(1.0, std::abs(w)));
    }
    for (size_t b = 0; b < params.size(); ++b)
      for (size_t k = 0; k < params[b].size(); ++k) {
        const double x = params[b][k], step = 1e-6 * std::max(1.0, std::abs(x));
        double rp[4], rm[4];
        params[b][k] = x + step;
        cost->Evaluate(ptrs.data(), rp, nullptr);
        params[b][k] = x - step;
        cost->Evaluate(ptrs.data(), rm, nullptr);
        params[b][k] = x;
        for (int i = 0; i < 4; ++i) {
          const double numeric = (rp[i] - rm[i]) / (2 * step);
          EXPECT_NEAR(jac[b][static_cast<size_t>(i) * params[b].size() + k], numeric,
                      1e-5 * std::max(1.0, std::abs(numeric)))
              << "block " << b << " parameter " << k << " residual " << i;
        }
      }
  }
}

SimulationOptions Protocol(int trials) {
  SimulationOptions o;
  o.trials = trials;
  o.cramer_rao = true;
  o.calibration.method = CalibrationMethod::kMaximumLikelihood;
  return o;
}

// The bound is (J^T J)^-1 of a problem linear in the noise at the truth:
// doubling every standard deviation of the noise doubles it exactly.
TEST(CramerRaoBoundTest, ScalesWithTheNoise) {
  const Scene scene = DefaultScene();
  SimulationOptions o = Protocol(1);
  const TrialResult a = RunTrial(scene, 5, 0, o);
  AxisNoise& n = o.noise;
  for (double* v : {&n.psi, &n.theta, &n.x_mls_m, &n.z_mls_m, &n.x_msvd_m, &n.y_msvd_m, &n.z_msvd_m}) *v *= 2.0;
  o.encoder_noise_m *= 2.0;
  const TrialResult b = RunTrial(scene, 5, 0, o);
  ASSERT_TRUE(a.ok && b.ok && a.crlb_std_m && b.crlb_std_m) << a.error << b.error;
  for (int i = 0; i < kNumParameters; ++i) {
    const size_t k = static_cast<size_t>(i);
    EXPECT_GT((*a.crlb_std_m)[k], 1e-7);
    EXPECT_NEAR((*b.crlb_std_m)[k] / (*a.crlb_std_m)[k], 2.0, 1e-4) << ParameterNames()[k];
  }
}

double GeometricMean(const std::array<double, kNumParameters>& v) {
  double s = 0;
  for (double x : v) s += std::log(x);
  return std::exp(s / kNumParameters);
}

// On the paper protocol (Table 1 in degrees), ml weighted by the injected
// noise reaches the bound: efficiency CRLB / MSE near 1 for the 30 parameters,
// and its predicted standard deviations match the observed scatter. With 60
// trials a variance is known to sqrt(2/60) = 18 %, so each parameter is held
// to [0.45, 2] and the geometric means over the 30 to 20 %. The isotropic
// weighting (one sigma for all plane residuals) is far from the bound, which
// shows the test can fail.
TEST(CramerRaoBoundTest, MlIsEfficientOnThePaperProtocol) {
  const Scene scene = DefaultScene();
  SimulationOptions o = Protocol(60);
  const ReadingSummary s = RunSimulation(scene, 21, o);
  ASSERT_EQ(s.trials_ok, 60);
  ASSERT_TRUE(s.has_crlb && s.has_predicted_std);
  std::array<double, kNumParameters> eff{}, ratio{};
  for (int i = 0; i < kNumParameters; ++i) {
    const size_t k = static_cast<size_t>(i);
    const ParameterStats& p = s.parameters[k];
    eff[k] = p.efficiency;
    ratio[k] = p.predicted_std_m / p.rms_error_m;
    EXPECT_GT(eff[k], 0.45) << ParameterNames()[k];
    EXPECT_LT(eff[k], 2.0) << ParameterNames()[k];
    EXPECT_GT(ratio[k], 0.67) << ParameterNames()[k];
    EXPECT_LT(ratio[k], 1.5) << ParameterNames()[k];
  }
  EXPECT_NEAR(GeometricMean(eff), 1.0, 0.2);
  EXPECT_NEAR(GeometricMean(ratio), 1.0, 0.2);

  o.calibration.ml.weighting = PlaneWeighting::kIsotropic;
  const ReadingSummary iso = RunSimulation(scene, 21, o);
  std::array<double, kNumParameters> eff_iso{};
  for (int i = 0; i < kNumParameters; ++i) eff_iso[static_cast<size_t>(i)] = iso.parameters[static_cast<size_t>(i)].efficiency;
  EXPECT_LT(GeometricMean(eff_iso), 0.5);
}

}  // namespace
}  // namespace sgcal

namespace sgcal {
namespace {

// The uncertainty of an ml solve: covariance symmetric positive definite, its
// diagonal the predicted standard deviations, correlations within [-1, 1] with
// a unit diagonal, and the least observable direction's standard deviation the
// largest eigenvalue's root, which is at least every single parameter's
// (Rayleigh quotient on the unit vectors).
TEST(ParameterUncertaintyTest, MlCovarianceIsConsistent) {
  SimulationOptions o;
  o.trials = 1;
  o.calibration.method = CalibrationMethod::kMaximumLikelihood;
  const TrialResult r = RunTrial(DefaultScene(), 8, 0, o);
  ASSERT_TRUE(r.ok) << r.error;
  ASSERT_TRUE(r.calibration.ml && r.calibration.ml->uncertainty);
  const ParameterUncertainty& u = *r.calibration.ml->uncertainty;
  EXPECT_EQ(u.rank, kNumParameters);
  EXPECT_LT((u.covariance_m2 - u.covariance_m2.transpose()).norm(), 1e-12 * u.covariance_m2.norm());
  Eigen::SelfAdjointEigenSolver<Eigen::MatrixXd> eig(u.covariance_m2);
  EXPECT_GT(eig.eigenvalues()(0), 0.0);
  const auto s = u.std_m();
  double worst = 0.0;
  for (int i = 0; i < kNumParameters; ++i) {
    EXPECT_NEAR(s[static_cast<size_t>(i)], r.calibration.ml->std_m[static_cast<size_t>(i)], 1e-15);
    worst = std::max(worst, s[static_cast<size_t>(i)]);
  }
  ASSERT_EQ(u.least_observable.size(), 3u);
  EXPECT_NEAR(u.least_observable[0].std_m, std::sqrt(eig.eigenvalues()(kNumParameters - 1)), 1e-15);
  EXPECT_GE(u.least_observable[0].std_m, worst);
  EXPECT_GE(u.least_observable[0].std_m, u.least_observable[1].std_m);
  double norm2 = 0.0;
  for (const auto& [name, w] : u.least_observable[0].components) norm2 += w * w;
  EXPECT_LE(norm2, 1.0 + 1e-12);
  EXPECT_GT(u.least_observable[0].components[0].second, 0.0);
  const nlohmann::json j = u.Json();
  for (int i = 0; i < kNumParameters; ++i) {
    EXPECT_NEAR(j["correlation"][static_cast<size_t>(i)][static_cast<size_t>(i)].get<double>(), 1.0, 1e-12);
    for (int k = 0; k < kNumParameters; ++k)
      EXPECT_LE(std::abs(j["correlation"][static_cast<size_t>(i)][static_cast<size_t>(k)].get<double>()), 1.0 + 1e-12);
  }
  for (const CorrelatedPair& p : u.strongest_correlations) EXPECT_GE(std::abs(p.correlation), 0.5);
}

// A covariance with one known strong pair and one dominant direction is named as such.
TEST(ParameterUncertaintyTest, NamesTheWorstDirectionAndPair) {
  Eigen::MatrixXd C = 1e-10 * Eigen::MatrixXd::Identity(kNumParameters, kNumParameters);
  Eigen::VectorXd v = Eigen::VectorXd::Zero(kNumParameters);
  v(24) = 0.8, v(2) = -0.6;  // q0_1 and z_A2
  C += 1e-8 * v * v.transpose();
  const ParameterUncertainty u = UncertaintyFromCovariance(C, kNumParameters, 10.0);
  ASSERT_FALSE(u.strongest_correlations.empty());
  EXPECT_EQ(u.strongest_correlations[0].a, ParameterNames()[2]);
  EXPECT_EQ(u.strongest_correlations[0].b, ParameterNames()[24]);
  EXPECT_LT(u.strongest_correlations[0].correlation, -0.9);
  EXPECT_EQ(u.least_observable[0].components[0].first, ParameterNames()[24]);
  EXPECT_NEAR(u.least_observable[0].components[0].second, 0.8, 1e-9);
  EXPECT_NEAR(u.least_observable[0].components[1].second, -0.6, 1e-9);
  EXPECT_NEAR(u.least_observable[0].std_m, std::sqrt(1e-8 + 1e-10), 1e-12);
}

}  // namespace
}  // namespace sgcal

namespace sgcal {
namespace {

// An outline bias b (every outline plane b |X| closer to the axis, as a
// detector that draws legs thin) injected on noise-free observations: ml with
// b unknown gives b and the 30 parameters back exactly; with b ignored the
// parameters absorb it (0.18 mm). b is identifiable here: the encoders fix
// the scale that b |X| would otherwise trade against the radius R, and the
// problem keeps full rank with a condition near the one without b.
TEST(OutlineBiasTest, InjectedBiasIsRecovered) {
  const Scene scene = DefaultScene();
  SimulationOptions o;
  o.noise = AxisNoise{0, 0, 0, 0, 0, 0, 0};
  o.encoder_noise_m = 0.0;
  o.shots = 1;
  o.outline_bias_rad = 3e-5;
  o.calibration.method = CalibrationMethod::kMaximumLikelihood;
  o.calibration.ml.estimate_outline_bias = true;
  const TrialResult with = RunTrial(scene, 41, 0, o);
  ASSERT_TRUE(with.ok) << with.error;
  EXPECT_NEAR(with.calibration.ml->outline_bias_rad, 3e-5, 1e-11);
  double worst = 0.0;
  for (int i = 0; i < kNumParameters; ++i) worst = std::max(worst, std::abs(with.identified[i] - with.ground_truth[i]));
  EXPECT_LT(worst, 1e-8);

  o.calibration.ml.estimate_outline_bias = false;
  const TrialResult without = RunTrial(scene, 41, 0, o);
  ASSERT_TRUE(without.ok) << without.error;
  double worst_without = 0.0;
  for (int i = 0; i < kNumParameters; ++i)
    worst_without = std::max(worst_without, std::abs(without.identified[i] - without.ground_truth[i]));
  EXPECT_GT(worst_without, 1e-6);

  // Identifiable: the problem with b unknown keeps full rank, at a condition close to the one without it.
  EXPECT_EQ(with.calibration.ml->solve.rank, kNumParameters);
  std::printf("condition with b unknown %.3g, with b known %.3g; error when b is ignored %.3g m\n",
              with.calibration.ml->solve.condition, without.calibration.ml->solve.condition, worst_without);
  EXPECT_LT(with.calibration.ml->solve.condition, 10.0 * without.calibration.ml->solve.condition);
}

// A leg radius known only to 30 um (the a priori model's R 30 um short of the outlines' true distance from
// the axis), on noise-free observations: ml with dR unknown gives dR and the 30 parameters back exactly;
// with dR ignored the parameters absorb it. dR is identifiable alone and beside the outline bias b: they
// differ in how the offset grows with the joint's distance from the camera (b |X|, |X| 0.4-0.9 m here),
// and the problem keeps full rank with both, at a larger condition (printed).
TEST(RadiusCorrectionTest, RadiusErrorIsRecoveredAloneAndBesideTheOutlineBias) {
  const Scene scene = DefaultScene();
  SimulationOptions o;
  o.shots = 1;
  const std::vector<Iso3> poses = ResolvePosePlan(scene.platform, scene.pose_plan, 5);
  const auto measurements = GroupByPose(ExactObservations(scene, poses, o), AxisPoint::kLs, "exact");
  PlatformSpec spec = PerturbPlatform(scene.platform, 5).spec();
  const double dR = 30e-6;
  spec.leg.radius_m = scene.platform.leg().radius_m - dR;
  const Platform a_priori = Platform::Create(spec);
  const IdentificationParameters truth = ParametersFromPlatform(scene.platform);
  const auto worst_error = [&](const BundleAdjustmentSummary& s) {
    double worst = 0.0;
    for (int i = 0; i < kNumParameters; ++i) worst = std::max(worst, std::abs(s.identified[i] - truth[i]));
    return worst;
  };
  BundleAdjustmentOptions ml;
  ml.estimate_variance_factor = false;  // the standard deviations of the observations' own covariances:
  ml.fixed_variance_factor = 1.0;       // the bound of the paper protocol's noise (Table 1 in degrees)
  ml.estimate_radius = true;
  const BundleAdjustmentSummary radius = CalibrateBundleAdjustment(measurements, a_priori, ml);
  EXPECT_NEAR(radius.radius_correction_m, dR, 1e-11);
  EXPECT_EQ(radius.outline_bias_rad, 0.0);  // held
  EXPECT_LT(worst_error(radius), 1e-8);
  EXPECT_EQ(radius.solve.rank, kNumParameters);

  ml.estimate_outline_bias = true;
  const BundleAdjustmentSummary both = CalibrateBundleAdjustment(measurements, a_priori, ml);
  EXPECT_NEAR(both.radius_correction_m, dR, 1e-10);
  EXPECT_NEAR(both.outline_bias_rad, 0.0, 1e-10);
  EXPECT_LT(worst_error(both), 1e-8);
  EXPECT_EQ(both.solve.rank, kNumParameters);

  ml.estimate_outline_bias = ml.estimate_radius = false;
  const BundleAdjustmentSummary neither = CalibrateBundleAdjustment(measurements, a_priori, ml);
  EXPECT_EQ(neither.radius_correction_m, 0.0);
  EXPECT_GT(worst_error(neither), 1e-6);
  std::printf("condition: dR unknown %.3g, dR and b unknown %.3g, neither %.3g; error when dR is ignored %.3g m\n",
              radius.solve.condition, both.solve.condition, neither.solve.condition, worst_error(neither));
  // What the extra unknowns cost under this noise: the predicted standard deviations with them are at least
  // those without (the same information shared by more unknowns).
  double log_ratio_radius = 0.0, log_ratio_both = 0.0;
  for (int i = 0; i < kNumParameters; ++i) {
    const size_t I = static_cast<size_t>(i);
    EXPECT_GE(both.std_m[I], radius.std_m[I] * (1.0 - 1e-6)) << ParameterNames()[I];
    EXPECT_GE(radius.std_m[I], neither.std_m[I] * (1.0 - 1e-6)) << ParameterNames()[I];
    EXPECT_GT(neither.std_m[I], 0.0);
    log_ratio_radius += std::log(radius.std_m[I] / neither.std_m[I]) / kNumParameters;
    log_ratio_both += std::log(both.std_m[I] / neither.std_m[I]) / kNumParameters;
  }
  std::printf("predicted std, geometric mean over the 30, against dR and b known: x%.3f with dR unknown, x%.3f "
              "with dR and b; q0_1 %.1f / %.1f / %.1f um\n",
              std::exp(log_ratio_radius), std::exp(log_ratio_both), 1e6 * neither.std_m[24], 1e6 * radius.std_m[24],
              1e6 * both.std_m[24]);
}

}  // namespace
}  // namespace sgcal

namespace sgcal {
namespace {

// A camera placement that sees too few legs to be placed (fewer than 3 over
// enough poses: a bad viewpoint, legs lost to low contrast) is left out and
// named; the others calibrate. On the truth's outlines of the default scene
// with placement 2 cut down to two legs, ml from the a priori model (2 mm
// off) still gives the 30 parameters back exactly at full rank (every leg is
// seen by another placement). With every placement cut down, an error that
// says why.
TEST(BundleAdjustmentTest, APlacementThatCannotBePlacedIsLeftOutAndNamed) {
  const Scene scene = DefaultScene();
  SimulationOptions o;
  const std::vector<Iso3> poses = ResolvePosePlan(scene.platform, scene.pose_plan, 7);
  std::vector<PlacementMeasurements> grouped = GroupByPose(ExactObservations(scene, poses, o), AxisPoint::kLs, "test");
  ASSERT_EQ(grouped.size(), 3u);
  auto keep_two_legs = [](PlacementMeasurements& pm) {
    for (PoseMeasurement& p : pm.poses) {
      int kept = 0;
      for (auto& leg : p.legs)
        if (leg && ++kept > 2) leg.reset();
    }
  };
  std::vector<PlacementMeasurements> starved = grouped;
  keep_two_legs(starved[1]);
  const Platform a_priori = PerturbPlatform(scene.platform, 11);
  const BundleAdjustmentSummary s = CalibrateBundleAdjustment(starved, a_priori, BundleAdjustmentOptions{});
  ASSERT_EQ(s.placements_left_out.size(), 1u);
  EXPECT_EQ(s.placements_left_out[0].placement, starved[1].placement);
  EXPECT_EQ(s.placements_left_out[0].camera, starved[1].camera);
  EXPECT_EQ(s.placements_left_out[0].legs, 2);
  EXPECT_EQ(s.placements, 2);
  EXPECT_NE(s.BriefReport().find("left out"), std::string::npos) << s.BriefReport();
  EXPECT_EQ(s.solve.rank, kNumParameters);
  const IdentificationParameters truth = ParametersFromPlatform(scene.platform);
  double worst = 0.0;
  for (int i = 0; i < kNumParameters; ++i) worst = std::max(worst, std::abs(s.identified[i] - truth[i]));
  EXPECT_LT(worst, 1e-7);  // exact outlines: the truth back, to the solver's tolerance

  for (PlacementMeasurements& pm : starved) keep_two_legs(pm);
  try {
    CalibrateBundleAdjustment(starved, a_priori, BundleAdjustmentOptions{});
    ADD_FAILURE() << "expected an InputError";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("sees 2 legs over enough poses; at least 3 are needed"), std::string::npos)
        << e.what();
  }
  EXPECT_THROW(CalibrateBundleAdjustment({}, a_priori, BundleAdjustmentOptions{}), InputError);  // nothing at all
}

}  // namespace
}  // namespace sgcal
