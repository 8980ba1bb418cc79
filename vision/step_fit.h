// Model-based refinement of an outline line: the intensities across the line
// are fitted with the image of a blurred step (the leg's silhouette seen
// through the optics), instead of taking gradient maxima.
//
// Around an initial line (normal n0, point p0, tangent t0) profiles are
// sampled (bilinear) at offsets d_j in [-half_width, half_width] along n0, at
// positions tau_k along t0. The line is (offset delta, angle phi) relative to
// the initial one: the edge crosses profile k at e_k = delta + tau_k tan(phi).
// Each profile has its own level m_k, contrast a_k and shading slopes c+_k,
// c-_k on the two sides; the blur s (Gaussian sigma, px) is common. With
// x = d_j - e_k, z = x / s, Phi and phi the standard normal CDF and density,
//   I_kj = m_k + a_k erf(z / sqrt 2) + c+_k R(x) + c-_k R(-x)  (with R(-x) written -x (1 - Phi) + s phi),
//   R(x) = x Phi(z) + s phi(z)   (a ramp blurred by the same Gaussian).
// On the leg's side (`leg_side`, when the caller knows it) and with
// `square_root_ramp` the linear ramp is replaced by a blurred square-root ramp Q(x) = E[sqrt(max(x - s T, 0))],
// T ~ N(0, 1) (tabulated): near its silhouette a cylinder's surface normal turns
// by sqrt(2 d / r) over the distance d from the outline (r its apparent radius),
// so to first order any shading, Fresnel and rim reflection included, goes
// as sqrt(d) there, not as d. The background side keeps the linear ramp.
// Reach into the leg: with `leg_side` (the side of the initial line where the
// leg is) and `inside_half_width_px` > 0, the offsets span [-half_width,
// inside_half_width] (or the mirror) instead: the profiles stop short inside the
// leg. Near a polished metal leg's silhouette the Fresnel-weighted reflection of
// what lies just beyond it (in path-traced and real images) bends the inside's
// shading over the last 2-3 px, where one linear ramp over 4 px cannot follow
// it and the edge is drawn inwards (docs/vision.md).
// The robust loss is a Huber loss (scale `huber_scale`) on each profile's
// residual norm |r_k|, Ceres's HuberLoss on a residual block: least squares
// within a profile, a profile that the model does not explain (clutter)
// weighted down as a whole. Solved by Levenberg-Marquardt on (delta, phi, s)
// with each profile's four linear unknowns eliminated (a 4x4 Schur complement
// per profile) and the Huber weights rho'(|r_k|^2) reweighted each iteration:
// on the default scene's outlines it ends at the cost ceres::Solve reached on
// the same problem (equal or lower, within 1e-6 relative; lines within 1e-4
// px), in half of the detector's former time. ProfileCost's analytic
// derivatives are checked against automatic differentiation.
// Profile consistency: a profile whose step is another edge (a floor edge
// along the outline 1-3 px outside it, a shadow's) is explained about as well
// as any by the joint fit, whose line moves to do so, so its misfit does not
// give it away; its own edge does. Each profile's offset eps_k from the joint
// line is fitted to it alone (with its four linear unknowns; angle and blur the
// joint ones), Var eps_k = sigma_k^2 [(J^T J)^-1]_00, scaled by the robust
// scatter (1.4826 MAD) of eps_k / sd_k when that exceeds 1; the profiles more
// than `profile_consistency_sd` sd off a robust (Tukey IRLS) line through the
// eps_k are left out and the joint fit redone, up to
// `profile_consistency_rounds` times (the eps_k fitted once, then taken
// about each refitted line).
#pragma once

#include <array>
#include <functional>
#include <optional>
#include <string>
#include <vector>

#include <ceres/cost_function.h>
#include <opencv2/core.hpp>

#include "vision/line_fit.h"

namespace sgcal {

struct StepFitOptions {
  double half_width_px = 4.0;
  // The profiles' reach on the leg's side, with RefineLineByStepFit's leg_side (px, in [1, half_width_px]);
  // 0: half_width_px, as on the other side.
  double inside_half_width_px = 0.0;
  double sample_step_px = 0.5;
  double profile_spacing_px = 2.0;  // 1 px: 3x slower, no more accurate on the default run
  double huber_scale = 4.0;   // grey levels
  double initial_blur_px = 0.8;
  // Profiles whose own edge lies more than this many standard deviations off the robust line through the
  // others' are left out and the line refitted, up to `profile_consistency_rounds` times (0, the default: all
  // kept; `sgcal detect --profile-consistency 2.5`: on the default scene's seeds 1-9 ml's dX is 15 % lower on
  // average, but on the generalisation suite no better, and detection takes 1.5-1.9x as long; docs/vision.md).
  double profile_consistency_sd = 0.0;
  int profile_consistency_rounds = 3;
  // On the leg's side (RefineLineByStepFit's leg_side), the blurred square-root ramp Q instead of the linear one
  // (`sgcal detect --step-curvature`): near its silhouette a cylinder's normal turns as sqrt(distance), so does
  // any shading. Off by default: on six small runs' images it lowers the median outline error (0.0123-0.0147
  // vs 0.0133-0.0161 px) but adds an outward bias of +0.006..+0.012 px and leaves ml's dX where it was (mean
  // 0.205 vs 0.198 mm); on Cycles images it helps a little (bias -0.114 vs -0.139 px; docs/vision.md).
  bool square_root_ramp = false;
  // The solver stops when a step moves the edge by less than this along the whole stretch (or lowers the cost by
  // less than 1e-6 of itself). The detector's second fit for its reported sigma (DetectorOptions::
  // reach_error_scale) uses 3e-3 px: its move is an uncertainty, a few thousandths of a pixel do not matter.
  double tolerance_px = 1e-6;

  // "" when the options are usable, else what is wrong (field, expected, got).
  std::string Validate() const;
};

struct StepFit {
  Eigen::Vector3d line;  // refined (a, b, c), same orientation as the initial one
  double blur_px = 0.0;
  double rms_grey = 0.0;
  double jump_grey = 0.0;  // mean |2 a_k|: the step's height across the edge
  int profiles = 0;
  int rejected_profiles = 0;  // left out as inconsistent with the others
  // The solver's unknowns at the solution, for a warm start of another fit from the same initial line and
  // stretch (RefineLineByStepFit's `warm_start`): the edge's offset and angle in the initial line's frame, the
  // blur parameter, and each profile's position along the line with its four linear unknowns.
  double delta_px = 0.0, phi_rad = 0.0, blur_parameter = 0.0;
  std::vector<double> profile_taus;
  std::vector<std::array<double, 4>> profile_unknowns;
};

// The error function as the step fit's model evaluates it: tabulated (cubic Hermite, nodes 1/256 apart),
// within 3e-12 of std::erf and 1.4-1.8x faster.
double StepFitErf(double x);

// One profile's residuals I_kj(model) - I_kj(image) over its samples j, with
// their analytic derivatives. Parameter blocks: line (delta, phi), blur (b,
// s = |b| + 0.001), profile (m, a, c+, c-).
class ProfileCost : public ceres::CostFunction {
 public:
  // inside: 0, or the side (+1: d > 0, -1: d < 0) where the leg is: its ramp c+ (or c-) is then the
  // square-root ramp Q(x) (or Q(-x)) instead of the linear one.
  ProfileCost(std::vector<double> offsets_px, std::vector<double> intensities, double tau_px, int inside = 0);
  bool Evaluate(double const* const* parameters, double* residuals, double** jacobians) const override;

 private:
  std::vector<double> d_, I_;
  double tau_;
  int inside_ = 0;
  double step_ = 0.0;  // the offsets' spacing when they are evenly spaced, else 0
};

// `image` is CV_32F grey levels; `from`/`to` bound the part of the line to use;
// with `usable`, only the profiles whose centre (on the initial line) it accepts; `leg_side` (+1, -1) the side
// of the initial line (along its normal (a, b)) where the cylinder is, for options.square_root_ramp and
// options.inside_half_width_px, 0 when unknown (the profiles symmetric, both ramps linear).
// Nothing when fewer than 10 profiles are usable or the edge leaves the sampled window. With `warm_start`, a fit
// of the same image from the same initial line, stretch and `usable` (with other options, e.g. another reach),
// the solver starts at its solution instead of the initial line (fewer iterations; cold where its edge lies
// outside this window). The options must pass Validate() (checked).
std::optional<StepFit> RefineLineByStepFit(const cv::Mat& image, const Eigen::Vector3d& initial_line, const Vec2& from,
                                           const Vec2& to, const StepFitOptions& options = {},
                                           const std::function<bool(const Vec2&)>& usable = {}, int leg_side = 0,
                                           const StepFit* warm_start = nullptr);

}  // namespace sgcal
