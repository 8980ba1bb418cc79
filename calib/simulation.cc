#include "calib/simulation.h"

#include <algorithm>
#include <cmath>
#include <numbers>
#include <chrono>

#include <Eigen/Cholesky>
#include <fmt/format.h>

#include "calib/bundle_adjustment.h"
#include "calib/evaluation.h"
#include "scenes/leg_projection.h"
#include "scenes/errors.h"
#include "scenes/joint_clearance.h"
#include "scenes/parallel.h"
#include "scenes/pose_plan.h"
#include "scenes/random.h"

namespace sgcal {
namespace {

constexpr std::uint64_t kPerturbStream = 0x5150'0001;
constexpr std::uint64_t kPoseStream = 0x5150'0002;
constexpr std::uint64_t kAxisNoiseStream = 0x5150'0003;
constexpr std::uint64_t kEncoderStream = 0x5150'0004;
constexpr std::uint64_t kAccuracyStream = 0x5150'0005;
constexpr std::uint64_t kClearanceStream = 0x5150'0006;

std::uint64_t TrialSeed(std::uint64_t seed, std::uint64_t stream, int trial) {
  return CounterHash(seed, stream, static_cast<std::uint64_t>(trial));
}

Vec3 DirectionFromAngles(double psi, double theta) {
  return Vec3(std::cos(theta) * std::cos(psi), std::cos(theta) * std::sin(psi), std::sin(theta));
}

}  // namespace

const char* ToString(AngleReading r) { return r == AngleReading::kRadians ? "rad" : "deg"; }

std::optional<AngleReading> ParseAngleReading(const std::string& name) {
  for (AngleReading r : {AngleReading::kDegrees, AngleReading::kRadians})
    if (name == ToString(r)) return r;
  return std::nullopt;
}

std::string SimulationOptions::Validate() const {
  if (trials < 1 || trials > 100000) return fmt::format("trials: expected 1..100000, got {}", trials);
  if (shots < 1 || shots > 1000) return fmt::format("shots: expected 1..1000, got {}", shots);
  if (!(encoder_noise_m >= 0.0)) return fmt::format("encoder noise: expected >= 0 m, got {}", encoder_noise_m);
  if (!(joint_clearance_m >= 0.0 && joint_clearance_m < 0.01))
    return fmt::format("joint clearance: expected in [0, 0.01) m, got {}", joint_clearance_m);
  if (accuracy_poses < 1) return fmt::format("accuracy poses: expected >= 1, got {}", accuracy_poses);
  if (threads < 1 || threads > 256) return fmt::format("threads: expected 1..256, got {}", threads);
  const double vals[] = {noise.psi, noise.theta, noise.x_mls_m, noise.z_mls_m, noise.x_msvd_m, noise.y_msvd_m, noise.z_msvd_m};
  for (double v : vals)
    if (!(v >= 0.0 && std::isfinite(v))) return fmt::format("noise: expected finite standard deviations >= 0, got {}", v);
  if (std::string e = a_priori.Validate(); !e.empty()) return e;
  return calibration.Validate();
}

const std::array<double, kNumParameters>& PaperTable2Gains() {
  static const std::array<double, kNumParameters> g = {
      0.888, 0.952, 0.419, 0.889, 0.922, 0.917, 0.652, 0.927, 0.936, 0.939, 0.838, 0.339,   // A
      0.897, 0.894, 0.632, 0.935, 0.935, 0.914, 0.638, 0.950, 0.939, 0.932, 0.944, -3.00,   // B
      0.910, 0.971, 0.933, 0.563, 0.952, 0.836};                                          // q0
  return g;
}

namespace {

// One leg observation as Table 1's noise makes it: the true axis (A on it,
// direction u, camera frame) with noise on psi, theta (u), x, z (M_LS) and
// x, y, z (M_SVD), covariances to match, and outlines consistent with the
// noisy axis (for complete files).
// With `noisy` false, the true axis with the same covariances (for the Cramer-Rao bound).
// The plane through the camera centre with h.A = a and h.B = c, on the side of `like`; nothing when none exists.
std::optional<Vec3> PlaneThrough(const Vec3& A, const Vec3& B, double a, double c, const Vec3& like) {
  Eigen::Matrix2d G;
  G << A.dot(A), A.dot(B), A.dot(B), B.dot(B);
  const Eigen::Vector2d ab = G.ldlt().solve(Eigen::Vector2d(a, c));
  const Vec3 p = ab(0) * A + ab(1) * B;
  const Vec3 n = A.cross(B).normalized();
  const double g2 = 1.0 - p.squaredNorm();
  if (!(g2 >= 0.0)) return std::nullopt;
  const Vec3 h1 = p + std::sqrt(g2) * n, h2 = p - std::sqrt(g2) * n;
  return (h1 - like).norm() < (h2 - like).norm() ? h1 : h2;
}

LegAxisObservation NoisyAxis(int leg, const Vec3& A, const Vec3& u, double leg_length_m, const Camera& cam,
                             double radius_m, double s_psi, double s_theta, const SimulationOptions& o, Rng& axis_rng,
                             bool noisy) {
  const auto normal = [&] { return noisy ? axis_rng.Normal() : 0.0; };
  LegAxisObservation ob;
  ob.leg = leg;
  const double psi = std::atan2(u.y(), u.x()), theta = std::asin(std::clamp(u.z(), -1.0, 1.0));
  const double dpsi = s_psi * normal(), dtheta = s_theta * normal();
  ob.u_camera = DirectionFromAngles(psi + dpsi, theta + dtheta);
  const Vec3 a = std::cos(theta) * Vec3(-std::sin(psi), std::cos(psi), 0.0);
  const Vec3 b(-std::sin(theta) * std::cos(psi), -std::sin(theta) * std::sin(psi), std::cos(theta));
  ob.u_covariance = s_psi * s_psi * a * a.transpose() + s_theta * s_theta * b * b.transpose();
  const Vec3 M_svd = A - A.dot(u) * u;
  ob.M_svd = M_svd + Vec3(o.noise.x_msvd_m * normal(), o.noise.y_msvd_m * normal(),
                          o.noise.z_msvd_m * normal());
  ob.M_svd_covariance = Vec3(o.noise.x_msvd_m, o.noise.y_msvd_m, o.noise.z_msvd_m).cwiseAbs2().asDiagonal();
  const double nx = normal(), nz = normal();
  if (std::abs(u.y()) > 1e-9) {
    const Vec3 M_ls = A - (A.y() / u.y()) * u;
    ob.M_ls = Vec3(M_ls.x() + o.noise.x_mls_m * nx, 0.0, M_ls.z() + o.noise.z_mls_m * nz);
    ob.M_ls_covariance = Vec3(o.noise.x_mls_m, 0.0, o.noise.z_mls_m).cwiseAbs2().asDiagonal();
  }
  // Outlines consistent with the noisy axis (u, chosen M), for complete files. The planes depend on the
  // line alone; the section projected is the one nearest the leg's middle, in front of the camera, since
  // M itself need not be (M_ls, where the axis crosses the camera's y = 0 plane, is behind a camera that
  // looks down on the legs).
  const Vec3& M_chosen = ob.M(o.calibration.axis_point);
  const double t_middle = (A + 0.5 * leg_length_m * u - M_chosen).dot(ob.u_camera);
  if (const auto img = ProjectLeg(cam.intrinsics, M_chosen, ob.u_camera, radius_m, t_middle - 0.01, t_middle + 0.01)) {
    ob.h_camera = {img->h_camera[0], img->h_camera[1]};
    ob.lines_px = {img->lines_px[0], img->lines_px[1]};
    if (o.outline_bias_rad != 0.0) {
      // The joints on the observed axis; each outline plane moved b |X| towards the axis at both.
      const Vec3& M = ob.M(o.calibration.axis_point);
      const Vec3 Ao = M + (A - M).dot(ob.u_camera) * ob.u_camera, Bo = Ao + leg_length_m * ob.u_camera;
      for (int i = 0; i < 2; ++i) {
        const double eps = i == 0 ? 1.0 : -1.0, bias = o.outline_bias_rad;
        if (const auto h = PlaneThrough(Ao, Bo, eps * (radius_m - bias * Ao.norm()), eps * (radius_m - bias * Bo.norm()),
                                        ob.h_camera[static_cast<size_t>(i)]))
          ob.h_camera[static_cast<size_t>(i)] = *h;
      }
      ob.lines_px.clear();  // the lines would have to be re-projected; calibration uses h
    }
  }
  return ob;
}

// Every placement, pose and shot of the trial: encoder readings with uniform
// noise, each observed leg through NoisyAxis.
ObservationSet InjectObservations(const Scene& scene, const std::vector<Iso3>& poses, const SimulationOptions& o,
                                  Rng& axis_rng, Rng& enc_rng, bool noisy = true,
                                  const std::vector<JointOffsets>* clearance = nullptr) {
  const Platform& truth = scene.platform;
  const double angle_unit = o.reading == AngleReading::kDegrees ? std::numbers::pi / 180.0 : 1.0;
  const double s_psi = o.noise.psi * angle_unit, s_theta = o.noise.theta * angle_unit;
  ObservationSet set;
  set.detector = fmt::format("simulated (paper protocol, Table 1 read in {})", ToString(o.reading));
  // With clearance, each pose's joint centres are displaced (scenes/joint_clearance.h), the same for every
  // placement.
  std::vector<Platform> displaced;
  if (clearance)
    for (size_t k = 0; k < poses.size(); ++k) displaced.push_back(DisplacedPlatform(truth, poses[k], (*clearance)[k]));
  for (size_t c = 0; c < scene.cameras.size(); ++c) {
    const Camera& cam = scene.cameras[c];
    const Iso3 T_camera_base = cam.T_camera_base();
    for (size_t k = 0; k < poses.size(); ++k) {
      const Platform& as_posed = clearance ? displaced[k] : truth;
      const LegState legs = InverseKinematics(as_posed, poses[k]);
      PerLeg<Vec3> A_base;
      for (int j = 0; j < 6; ++j) A_base[static_cast<size_t>(j)] = as_posed.A_in_base(j);
      for (int shot = 0; shot < o.shots; ++shot) {
        FrameObservation f;
        f.id = fmt::format("{}_p{:03d}_s{}", cam.name, k, shot);
        f.camera = cam.name;
        f.camera_placement = static_cast<int>(c);
        f.pose_index = static_cast<int>(k);
        f.shot_index = shot;
        for (size_t j = 0; j < 6; ++j)
          f.encoder_readings_m[j] =
              legs.encoder_m[j] + (noisy ? enc_rng.Uniform(-o.encoder_noise_m, o.encoder_noise_m) : 0.0);
        for (int leg : cam.observed_legs) {
          const size_t j = static_cast<size_t>(leg - 1);
          LegAxisObservation ob = NoisyAxis(leg, T_camera_base * A_base[j], T_camera_base.linear() * legs.u_in_base[j],
                                            legs.length_m[j], cam, truth.leg().radius_m, s_psi, s_theta, o, axis_rng,
                                            noisy);
          // A leg the camera cannot image (its middle behind the camera, or the camera inside it) is not
          // observed; its noise is drawn all the same, so the other legs' draws do not depend on it.
          if (!ob.h_camera.empty()) f.legs.push_back(std::move(ob));
        }
        set.frames.push_back(std::move(f));
      }
    }
  }
  return set;
}

}  // namespace

ObservationSet ExactObservations(const Scene& scene, const std::vector<Iso3>& poses, const SimulationOptions& o) {
  Rng no_rng(0, 0);
  return InjectObservations(scene, poses, o, no_rng, no_rng, false);
}

TrialResult RunTrial(const Scene& scene, std::uint64_t seed, int trial, const SimulationOptions& o) {
  TrialResult r;
  r.trial = trial;
  const Platform& truth = scene.platform;
  r.ground_truth = ParametersFromPlatform(truth);
  try {
    r.a_priori = PerturbPlatform(truth, TrialSeed(seed, kPerturbStream, trial), o.a_priori);
    r.initial = ParametersFromPlatform(*r.a_priori);
    const std::vector<Iso3> poses = ResolvePosePlan(truth, scene.pose_plan, TrialSeed(seed, kPoseStream, trial));
    Rng axis_rng(TrialSeed(seed, kAxisNoiseStream, trial), 0);
    Rng enc_rng(TrialSeed(seed, kEncoderStream, trial), 0);
    std::vector<JointOffsets> clearance;
    if (o.joint_clearance_m > 0.0) {
      Rng clearance_rng(TrialSeed(seed, kClearanceStream, trial), 0);
      for (size_t k = 0; k < poses.size(); ++k) clearance.push_back(DrawJointOffsets(clearance_rng, o.joint_clearance_m));
    }
    r.observations = InjectObservations(scene, poses, o, axis_rng, enc_rng, true, clearance.empty() ? nullptr : &clearance);
    const auto grouped = GroupByPose(r.observations, o.calibration.axis_point, "simulated observations");
    // One reading's sigma of the uniform encoder noise (floored for the bound: noise-free readings still need
    // a finite weight); noise-free readings keep ml's own sigma, whose weights keep the solve well conditioned.
    const double encoder_sigma_m = std::max(o.encoder_noise_m / std::sqrt(3.0), 1e-8);
    CalibrationOptions calibration = o.calibration;
    if (o.ml_encoder_sigma_from_noise && o.encoder_noise_m > 0.0) calibration.ml.encoder_sigma_m = encoder_sigma_m;
    r.calibration = Calibrate(grouped, *r.a_priori, calibration);
    r.identified = r.calibration.identified;
    const auto readings = RandomAccuracyReadings(truth, TrialSeed(seed, kAccuracyStream, trial), o.accuracy_poses);
    const AccuracySummary before = EvaluateAccuracy(r.ground_truth, r.initial, truth, readings);
    const AccuracySummary after = EvaluateAccuracy(r.ground_truth, r.identified, truth, readings);
    r.accuracy_ok = after.poses > 0 && before.poses > 0;
    r.position_error_before_m = before.mean_position_error_m;
    r.position_error_after_m = after.mean_position_error_m;
    r.orientation_error_before_rad = before.mean_orientation_error_rad;
    r.orientation_error_after_rad = after.mean_orientation_error_rad;
    if (o.cramer_rao) {
      const ObservationSet exact = ExactObservations(scene, poses, o);
      try {
        const BundleAdjustmentSummary b =
            CramerRaoBound(GroupByPose(exact, o.calibration.axis_point, "noise-free observations"), truth, encoder_sigma_m);
        if (b.solve.rank == kNumParameters && b.std_m[0] > 0.0) r.crlb_std_m = b.std_m;
      } catch (const std::exception&) {
        // the bound needs outline normals and three legs per placement: left out
      }
    }
    r.ok = true;
  } catch (const std::exception& e) {
    r.ok = false;
    r.error = e.what();
  }
  return r;
}

ReadingSummary RunSimulation(const Scene& scene, std::uint64_t seed, const SimulationOptions& o,
                             const std::function<void(const TrialResult&)>& on_trial,
                             const std::function<void(int, int)>& progress) {
  if (const std::string e = o.Validate(); !e.empty()) throw InputError("simulation options: " + e);
  const auto t0 = std::chrono::steady_clock::now();
  std::vector<TrialResult> results(static_cast<size_t>(o.trials));
  ReadingSummary s;
  s.reading = o.reading;
  s.joint_clearance_m = o.joint_clearance_m;
  std::array<std::vector<double>, kNumParameters> gains;
  std::array<double, kNumParameters> abs_err{}, sum_err{}, sum_sq{}, sum_pred_var{}, sum_crlb_var{};
  int with_predicted = 0, with_crlb = 0;
  // Trials run in parallel; they are consumed in trial order (progress and callbacks on this thread).
  ParallelForOrdered(
      results.size(), o.threads, [&](size_t t) { results[t] = RunTrial(scene, seed, static_cast<int>(t), o); },
      [&](size_t t) {
        TrialResult tr = std::move(results[t]);
        results[t] = TrialResult{};
        if (tr.ok) {
          ++s.trials_ok;
          TrialRecord rec;
          rec.trial = tr.trial;
          rec.ok = true;
          const bool predicted = tr.calibration.ml && tr.calibration.ml->std_m[0] > 0.0;
          with_predicted += predicted;
          with_crlb += tr.crlb_std_m.has_value();
          for (int i = 0; i < kNumParameters; ++i) {
            const size_t k = static_cast<size_t>(i);
            gains[k].push_back(CalibrationGain(tr.identified[i], tr.initial[i], tr.ground_truth[i]));
            const double e = tr.identified[i] - tr.ground_truth[i];
            rec.error_m[k] = e;
            abs_err[k] += std::abs(e);
            sum_err[k] += e;
            sum_sq[k] += e * e;
            if (predicted) sum_pred_var[k] += tr.calibration.ml->std_m[k] * tr.calibration.ml->std_m[k];
            if (tr.crlb_std_m) sum_crlb_var[k] += (*tr.crlb_std_m)[k] * (*tr.crlb_std_m)[k];
          }
          if (predicted) rec.predicted_std_m = tr.calibration.ml->std_m;
          rec.crlb_std_m = tr.crlb_std_m;
          rec.accuracy_ok = tr.accuracy_ok;
          for (const JointClearanceTest& c : tr.calibration.clearance) {
            ++rec.clearance_tested;
            rec.clearance_flagged += c.clearance;
          }
          s.clearance_tested += rec.clearance_tested;
          s.clearance_flagged += rec.clearance_flagged;
          rec.position_error_after_m = tr.position_error_after_m;
          rec.orientation_error_after_rad = tr.orientation_error_after_rad;
          s.trials.push_back(rec);
          if (tr.accuracy_ok) {
            s.position_error_before_m += tr.position_error_before_m;
            s.position_error_after_m += tr.position_error_after_m;
            s.orientation_error_before_rad += tr.orientation_error_before_rad;
            s.orientation_error_after_rad += tr.orientation_error_after_rad;
          } else {
            ++s.accuracy_failed;
          }
        } else {
          ++s.trials_failed;
          TrialRecord rec;
          rec.trial = tr.trial;
          rec.error = tr.error;
          s.trials.push_back(rec);
          if (s.failures.size() < 5) s.failures.push_back(fmt::format("trial {}: {}", tr.trial, tr.error));
        }
        if (on_trial) on_trial(tr);
        if (progress) progress(static_cast<int>(t) + 1, o.trials);
      });
  if (s.trials_ok > 0) {
    const double n = s.trials_ok;
    for (size_t i = 0; i < static_cast<size_t>(kNumParameters); ++i) {
      std::vector<double>& g = gains[i];
      double sum = 0.0;
      for (double v : g) sum += v;
      s.parameters[i].mean_gain = sum / n;
      std::sort(g.begin(), g.end());
      s.parameters[i].median_gain = g.size() % 2 ? g[g.size() / 2] : 0.5 * (g[g.size() / 2 - 1] + g[g.size() / 2]);
      s.parameters[i].mean_abs_error_m = abs_err[i] / n;
      ParameterStats& p = s.parameters[i];
      p.bias_m = sum_err[i] / n;
      const double mse = sum_sq[i] / n;
      p.rms_error_m = std::sqrt(mse);
      p.observed_std_m = s.trials_ok > 1 ? std::sqrt(std::max(0.0, (sum_sq[i] - n * p.bias_m * p.bias_m) / (n - 1))) : 0.0;
      if (with_predicted == s.trials_ok) p.predicted_std_m = std::sqrt(sum_pred_var[i] / n);
      if (with_crlb == s.trials_ok) {
        p.crlb_std_m = std::sqrt(sum_crlb_var[i] / n);
        p.efficiency = mse > 0.0 ? sum_crlb_var[i] / n / mse : 0.0;
      }
    }
    s.has_predicted_std = with_predicted == s.trials_ok;
    s.has_crlb = with_crlb == s.trials_ok;
    const double na = std::max(1, s.trials_ok - s.accuracy_failed);
    s.position_error_before_m /= na;
    s.position_error_after_m /= na;
    s.orientation_error_before_rad /= na;
    s.orientation_error_after_rad /= na;
  }
  s.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  return s;
}

}  // namespace sgcal
