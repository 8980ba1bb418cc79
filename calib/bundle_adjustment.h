// Maximum-likelihood identification on the outlines themselves ("ml").
//
// The paper goes through the axis direction u = h1 x h2 (eq. 4), which for a
// thin leg far from the camera is the worst-conditioned quantity of the chain:
// the two interpretation planes are only 2R/D apart in angle, so line errors
// are amplified by D/2R (~40 here), mostly in depth. The planes themselves are
// precise. Every point X of leg j's axis satisfies eq. 5, h_i.X = eps_i R,
// so in particular its two joint centres do:
//   h_i,jk . (T_c_b A_j) - eps_i R = 0                                    (A on the axis)
//   h_i,jk . (T_c_b T_b_e,k B_j) - eps_i R = 0                            (B on the axis)
// and the encoders measure the distance between them:
//   |T_b_e,k B_j - A_j| - (q_jk + q0_j) = 0                               (leg length)
// Unknowns: the 12 + 12 plate parameters and q0 (Table 2), one pose
// T_camera_base per placement and one effector pose T_base_effector per
// platform pose (shared by the placements that saw it). Ceres minimises the
// weighted squares, optionally with one more unknown, the detector's outline bias b
// (rad: the outlines sit b |X| inside the silhouette at distance |X|; the
// encoders fix the scale that b would otherwise trade against).
// Weights: the four plane residuals r = (h_1.A, h_1.B, h_2.A, h_2.B) - eps R of
// one leg observation share the noise of h_1, h_2, so they are whitened
// jointly: Cov r = G Cov(h) G^T with G = blockdiag([A^T; B^T], [A^T; B^T])
// (camera-frame joints at the current estimate) and Cov(h) propagated from
// the observation's axis covariance (calib/outline_plane_covariance.h); the
// residual is L^-1 r / s0 with L L^T = Cov r and s0 a variance factor
// re-estimated robustly from the whitened residuals. This weights the depth
// direction (the difference of the two planes) by what it is really worth;
// at the truth with the injected noise, (J^T J)^-1 of these residuals is the
// Cramer-Rao bound of the design (CramerRaoBound below). Observations without
// a covariance get one isotropic sigma_plane, re-estimated from the robust
// spread (MAD) of their plane residuals. Lengths weigh sigma_q / sqrt(n) for
// the mean of n readings. A Cauchy loss at 3 sigma (per residual; 3 sqrt 4 on
// a whitened block of four) discounts the few bad outlines. Start: the
// a priori plates and offsets, camera poses from the plane-based joint centres
// (the 2T-equation linear system h_i.A = eps_i R) registered onto the a
// priori base, effector poses by forward kinematics of the a priori model.
#pragma once

#include <array>
#include <map>
#include <optional>
#include <string>
#include <vector>

#include <Eigen/Core>

#include "calib/measurements.h"
#include "calib/parameter_uncertainty.h"
#include "calib/plate_from_distances.h"
#include "scenes/identification.h"

namespace sgcal {

// How the plane residuals of a leg observation are weighted.
enum class PlaneWeighting {
  kAuto,        // covariance for simulated observations (their covariance is the noise's own), isotropic for a
                // detector's: its line sigmas describe the random part of its error only, and whitening, which
                // trusts the depth direction more, helps where that part dominates and hurts where systematic
                // outline errors do (measured with h_camera_covariance: default run dX 0.045 -> 0.028 mm, but
                // random scenes 2 and 3 of the suite 0.55 -> 0.93 mm and 0.069 -> 0.105 mm; docs/calibration.md)
  kCovariance,  // whitened jointly by the covariance the observation carries (isotropic when it carries none)
  kIsotropic,   // every plane residual alike, one robust sigma (sgcal before 2026-12)
};
const char* ToString(PlaneWeighting w);                                  // "auto", "covariance", "isotropic"
std::optional<PlaneWeighting> ParsePlaneWeighting(const std::string& name);  // nothing for another word

struct BundleAdjustmentOptions {
  double encoder_sigma_m = 1.7320508075688772e-6;  // one reading's leg-length sigma (3 um uniform half-width / sqrt 3)
  PlaneWeighting weighting = PlaneWeighting::kAuto;
  // Scale the observations' covariances by a variance factor s0^2 re-estimated from the whitened residuals
  // (median of |r|^2 over that of chi^2_4); false trusts them as given (the injected noise of simulate).
  bool estimate_variance_factor = true;
  // For the consistency check (calib/consistency.h): keep the 30 parameters at the a priori model's (only the
  // camera and effector poses move), and weigh with these instead of estimating (0: estimate).
  bool hold_parameters = false;
  double fixed_sigma_plane_m = 0.0, fixed_variance_factor = 0.0;
  int max_iterations = 100;
  RobustLoss loss = RobustLoss::kCauchy;  // on the normalised residuals
  double loss_scale = 3.0;         // in sigmas
  // Estimate one outline bias b (rad): every detected outline sits b * |X|
  // inside the true silhouette (a shading bias of the edge detector makes legs
  // look thinner), so eps_i R becomes eps_i (R - b |X|) in the plane residuals.
  // Off by default: on the default photoreal run the bias is not uniform
  // enough for one b to help (measured: A errors 121 -> 151 um, q0 109 -> 101 um).
  bool estimate_outline_bias = false;
  // Estimate one correction dR of the leg radius: the outlines' distance from the axis is R + dR instead of
  // the a priori model's R (a detector that draws every leg a constant amount too wide, or a radius known
  // only roughly), so eps_i R becomes eps_i (R + dR). With estimate_outline_bias too, both are unknown: they
  // differ by how the offset grows with the distance |X| of the joint from the camera.
  bool estimate_radius = false;
  std::string Validate() const;
};

// A placement ml left out: its camera cannot be placed (fewer than 3 legs over enough poses).
struct PlacementLeftOut {
  int placement = 0;
  std::string camera;
  int legs = 0;  // legs seen over enough poses
  std::string Describe() const;  // "placement 4 (cam5) left out: it sees 2 legs over enough poses, ..."
};

struct BundleAdjustmentSummary {
  StepSummary solve;
  double plane_rms_m = 0.0;        // RMS of the plane residuals at the solution
  double length_rms_m = 0.0;       // RMS of the leg-length residuals
  double sigma_plane_m = 0.0;      // the weight used (robust spread of the previous pass)
  double plane_mad_sigma_m = 0.0;  // robust spread (1.4826 MAD) of the plane residuals at the solution
  double outline_bias_rad = 0.0;   // b, estimated (0 when not estimated); times f gives pixels
  double radius_correction_m = 0.0;  // dR, estimated (0 when not estimated)
  double variance_factor = 1.0;    // s0 of the whitened residuals (1 when not estimated)
  double final_cost = 0.0;         // Ceres cost (robust loss included) of the last pass, at these weights
  int whitened_observations = 0;   // leg observations weighted by their covariance (the rest isotropic)
  int placements = 0, poses = 0, plane_residuals = 0, length_residuals = 0;  // placements used
  std::vector<PlacementLeftOut> placements_left_out;
  std::array<double, kNumParameters> std_m{};  // predicted standard deviations (0 when unknown)
  std::optional<ParameterUncertainty> uncertainty;  // covariance, correlations, least observable directions
  IdentificationParameters identified;
  std::string BriefReport() const;
};

// `measurements` must carry the outline normals (AxisMeasurement::has_h). A
// placement that sees fewer than 3 legs over enough poses is left out (its
// camera cannot be placed) and named in placements_left_out. InputError when
// the normals are missing or no placement is left; RunError when the solve
// fails.
BundleAdjustmentSummary CalibrateBundleAdjustment(const std::vector<PlacementMeasurements>& measurements,
                                                  const Platform& a_priori, const BundleAdjustmentOptions& options);

// The Cramer-Rao bound of the ml problem for `measurements` that are noise-free
// (the truth's outlines) but carry the covariances of the noise: ml started at
// the truth `platform` with covariance weighting, the variance factor fixed at
// 1, no robust loss, and `encoder_sigma_m` per reading; its std_m are the
// bound's standard deviations (rank and condition in solve). InputError or
// RunError as CalibrateBundleAdjustment.
BundleAdjustmentSummary CramerRaoBound(const std::vector<PlacementMeasurements>& measurements, const Platform& platform,
                                       double encoder_sigma_m);

// Per platform pose of `measurements` (noise-free outlines of `platform` with
// the noise's covariance, as for CramerRaoBound): the Fisher information its
// whitened residuals give on (the 30 parameters, then every camera pose as
// angle-axis + translation), size 30 + 6 L, its own effector pose eliminated
// (Schur complement). Information adds over poses; BoundFromInformation
// eliminates the cameras from a sum. A pose with an observation whose
// covariance cannot whiten its residuals (none, or a condition worse than
// 1e12: a leg seen nearly end-on) is left out of the map.
std::map<int, Eigen::MatrixXd> PoseInformation(const std::vector<PlacementMeasurements>& measurements,
                                               const Platform& platform, double encoder_sigma_m);

// The bound's standard deviations of the 30 parameters from a summed
// information (cameras eliminated), and log det of its 30 x 30 information
// (the D-optimality index); nothing when it is singular.
std::optional<std::array<double, kNumParameters>> BoundFromInformation(const Eigen::MatrixXd& information,
                                                                       double* log_det = nullptr);

// The four plane residuals of one leg observation, whitened by W (4x4):
// W (h_1.A - R, h_1.B - R, h_2.A + R, h_2.B + R) with A, B the leg's base and
// effector joints in the camera frame. `systematic` = (b, dR), the outline
// bias and the radius correction above: eps_i R becomes eps_i (R + dR - b |X|).
struct LegPlanesResidual {
  LegPlanesResidual(int joint, const std::array<Vec3, 2>& h, double R, const Eigen::Matrix4d& W)
      : joint_(joint), h_(h), R_(R), W_(W) {}
  template <typename T>
  bool operator()(const T* base_plate, const T* effector_plate, const T* camera, const T* effector,
                  const T* systematic, T* r) const;
  static ceres::CostFunction* Create(int joint, const std::array<Vec3, 2>& h, double R, const Eigen::Matrix4d& W);
  int joint_;
  std::array<Vec3, 2> h_;
  double R_;
  Eigen::Matrix4d W_;
};

// Residual functors (templated, for autodiff and the derivative tests).
// Camera pose: angle-axis (3) + translation (3), p_c = R p_b + t.
struct PlaneOnBaseJointResidual {
  PlaneOnBaseJointResidual(int joint, const Vec3& h, double eps_R, double inv_sigma)
      : joint_(joint), h_(h), eps_R_(eps_R), w_(inv_sigma) {}
  template <typename T>
  bool operator()(const T* plate, const T* camera, const T* systematic, T* r) const;
  static ceres::CostFunction* Create(int joint, const Vec3& h, double eps_R, double inv_sigma);
  int joint_;
  Vec3 h_;
  double eps_R_, w_;
};

struct PlaneOnEffectorJointResidual {
  PlaneOnEffectorJointResidual(int joint, const Vec3& h, double eps_R, double inv_sigma)
      : joint_(joint), h_(h), eps_R_(eps_R), w_(inv_sigma) {}
  template <typename T>
  bool operator()(const T* plate, const T* camera, const T* effector, const T* systematic, T* r) const;
  static ceres::CostFunction* Create(int joint, const Vec3& h, double eps_R, double inv_sigma);
  int joint_;
  Vec3 h_;
  double eps_R_, w_;
};

struct LegLengthResidual {
  LegLengthResidual(int joint, double q, double inv_sigma) : joint_(joint), q_(q), w_(inv_sigma) {}
  template <typename T>
  bool operator()(const T* base_plate, const T* effector_plate, const T* q0, const T* effector, T* r) const;
  static ceres::CostFunction* Create(int joint, double q, double inv_sigma);
  int joint_;
  double q_, w_;
};

}  // namespace sgcal
