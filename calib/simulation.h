// The paper's simulation study (section 4.3.2-4.3.3): noise injected directly
// on the measured leg axes instead of rendering images.
//
// One trial, for a scene whose platform is the ground truth ("model"):
//  - a priori parameters = model + uniform noise of half-width 2 mm on each
//    of the 30 parameters (PerturbPlatform);
//  - 15 poses with extreme leg lengths (the scene's pose plan, reseeded);
//  - for every placement, pose and shot (3) and every leg the placement
//    sees: the true axis (u, M_ls, M_svd) in the camera frame plus white
//    noise with Table 1's standard deviations (psi, theta on u, where
//    u = (cos th cos psi, cos th sin psi, sin th); x, z on M_ls; x, y, z on
//    M_svd) and encoder readings with uniform noise of half-width 3 um;
//  - the paper's identification (CalibratePaper), calibration gains (eq. 12)
//    and end-effector errors before and after (eq. 13-14) over ten random poses.
// Table 1 prints its angles in rad; `reading` says whether to take them as
// printed ("rad") or as degrees ("deg").
#pragma once

#include <cstdint>
#include <functional>
#include <optional>
#include <string>
#include <vector>

#include "calib/paper_calibration.h"
#include "scenes/perturbation.h"
#include "scenes/scene.h"

namespace sgcal {

// Table 1 of the paper: upper bounds of the measurement standard deviations.
struct AxisNoise {
  double psi = 0.05, theta = 0.06;               // as printed (unit per `reading`)
  double x_mls_m = 0.05e-3, z_mls_m = 0.1e-3;
  double x_msvd_m = 0.05e-3, y_msvd_m = 0.70e-3, z_msvd_m = 0.26e-3;
};

// The unit Table 1's angles are read in.
enum class AngleReading { kDegrees, kRadians };
const char* ToString(AngleReading r);                                // "deg", "rad"
std::optional<AngleReading> ParseAngleReading(const std::string& name);  // nothing for another word

struct SimulationOptions {
  AngleReading reading = AngleReading::kDegrees;
  AxisNoise noise;
  int trials = 100;
  int shots = 3;
  double encoder_noise_m = 3e-6;    // uniform half-width
  PerturbationOptions a_priori;     // 2 mm uniform
  int accuracy_poses = 10;          // random poses for eq. 13-14
  CalibrationOptions calibration;
  // Also compute each trial's Cramer-Rao bound: the ml problem's (J^T J)^-1 at the truth, on the trial's
  // noise-free outlines weighted by the injected noise (calib/bundle_adjustment.h's CramerRaoBound); one
  // more solve per trial.
  bool cramer_rao = false;
  // Weight method ml's leg lengths by the injected encoder noise (sigma = half-width / sqrt 3 per reading)
  // instead of calibration.ml.encoder_sigma_m.
  bool ml_encoder_sigma_from_noise = true;
  // A detector's outline bias to inject (rad, the model of BundleAdjustmentOptions::estimate_outline_bias):
  // each outline plane sits b |X| closer to the axis at the leg's joints X, h.X = eps (R - b |X|). 0: none.
  double outline_bias_rad = 0.0;
  // Joint clearance to inject: at each pose every joint centre (A_j and B_j) sits at its nominal place plus
  // an offset drawn uniformly in a ball of this radius (m), independently per pose and joint; the legs'
  // axes and lengths (so the encoder readings) follow the displaced centres. 0: none.
  double joint_clearance_m = 0.0;
  int threads = 2;
  std::string Validate() const;
};

struct TrialResult {
  int trial = 0;
  bool ok = false;
  bool accuracy_ok = false;                // FK converged for both models on some accuracy pose
  std::string error;                       // why it failed
  IdentificationParameters ground_truth, initial, identified;
  double position_error_before_m = 0.0, position_error_after_m = 0.0;
  double orientation_error_before_rad = 0.0, orientation_error_after_rad = 0.0;
  CalibrationSummary calibration;
  std::optional<std::array<double, kNumParameters>> crlb_std_m;  // when options.cramer_rao and it could be computed
  ObservationSet observations;             // the injected observations
  std::optional<Platform> a_priori;        // for --save-observations
};

struct ParameterStats {
  double mean_gain = 0.0, median_gain = 0.0, mean_abs_error_m = 0.0;
  double bias_m = 0.0;            // mean of identified - true
  double rms_error_m = 0.0;       // sqrt of the mean squared error
  double observed_std_m = 0.0;    // sample standard deviation of the error over the trials
  double predicted_std_m = 0.0;   // sqrt of the mean predicted variance (0 when the method predicts none)
  double crlb_std_m = 0.0;        // sqrt of the mean Cramer-Rao variance (0 when not computed)
  double efficiency = 0.0;        // crlb_std_m^2 / mean squared error (0 when not computed)
};

// One trial as simulation.json lists it.
struct TrialRecord {
  int trial = 0;
  bool ok = false;
  std::string error;
  std::array<double, kNumParameters> error_m{};                      // identified - true
  std::optional<std::array<double, kNumParameters>> predicted_std_m;  // the method's own
  std::optional<std::array<double, kNumParameters>> crlb_std_m;
  double position_error_after_m = 0.0, orientation_error_after_rad = 0.0;
  bool accuracy_ok = false;
  int clearance_tested = 0, clearance_flagged = 0;  // base joints tested and reported with clearance
};

struct ReadingSummary {
  AngleReading reading = AngleReading::kDegrees;
  int trials_ok = 0, trials_failed = 0;
  int accuracy_failed = 0;                 // trials whose identified model FK could not solve (eq. 13-14 not counted)
  std::array<ParameterStats, kNumParameters> parameters{};
  double position_error_before_m = 0.0, position_error_after_m = 0.0;
  double orientation_error_before_rad = 0.0, orientation_error_after_rad = 0.0;
  double seconds = 0.0;
  std::vector<std::string> failures;       // first few trial errors
  bool has_predicted_std = false;          // every ok trial predicted its standard deviations
  bool has_crlb = false;                   // every ok trial has its Cramer-Rao bound
  std::vector<TrialRecord> trials;         // in trial order
  // The joint-clearance test (calib/joint_centre.h) over every ok trial: base joints tested, and flagged.
  double joint_clearance_m = 0.0;          // what was injected
  int clearance_tested = 0, clearance_flagged = 0;
};

// The observations the paper protocol makes at `poses` (every placement, every
// shot, every observed leg), noise-free but carrying the noise's covariances:
// what the Cramer-Rao bound and pose selection are computed on.
ObservationSet ExactObservations(const Scene& scene, const std::vector<Iso3>& poses, const SimulationOptions& options);

// One trial, deterministic in (scene, seed, trial).
TrialResult RunTrial(const Scene& scene, std::uint64_t seed, int trial, const SimulationOptions& options);

// All trials in parallel (bytes independent of the thread count);
// `on_trial(trial_result)` is called in trial order from the calling thread.
ReadingSummary RunSimulation(const Scene& scene, std::uint64_t seed, const SimulationOptions& options,
                             const std::function<void(const TrialResult&)>& on_trial = {},
                             const std::function<void(int, int)>& progress = {});

// The paper's Table 2 (fractions) and section 4.3.3 figures.
const std::array<double, kNumParameters>& PaperTable2Gains();

}  // namespace sgcal
