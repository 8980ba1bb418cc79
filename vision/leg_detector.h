// Leg outlines and axes from one image (paper sections 3.1 and 4.2).
//
// For each leg the a priori model predicts its two outline lines (pixels) and
// the segments the observed section draws on them. Edge points are searched
// in a band of `band_px` around each predicted line, between the predicted
// segment's ends less `end_margin_px`, with a gradient within `max_angle_deg`
// of the predicted normal; a robust line is fitted; the line is oriented as
// conventions.md (the leg on the side of the other outline has the sign the
// prediction gives it), h_i = normalize(K^T l_i), and the axis follows from
// eq. 4-5 (cylinder_axis.h). With lens distortion the edge points are
// undistorted (cv::undistortPoints) before the band test and the fit, so lines
// and predictions live in the ideal pinhole image, and the model detector's
// step fit samples the image undistorted to the same K (UndistortImage).
#pragma once

#include <array>
#include <optional>
#include <string>
#include <vector>

#include "io/observations.h"
#include "scenes/outline_visibility.h"
#include "vision/cylinder_axis.h"
#include "vision/line_fit.h"
#include "vision/step_fit.h"

namespace sgcal {

enum class DetectorKind {
  kPixelLeastSquares,  // the paper's baseline: pixel Canny edges, least-squares line
  kDevernayTls,        // Canny/Devernay sub-pixel edges, robust total least squares
  kModelStep,          // devernay, then each line refined by a blurred-step fit of the intensities (step_fit.h)
};
const char* ToString(DetectorKind kind);
DetectorKind ParseDetectorKind(const std::string& name);  // "baseline", "devernay" or "model"; InputError otherwise

struct DetectorOptions {
  DetectorKind kind = DetectorKind::kDevernayTls;
  EdgeOptions edges;
  LineFitOptions fit;
  double band_px = 6.0;
  // Before the band search, both outlines are moved together by the shift (within +-search_px, along the
  // first line's normal) that lines up the most edge points on both at once: for an a priori model off
  // by more than the band. 0 (the default): off, because a neighbouring leg of the same apparent width
  // can win the search (random-3 with 16 px: 170 legs measured, some on the wrong leg, 17 px off).
  double search_px = 0.0;
  // Edge points are sought only where they can be used: within search_px + band_px + 4 px of each predicted
  // outline, over its segment (mapped through the lens when it distorts). The rest of the frame's edges
  // (a textured floor, the plates) are never used, and finding them was most of the edge pass's time (on
  // the default scene 52.6k edge points per frame, 9x the region's). The same observations but where
  // Canny's hysteresis had linked a weak edge pixel through pixels outside the region (docs/vision.md).
  // true: the whole frame's edges, as before 2026-12-20.
  bool full_frame_edges = false;
  double end_margin_px = 6.0;
  double max_angle_deg = 20.0;
  int min_points = 30;
  // A leg whose two fitted outlines are farther apart or closer than the
  // prediction by more than this (px, at either end of the measured stretch or its middle; without a
  // model at the middle alone) gets status
  // kInconsistentWidth: one line was fitted to another edge. 0: off.
  double max_width_error_px = 1.0;
  // How many lines each outline's band may offer the width check (with a model and the check on): the first
  // robust fit, then up to edge_candidates - 1 more, each fitted to the points farther than 2 px from the lines
  // before it (at least min_points of them, inside the band over the whole stretch). When the first pair's
  // width is inconsistent, the pair of the bands' lines closest to the predicted width (within
  // max_width_error_px) is measured instead: the outline beside a highlight or a shading edge inside the leg,
  // or beside a shadow. Only one of the two lines is replaced (both replaced, a pair of two other edges was
  // the leg behind), and a candidate that the step fit moves by more than 1 px is dropped. 1: the first fit
  // alone (sgcal before 2026-12-22). Measured on the same images (docs/vision.md): the generalisation suite's
  // scenes 1-8 find 0-80 more legs (scene 5: 261 -> 341 of 360) and method ml's dX is lower on 6 of 8
  // (geometric mean ratio 0.93; scene 1 0.18 -> 0.31 mm); the small run's seeds 1-8 gain 0-9 legs and ml's dX
  // is 1.6-2.1x larger on 3 of them (seeds 2, 6, 7); the default run is byte-identical.
  int edge_candidates = 3;
  // kModelStep with a model: a leg whose width is inconsistent gets one more try. The outline that moved
  // farther from its prediction is refitted by the step fit alone, started where the other, measured outline
  // and the predicted width put it; kept when its step is at least 5x the image noise high, the step model
  // explains its profiles (residual RMS <= 2x the noise), min_points of the band's edge points lie within
  // 1 px of it and the width is then consistent (leg_detector.cc). Tried after the bands' other lines
  // (edge_candidates), for the legs whose weak outline gives no edge points of its own. On by default since
  // 2026-12-22: after the other lines, on the same images, the generalisation suite's scenes 1-8 find 0-22
  // more legs and method ml's dX is lower on 5 of 8 (geometric mean ratio 0.93; scene 1 0.31 -> 0.41 mm,
  // scene 8 0.105 -> 0.066), the small run's seeds 1-8 gain 0-2 legs (mean dX 0.213 -> 0.210 mm) and the
  // default run is byte-identical. Alone (before the other lines existed) it made the small run's mean dX
  // 0.180 -> 0.215 mm, which kept it off until then (docs/vision.md).
  bool width_rescue = true;
  // With a model, a leg whose width is inconsistent after the bands' other lines (edge_candidates), before
  // width_rescue: the bands' edge points are paired across the leg, and each kept only where the other outline's
  // band has one within 1 px along the leg at the predicted width (within pair_width_px across). Both outlines
  // are then fitted again to their paired points (and refined by kModelStep's step fit), and the pair is checked as
  // the first. On a metal leg
  // with reflections one line of the first pair runs from the outline onto an edge of the mirrored floor inside
  // the leg, 1-3 px too narrow at one end; those points have no partner at the leg's width. 0 (the default):
  // off. `sgcal detect|run --pair-width-px 0.5`: more legs on every image set measured (the default run
  // 515 -> 525 of 525; Cycles 70 -> 82 of 94) and ml's dX lower on 9 of 11 sets with reflections, but 1.14x
  // higher on the default run (0.045 -> 0.051 mm): the legs it adds are 0.1-0.16 px off there (docs/vision.md).
  double pair_width_px = 0.0;
  // kModelStep. step.inside_half_width_px (`sgcal detect|run --inside-reach-px`, 0 by default: 4 px, as on the
  // background side): the profiles stop this far into the leg. Near a polished leg's silhouette the Fresnel-weighted
  // reflection of what lies beyond it darkens the last 2-3 px steeply, in path-traced and real images, and one
  // linear ramp over 4 px draws the edge inwards there. Off by default: on sgcal's default images the shorter reach
  // costs precision (the default run's ml dX 0.045 -> 0.051 mm at 3 px, 0.10 mm at 2), while on images with
  // reflections it helps (3 px: ml's dX lower on 11 of 12 such image sets; docs/vision.md).
  StepFitOptions step;
  // kModelStep: the outline offset's standard deviation also holds the error the step model cannot see,
  // model_error_scale x (the profiles' residual RMS beyond the image noise) / (the fitted edge's slope),
  // added in quadrature to the edge points' scatter. 0: the scatter alone.
  double model_error_scale = 3.0;
  // kModelStep: the step model's error seen as the fit's dependence on its own window (`sgcal detect
  // --reach-error-scale`). Each measured outline is fitted again from the same start (the solver warm-started at the
  // first fit's solution, to 3e-3 px) with the profiles reaching 1 px less
  // into the leg (1 px more where they reach only 1 px), and reach_error_scale x the largest distance between the
  // two lines (at the measured stretch's ends and middle) is added in quadrature to sigma_offset_px. The lines
  // themselves are not changed. A step model that fits the shading gives about the same edge with either window;
  // one that does not (a polished leg's last pixels in a path-traced or real image) moves with it. A move of more
  // than the window's 1 px change counts as 1 px (the line went to another edge). 0: off. With 1 the reported
  // sigma_offset RMS is 0.80-1.13x the actual offset RMS on sgcal's, sgcal --reflections and Cycles images and
  // on 7 of the generalisation suite's 8 scenes (0.14-0.92x without it; 24 Cycles frames 0.50 -> 0.80; docs/vision.md).
  double reach_error_scale = 1.0;
  // Clearance (scenes/outline_visibility.h): the prediction marks where another part of the model hides or
  // crowds each outline within band_px + clearance_margin_px (the margin for the a priori model's error);
  // only edge points at clear samples are used. A line that is not hidden over at least
  // min_visible_fraction of its segment and min_visible_px is not measured (status occluded: the truth's
  // `in_view` rule, render/ground_truth.h); one with less than min_clear_fraction clear neither
  // (not_found, reason clutter).
  double clearance_margin_px = 2.0;
  double min_visible_fraction = 0.5;
  double min_visible_px = 50.0;
  double min_clear_fraction = 0.2;
  // No a priori model: legs are pairs of long parallel lines (vision/model_free.h), written as
  // numbered "cylinders" instead of legs (sgcal detect --model-free).
  bool model_free = false;
  std::string Validate() const;
};

struct PredictedLeg {
  int index = 0;  // 1..6
  std::array<Eigen::Vector3d, 2> lines_px;
  std::array<std::array<Vec2, 2>, 2> segments_px;
  // Per line, samples evenly along its segment (scenes/outline_visibility.h); empty: all clear.
  std::array<std::vector<OutlineSample>, 2> clearance;
};

// Why a leg was not measured (written as the observations' "reason").
enum class LegMissReason {
  kNone,
  kOcclusion,  // the prediction says another part hides an outline
  kClutter,    // the prediction says another part's outline runs within the band of an outline
  kContrast,   // too few edge points, and the outline's contrast is under 5x the image noise
  kEdges,      // too few edge points in the band although the contrast is there (the prediction is off?)
  kFit,        // no robust line through the edge points
  kWidth,      // the two fitted outlines are not as far apart as predicted
  kAxis,       // the two lines give no axis (eq. 4-5)
};
const char* ToString(LegMissReason reason);  // "", "occlusion", "clutter", "contrast", "edges", "fit", "width", "axis"

struct LegObservation {
  int index = 0;
  LegStatus status = LegStatus::kNotFound;  // kOk or why not
  LegMissReason reason = LegMissReason::kNone;
  double shift_px = 0.0;  // how far the prediction was moved (FindLegShift in leg_detector.cc)
  // Median |inside - outside| grey level 3 px either side of the predicted outlines, over their clear
  // parts, and the image noise sigma it is compared with (computed for legs not measured).
  double contrast_grey = 0.0, image_noise_grey = 0.0;
  std::array<LineFit, 2> lines;      // oriented as conventions.md
  std::array<Vec3, 2> h_camera;
  std::optional<CylinderAxis> axis;
  std::array<std::vector<Vec2>, 2> edge_points;  // the points each line was fitted to (ideal image)
  // First-order covariance of (u, M_svd) and of M_ls, propagated from the two
  // lines' (angle, offset) covariances by central differences (zero when unknown).
  Eigen::Matrix<double, 6, 6> u_m_svd_covariance = Eigen::Matrix<double, 6, 6>::Zero();
  Eigen::Matrix3d m_ls_covariance = Eigen::Matrix3d::Zero();
  Eigen::Matrix<double, 6, 6> h_covariance = Eigen::Matrix<double, 6, 6>::Zero();  // Cov([h_1; h_2]), 0 when unknown
};

// The image as an ideal pinhole camera with the same K would see it:
// cv::initUndistortRectifyMap (maps cached for the last 8 intrinsics) and
// cv::remap, bicubic, border replicated. CV_32F in, CV_32F out.
cv::Mat UndistortImage(const cv::Mat& image, const PinholeIntrinsics& intrinsics);

// Median |I(inside) - I(outside)| 3 px either side of the leg's two outlines, every 1 px over their clear
// samples (all of them without clearance), in `grey_ideal` (CV_32F, the ideal pinhole image: undistorted
// when the lens has distortion). What `contrast_grey` reports; 0 when nothing can be sampled.
double OutlineContrast(const cv::Mat& grey_ideal, const PredictedLeg& leg);

// Where DetectLegs seeks edge points (unless options.full_frame_edges), in the image as it is (distorted):
// CV_8U of `size`, 255 within search_px + max(band_px, 1.5) + 4 px of each predicted outline and up to 4 px
// beyond its ends, 0 elsewhere. The outlines are lines of the ideal image; through a distorting lens the
// band's sides are mapped in pieces of at most 16 px.
cv::Mat EdgeSearchRegion(cv::Size size, const PinholeIntrinsics& intrinsics, const std::vector<PredictedLeg>& legs,
                         const DetectorOptions& options);

std::vector<LegObservation> DetectLegs(const cv::Mat& image, const PinholeIntrinsics& intrinsics,
                                       const std::vector<PredictedLeg>& legs, double radius_m,
                                       const DetectorOptions& options);

}  // namespace sgcal
