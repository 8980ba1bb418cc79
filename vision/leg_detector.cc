#include "vision/leg_detector.h"

#include <algorithm>
#include <cmath>
#include <functional>
#include <deque>
#include <memory>
#include <mutex>

#include <fmt/format.h>
#include <opencv2/calib3d.hpp>
#include <opencv2/imgproc.hpp>

#include "scenes/errors.h"

namespace sgcal {

const char* ToString(DetectorKind kind) {
  switch (kind) {
    case DetectorKind::kPixelLeastSquares: return "baseline";
    case DetectorKind::kDevernayTls: return "devernay";
    case DetectorKind::kModelStep: return "model";
  }
  return "unknown";
}

const char* ToString(LegMissReason reason) {
  switch (reason) {
    case LegMissReason::kNone: return "";
    case LegMissReason::kOcclusion: return "occlusion";
    case LegMissReason::kClutter: return "clutter";
    case LegMissReason::kContrast: return "contrast";
    case LegMissReason::kEdges: return "edges";
    case LegMissReason::kFit: return "fit";
    case LegMissReason::kWidth: return "width";
    case LegMissReason::kAxis: return "axis";
  }
  return "";
}

DetectorKind ParseDetectorKind(const std::string& name) {
  if (name == "baseline") return DetectorKind::kPixelLeastSquares;
  if (name == "devernay") return DetectorKind::kDevernayTls;
  if (name == "model") return DetectorKind::kModelStep;
  throw InputError("--detector: expected baseline, devernay or model, got '" + name + "'");
}

std::string DetectorOptions::Validate() const {
  const std::string e = edges.Validate();
  if (!e.empty()) return e;
  if (!(band_px > 0.0)) return fmt::format("band_px: expected > 0, got {}", band_px);
  if (!(search_px >= 0.0 && search_px <= 200.0)) return fmt::format("search_px: expected in [0, 200], got {}", search_px);
  if (!(end_margin_px >= 0.0)) return fmt::format("end_margin_px: expected >= 0, got {}", end_margin_px);
  if (!(max_angle_deg > 0.0 && max_angle_deg < 90.0)) return fmt::format("max_angle_deg: expected in (0, 90), got {}", max_angle_deg);
  if (min_points < 3) return fmt::format("min_points: expected >= 3, got {}", min_points);
  if (edge_candidates < 1 || edge_candidates > 8) return fmt::format("edge_candidates: expected in [1, 8], got {}", edge_candidates);
  if (!(pair_width_px == 0.0 || (pair_width_px >= 0.05 && pair_width_px <= 2.0)))
    return fmt::format("pair_width_px: expected 0 or in [0.05, 2], got {}", pair_width_px);
  if (!(model_error_scale >= 0.0 && model_error_scale <= 1000.0))
    return fmt::format("model_error_scale: expected in [0, 1000], got {}", model_error_scale);
  if (!(reach_error_scale >= 0.0 && reach_error_scale <= 1000.0))
    return fmt::format("reach_error_scale: expected in [0, 1000], got {}", reach_error_scale);
  if (const std::string s = step.Validate(); !s.empty()) return "step." + s;
  if (!(clearance_margin_px >= 0.0)) return fmt::format("clearance_margin_px: expected >= 0, got {}", clearance_margin_px);
  if (!(min_clear_fraction >= 0.0 && min_clear_fraction <= 1.0))
    return fmt::format("min_clear_fraction: expected in [0, 1], got {}", min_clear_fraction);
  if (!(min_visible_fraction >= 0.0 && min_visible_fraction <= 1.0))
    return fmt::format("min_visible_fraction: expected in [0, 1], got {}", min_visible_fraction);
  if (!(min_visible_px >= 0.0)) return fmt::format("min_visible_px: expected >= 0, got {}", min_visible_px);
  return "";
}

namespace {

// Further candidate lines of an outline's band are fitted to the edge points farther than this from every line
// found before (px): beyond the line fit's inlier threshold and the blur of one edge.
constexpr double kCandidateApartPx = 2.0;

// Every value the maps depend on, exactly (no packing that two cameras could share).
using IntrinsicsKey = std::array<double, 11>;

struct UndistortMaps {
  IntrinsicsKey key{};
  cv::Mat map_x, map_y;
};

IntrinsicsKey KeyOf(const PinholeIntrinsics& k) {
  return {static_cast<double>(k.width), static_cast<double>(k.height), k.fx, k.fy, k.cx, k.cy,
          k.distortion[0], k.distortion[1], k.distortion[2], k.distortion[3], k.distortion[4]};
}

}  // namespace

cv::Mat UndistortImage(const cv::Mat& image, const PinholeIntrinsics& k) {
  // The maps depend only on the intrinsics: kept for the last few cameras.
  static std::mutex mutex;
  static std::deque<std::shared_ptr<const UndistortMaps>> cache;
  const IntrinsicsKey key = KeyOf(k);
  std::shared_ptr<const UndistortMaps> maps;
  {
    std::lock_guard<std::mutex> lock(mutex);
    for (const auto& m : cache)
      if (m->key == key) maps = m;
  }
  if (!maps) {
    auto m = std::make_shared<UndistortMaps>();
    m->key = key;
    const cv::Matx33d K(k.fx, 0, k.cx, 0, k.fy, k.cy, 0, 0, 1);
    const std::vector<double> D(k.distortion.begin(), k.distortion.end());
    cv::initUndistortRectifyMap(K, D, cv::noArray(), K, cv::Size(k.width, k.height), CV_32FC1, m->map_x, m->map_y);
    maps = m;
    std::lock_guard<std::mutex> lock(mutex);
    cache.push_back(maps);
    if (cache.size() > 8) cache.pop_front();
  }
  cv::Mat out;
  cv::remap(image, out, maps->map_x, maps->map_y, cv::INTER_CUBIC, cv::BORDER_REPLICATE);
  return out;
}

namespace {

// The line rotated by d_angle about its centroid and moved by d_offset along its normal.
Eigen::Vector3d Perturbed(const LineFit& f, double d_angle, double d_offset) {
  const Vec2 n(f.line.x(), f.line.y());
  const double c = std::cos(d_angle), s = std::sin(d_angle);
  const Vec2 n2(c * n.x() - s * n.y(), s * n.x() + c * n.y());
  const Vec2 p = f.centroid_px + d_offset * n;
  return {n2.x(), n2.y(), -n2.dot(p)};
}

// Covariances of the axis from the lines' (angle, offset) uncertainties.
void PropagateAxisCovariance(const Eigen::Matrix3d& Kt, double R, LegObservation* obs) {
  Eigen::Matrix<double, 9, 4> J = Eigen::Matrix<double, 9, 4>::Zero();
  Eigen::Matrix<double, 6, 4> Jh = Eigen::Matrix<double, 6, 4>::Zero();  // [h_1; h_2] against the line parameters
  Eigen::Vector4d sigma(obs->lines[0].sigma_angle_rad, obs->lines[0].sigma_offset_px, obs->lines[1].sigma_angle_rad,
                        obs->lines[1].sigma_offset_px);
  auto planes_of = [&](int param, double step) {
    std::array<Vec3, 2> h;
    for (int i = 0; i < 2; ++i) {
      const double da = param == 2 * i ? step : 0.0, dr = param == 2 * i + 1 ? step : 0.0;
      h[static_cast<size_t>(i)] = (Kt * Perturbed(obs->lines[static_cast<size_t>(i)], da, dr)).normalized();
      // The sign of the measured normal (h_1.M = +R): Kt l is defined up to sign.
      if (h[static_cast<size_t>(i)].dot(obs->h_camera[static_cast<size_t>(i)]) < 0.0) h[static_cast<size_t>(i)] *= -1.0;
    }
    return h;
  };
  auto axis_of = [&](int param, double step) -> std::optional<Eigen::Matrix<double, 9, 1>> {
    const std::array<Vec3, 2> h = planes_of(param, step);
    const auto a = AxisFromOutlines(h[0], h[1], R);
    if (!a || !a->M_ls) return std::nullopt;
    Eigen::Matrix<double, 9, 1> v;
    v << a->u_camera, a->M_svd, *a->M_ls;
    return v;
  };
  for (int k = 0; k < 4; ++k) {
    const double step = std::max(sigma[k], 1e-9);
    const auto plus = axis_of(k, step), minus = axis_of(k, -step);
    if (!plus || !minus) return;
    J.col(k) = (*plus - *minus) / (2.0 * step);
    const std::array<Vec3, 2> hp = planes_of(k, step), hm = planes_of(k, -step);
    Jh.col(k) << (hp[0] - hm[0]) / (2.0 * step), (hp[1] - hm[1]) / (2.0 * step);
  }
  const Eigen::Matrix4d S = sigma.cwiseProduct(sigma).asDiagonal();
  const Eigen::Matrix<double, 9, 9> C = J * S * J.transpose();
  obs->u_m_svd_covariance = C.topLeftCorner<6, 6>();
  obs->m_ls_covariance = C.bottomRightCorner<3, 3>();
  obs->h_covariance = Jh * S * Jh.transpose();
}

// Whether the sample of `clearance` at `along` px of a segment of length `len` is clear (all clear when empty).
bool ClearAt(const std::vector<OutlineSample>& clearance, double along, double len) {
  if (clearance.empty()) return true;
  const double x = along / len * static_cast<double>(clearance.size());
  const auto k = static_cast<size_t>(std::clamp(x, 0.0, static_cast<double>(clearance.size()) - 1.0));
  return clearance[k] == OutlineSample::kClear;
}

double Bilinear(const cv::Mat& img, const Vec2& p) {
  const int u0 = static_cast<int>(std::floor(p.x())), v0 = static_cast<int>(std::floor(p.y()));
  if (u0 < 0 || v0 < 0 || u0 + 1 >= img.cols || v0 + 1 >= img.rows) return std::nan("");
  const double fu = p.x() - u0, fv = p.y() - v0;
  const double a = img.at<float>(v0, u0), b = img.at<float>(v0, u0 + 1), c = img.at<float>(v0 + 1, u0),
               d = img.at<float>(v0 + 1, u0 + 1);
  return (1 - fv) * ((1 - fu) * a + fu * b) + fv * ((1 - fu) * c + fu * d);
}

}  // namespace

double OutlineContrast(const cv::Mat& grey, const PredictedLeg& leg) {
  std::vector<double> d;
  for (size_t i = 0; i < 2; ++i) {
    const Eigen::Vector3d& l = leg.lines_px[i];
    const Vec2 n(l.x(), l.y());
    const Vec2 s0 = leg.segments_px[i][0], s1 = leg.segments_px[i][1];
    const double len = (s1 - s0).norm();
    const Vec2 inside_mid = 0.5 * (leg.segments_px[1 - i][0] + leg.segments_px[1 - i][1]);
    const Vec2 inward = (n.dot(inside_mid) + l.z() >= 0.0 ? 1.0 : -1.0) * n;
    for (double a = 0.5; a < len; a += 1.0) {
      if (!ClearAt(leg.clearance[i], a, len)) continue;
      const Vec2 p = s0 + (a / len) * (s1 - s0);
      const double in = Bilinear(grey, p + 3.0 * inward), out = Bilinear(grey, p - 3.0 * inward);
      if (std::isfinite(in) && std::isfinite(out)) d.push_back(std::abs(in - out));
    }
  }
  if (d.empty()) return 0.0;
  auto mid = d.begin() + static_cast<std::ptrdiff_t>(d.size() / 2);
  std::nth_element(d.begin(), mid, d.end());
  return *mid;
}

// The prediction moved by `shift` px along line 0's normal.
PredictedLeg Shifted(const PredictedLeg& leg, double shift) {
  if (shift == 0.0) return leg;
  PredictedLeg out = leg;
  const Vec2 n0(leg.lines_px[0].x(), leg.lines_px[0].y());
  for (size_t i = 0; i < 2; ++i) {
    Eigen::Vector3d& l = out.lines_px[i];
    l.z() -= shift * Vec2(l.x(), l.y()).dot(n0);  // a point p + shift n0 is on the moved line
    for (Vec2& e : out.segments_px[i]) e += shift * n0;
  }
  return out;
}

// Joint search of both outlines (section "Association" of docs/vision.md): the
// shift delta along line 0's normal, within +-search_px in 0.5 px steps, at
// which the fewer of the two outlines' consistent edge points (within 1.5 px of
// the moved line, gradient within max_angle_deg, at clear samples) is largest.
// Requiring both outlines at the leg's predicted width keeps a single edge
// nearby (another leg, a shadow) from pulling the prediction. 0 when no shift
// gathers min_points / 2 points on each outline; the smallest |delta| of ties.
double FindLegShift(const std::vector<EdgePoint>& edges, const PredictedLeg& leg, const DetectorOptions& o) {
  const double step = 0.5, window = 1.5;
  const int half = static_cast<int>(std::ceil(o.search_px / step));
  const int bins = 2 * half + 1;
  std::array<std::vector<int>, 2> hist{std::vector<int>(static_cast<size_t>(bins), 0), std::vector<int>(static_cast<size_t>(bins), 0)};
  const Vec2 n0(leg.lines_px[0].x(), leg.lines_px[0].y());
  const double cos_max = std::cos(o.max_angle_deg * M_PI / 180.0);
  for (size_t i = 0; i < 2; ++i) {
    const Eigen::Vector3d& l = leg.lines_px[i];
    const Vec2 n(l.x(), l.y());
    const double sign = n.dot(n0) >= 0.0 ? 1.0 : -1.0;
    const Vec2 s0 = leg.segments_px[i][0], s1 = leg.segments_px[i][1];
    const Vec2 dir = (s1 - s0).normalized();
    const double len = (s1 - s0).norm();
    for (const EdgePoint& e : edges) {
      const double dist = l.x() * e.p_px.x() + l.y() * e.p_px.y() + l.z();
      if (std::abs(dist) > o.search_px + window) continue;
      const double along = dir.dot(e.p_px - s0);
      if (along < o.end_margin_px || along > len - o.end_margin_px) continue;
      if (std::abs(e.gradient.dot(n)) < cos_max) continue;
      if (!ClearAt(leg.clearance[i], along, len)) continue;
      const double delta = dist * sign;
      const int lo = static_cast<int>(std::ceil((delta - window) / step)), hi = static_cast<int>(std::floor((delta + window) / step));
      for (int b = std::max(lo, -half); b <= std::min(hi, half); ++b) ++hist[i][static_cast<size_t>(b + half)];
    }
  }
  int best = -1;
  double best_shift = 0.0;
  for (int b = 0; b < bins; ++b) {
    const int score = std::min(hist[0][static_cast<size_t>(b)], hist[1][static_cast<size_t>(b)]);
    const double shift = (b - half) * step;
    if (score > best || (score == best && std::abs(shift) < std::abs(best_shift))) {
      best = score;
      best_shift = shift;
    }
  }
  return 2 * best >= o.min_points ? best_shift : 0.0;
}

cv::Mat EdgeSearchRegion(cv::Size size, const PinholeIntrinsics& k, const std::vector<PredictedLeg>& legs,
                         const DetectorOptions& o) {
  cv::Mat region(size, CV_8U, cv::Scalar(0));
  const double half_width = o.search_px + std::max(o.band_px, 1.5) + 4.0, beyond_ends = 4.0;
  constexpr int kShift = 4;  // fixed-point bits of the polygons' vertices
  auto to_image = [&](const Vec2& ideal) -> cv::Point {
    Vec2 p = ideal;
    if (k.has_distortion()) p = k.Project(Vec3((ideal.x() - k.cx) / k.fx, (ideal.y() - k.cy) / k.fy, 1.0));
    return {static_cast<int>(std::lround(p.x() * (1 << kShift))), static_cast<int>(std::lround(p.y() * (1 << kShift)))};
  };
  for (const PredictedLeg& leg : legs) {
    for (size_t i = 0; i < 2; ++i) {
      const Vec2 s0 = leg.segments_px[i][0], s1 = leg.segments_px[i][1];
      const double len = (s1 - s0).norm();
      if (!(len > 0.0) || !std::isfinite(len)) continue;
      const Vec2 dir = (s1 - s0) / len, n(-dir.y(), dir.x());
      const Vec2 a = s0 - beyond_ends * dir, b = s1 + beyond_ends * dir;
      const int pieces = k.has_distortion() ? std::max(1, static_cast<int>(std::ceil((len + 2 * beyond_ends) / 16.0))) : 1;
      for (int p = 0; p < pieces; ++p) {
        const Vec2 c0 = a + (b - a) * (static_cast<double>(p) / pieces), c1 = a + (b - a) * (static_cast<double>(p + 1) / pieces);
        const cv::Point quad[4] = {to_image(c0 + half_width * n), to_image(c1 + half_width * n),
                                   to_image(c1 - half_width * n), to_image(c0 - half_width * n)};
        cv::fillConvexPoly(region, quad, 4, cv::Scalar(255), cv::LINE_8, kShift);
      }
    }
  }
  return region;
}

std::vector<LegObservation> DetectLegs(const cv::Mat& image, const PinholeIntrinsics& k,
                                       const std::vector<PredictedLeg>& legs, double radius_m,
                                       const DetectorOptions& o) {
  const std::string invalid = o.Validate();
  if (!invalid.empty()) throw InputError("detector options: " + invalid);
  EdgeOptions edge_options = o.edges;
  edge_options.subpixel = o.kind != DetectorKind::kPixelLeastSquares;
  LineFitOptions fit_options = o.fit;
  fit_options.least_squares = o.kind == DetectorKind::kPixelLeastSquares;
  fit_options.robust = o.kind != DetectorKind::kPixelLeastSquares;
  // Grey levels as float once, for the edge pass and the step fit.
  cv::Mat image32f;
  if (image.type() == CV_32F) image32f = image;  // read only
  else image.convertTo(image32f, CV_32F);
  EdgeStats edge_stats;
  std::vector<EdgePoint> edges = DetectEdges(image32f, edge_options, &edge_stats,
                                             o.full_frame_edges ? cv::Mat() : EdgeSearchRegion(image.size(), k, legs, o));
  if (k.has_distortion() && !edges.empty()) {
    // Lines are straight in the ideal pinhole image: undistort the edge points.
    std::vector<cv::Point2f> distorted, ideal;
    for (const EdgePoint& e : edges) distorted.emplace_back(static_cast<float>(e.p_px.x()), static_cast<float>(e.p_px.y()));
    const cv::Matx33d K(k.fx, 0, k.cx, 0, k.fy, k.cy, 0, 0, 1);
    const std::vector<double> D(k.distortion.begin(), k.distortion.end());
    cv::undistortPoints(distorted, ideal, K, D, cv::noArray(), K,
                        cv::TermCriteria(cv::TermCriteria::COUNT | cv::TermCriteria::EPS, 50, 1e-12));
    for (size_t i = 0; i < edges.size(); ++i) edges[i].p_px = Vec2(ideal[i].x, ideal[i].y);
  }
  const double cos_max = std::cos(o.max_angle_deg * M_PI / 180.0);
  // The step fit samples intensities along the ideal (pinhole) lines: with
  // distortion, in the image undistorted to the same K.
  const bool refine = o.kind == DetectorKind::kModelStep;
  cv::Mat grey;  // undistorted when needed, made on the first use
  auto ideal_grey = [&]() -> const cv::Mat& {
    if (grey.empty()) {
      grey = image32f;
      if (k.has_distortion()) grey = UndistortImage(grey, k);
    }
    return grey;
  };
  const Eigen::Matrix3d Kt = k.K().transpose();
  // RANSAC's seed for outline i of a leg: the same whichever fit asks.
  auto line_fit_options = [&](const PredictedLeg& leg, size_t i) {
    LineFitOptions f = fit_options;
    f.seed = o.fit.seed * 131 + static_cast<std::uint64_t>(leg.index * 2) + i;
    return f;
  };
  // The leg's inside: the other outline's middle (for the square-root ramp's side and the orientation).
  auto inside_of = [](const PredictedLeg& leg, size_t i) {
    return Vec2(0.5 * (leg.segments_px[1 - i][0] + leg.segments_px[1 - i][1]));
  };
  // Outline i refined by the step fit (step_fit.h) from `initial` over its measured stretch and clear samples.
  auto refine_line = [&](const PredictedLeg& leg, size_t i, const Eigen::Vector3d& initial,
                         const StepFitOptions& step_options, const StepFit* warm_start = nullptr) {
    const Vec2 s0 = leg.segments_px[i][0], s1 = leg.segments_px[i][1];
    const Vec2 dir = (s1 - s0).normalized();
    const double len = (s1 - s0).norm();
    const Vec2 from = s0 + o.end_margin_px * dir, to = s1 - o.end_margin_px * dir;
    const auto& clearance = leg.clearance[i];
    const auto usable = [&](const Vec2& p) { return ClearAt(clearance, dir.dot(p - s0), len); };
    const Vec2 inside = inside_of(leg, i);
    const int leg_side = initial.x() * inside.x() + initial.y() * inside.y() + initial.z() > 0.0 ? 1 : -1;
    return RefineLineByStepFit(ideal_grey(), initial, from, to, step_options,
                               clearance.empty() ? std::function<bool(const Vec2&)>() : usable, leg_side, warm_start);
  };
  // What the profiles' model does not explain (their residual beyond the image noise), as an offset:
  // misfit / edge slope, with the slope 2|a| phi(0) / s of the fitted blurred step.
  auto add_model_error = [&](const StepFit& step, LineFit* f) {
    const double noise = edge_stats.image_noise;
    const double misfit = std::sqrt(std::max(0.0, step.rms_grey * step.rms_grey - noise * noise));
    const double slope = step.jump_grey * 0.3989422804014327 / std::max(step.blur_px, 0.3);
    if (o.model_error_scale > 0.0 && slope > 0.0) {
      f->sigma_offset_px = std::hypot(f->sigma_offset_px, o.model_error_scale * misfit / slope);
      f->covariance(1, 1) = f->sigma_offset_px * f->sigma_offset_px;
    }
  };
  // The model error as the step fit's dependence on its window (DetectorOptions::reach_error_scale): outline i
  // fitted again from the same start with the profiles reaching 1 px less into the leg, the largest distance
  // between the two fits' lines at the measured stretch's ends and middle added to its sigma_offset_px.
  StepFitOptions other_reach = o.step;
  const double reach_px = o.step.inside_half_width_px > 0.0 ? o.step.inside_half_width_px : o.step.half_width_px;
  other_reach.inside_half_width_px = reach_px >= 2.0 ? reach_px - 1.0 : std::min(reach_px + 1.0, o.step.half_width_px);
  other_reach.tolerance_px = std::max(o.step.tolerance_px, 3e-3);  // an uncertainty: 0.003 px is close enough
  // `first` is the step fit from `start` that gave f's line (the second fit starts at its solution).
  auto add_reach_error = [&](const PredictedLeg& leg, size_t i, const Eigen::Vector3d& start, const StepFit& first,
                             LineFit* f) {
    if (o.reach_error_scale <= 0.0) return;
    const auto other = refine_line(leg, i, start, other_reach, &first);
    if (!other) return;
    const Vec2 s0 = leg.segments_px[i][0], s1 = leg.segments_px[i][1];
    const Vec2 dir = (s1 - s0).normalized();
    const Vec2 from = s0 + o.end_margin_px * dir, to = s1 - o.end_margin_px * dir;
    const Eigen::Vector3d& l0 = f->line;      // the step fit's, not yet oriented: as `start`
    const Eigen::Vector3d& l1 = other->line;  // the same orientation (step_fit.h), both (a, b) unit
    double moved = 0.0;
    for (const Vec2& q : {from, to, Vec2(0.5 * (from + to))})
      moved = std::max(moved, std::abs((l1.x() - l0.x()) * q.x() + (l1.y() - l0.y()) * q.y() + (l1.z() - l0.z())));
    // A line that moved by more than the window did has gone to another edge: the window's change, 1 px, at most.
    moved = std::min(moved, std::abs(other_reach.inside_half_width_px - reach_px));
    f->sigma_offset_px = std::hypot(f->sigma_offset_px, o.reach_error_scale * moved);
    f->covariance(1, 1) = f->sigma_offset_px * f->sigma_offset_px;
  };
  // Orientation: the other outline (the leg's inside) on the side the prediction puts it.
  auto orient = [&](const PredictedLeg& leg, size_t i, LineFit* f) {
    const Vec2 inside = inside_of(leg, i);
    const Eigen::Vector3d& pred = leg.lines_px[i];
    const double pred_side = pred.x() * inside.x() + pred.y() * inside.y() + pred.z();
    const double fit_side = f->line.x() * inside.x() + f->line.y() * inside.y() + f->line.z();
    if (pred_side * fit_side < 0.0) f->line = -f->line;
  };
  // A robust fit made final: refined by the step fit (when on), its model error added, oriented.
  auto refine_and_orient = [&](const PredictedLeg& leg, size_t i, LineFit* f) {
    if (refine)
      if (const auto step = refine_line(leg, i, f->line, o.step)) {
        const Eigen::Vector3d start = f->line;
        f->line = step->line;
        add_model_error(*step, f);
        add_reach_error(leg, i, start, *step, f);
      }
    orient(leg, i, f);
  };
  std::vector<LegObservation> out;
  for (const PredictedLeg& predicted_leg : legs) {
    LegObservation obs;
    obs.index = predicted_leg.index;
    // The prediction moved to where the edges say the leg is (the a priori model can be off by more than the band).
    obs.shift_px = o.search_px > 0.0 ? FindLegShift(edges, predicted_leg, o) : 0.0;
    const PredictedLeg leg = Shifted(predicted_leg, obs.shift_px);
    bool ok = true;
    auto miss = [&](LegStatus status, LegMissReason reason) {
      obs.status = status;
      obs.reason = reason;
      ok = false;
    };
    // Predicted clearance first: a line mostly hidden or crowded is not measured at all.
    for (size_t i = 0; i < 2 && ok; ++i) {
      const auto& c = leg.clearance[i];
      if (c.empty()) continue;
      const double n = static_cast<double>(c.size());
      const double clear = static_cast<double>(std::count(c.begin(), c.end(), OutlineSample::kClear)) / n;
      const double visible = 1.0 - static_cast<double>(std::count(c.begin(), c.end(), OutlineSample::kHidden)) / n;
      const double len = (leg.segments_px[i][1] - leg.segments_px[i][0]).norm();
      if (visible < o.min_visible_fraction || visible * len < o.min_visible_px)
        miss(LegStatus::kOccluded, LegMissReason::kOcclusion);
      else if (clear < o.min_clear_fraction)
        miss(LegStatus::kNotFound, LegMissReason::kClutter);
    }
    for (size_t i = 0; i < 2 && ok; ++i) {
      const Eigen::Vector3d& pred = leg.lines_px[i];
      const Vec2 n(pred.x(), pred.y());
      const Vec2 s0 = leg.segments_px[i][0], s1 = leg.segments_px[i][1];
      const Vec2 dir = (s1 - s0).normalized();
      const double len = (s1 - s0).norm();
      std::vector<Vec2> points;
      int crowded_out = 0;  // points left out because the prediction says the outline is crowded there
      for (const EdgePoint& e : edges) {
        const double dist = pred.x() * e.p_px.x() + pred.y() * e.p_px.y() + pred.z();
        if (std::abs(dist) > o.band_px) continue;
        const double along = dir.dot(e.p_px - s0);
        if (along < o.end_margin_px || along > len - o.end_margin_px) continue;
        if (std::abs(e.gradient.dot(n)) < cos_max) continue;
        if (!ClearAt(leg.clearance[i], along, len)) {
          ++crowded_out;
          continue;
        }
        points.push_back(e.p_px);
      }
      if (static_cast<int>(points.size()) < o.min_points && static_cast<int>(points.size()) + crowded_out >= o.min_points) {
        miss(LegStatus::kNotFound, LegMissReason::kClutter);
        break;
      }
      if (static_cast<int>(points.size()) < o.min_points) {
        obs.contrast_grey = OutlineContrast(ideal_grey(), leg);
        obs.image_noise_grey = edge_stats.image_noise;
        miss(LegStatus::kNotFound,
             obs.contrast_grey < 5.0 * edge_stats.image_noise ? LegMissReason::kContrast : LegMissReason::kEdges);
        break;
      }
      const auto fit = FitLine(points, line_fit_options(leg, i));
      if (!fit || fit->points < o.min_points) {
        miss(LegStatus::kNotFound, LegMissReason::kFit);
        break;
      }
      LineFit f = *fit;
      refine_and_orient(leg, i, &f);
      obs.lines[i] = f;
      obs.edge_points[i] = std::move(points);
      obs.h_camera[i] = (Kt * f.line).normalized();
    }
    if (ok && o.max_width_error_px > 0.0) {
      // The leg's apparent width is well predicted (its radius is known, its depth roughly): an outline fitted to
      // another edge in the band (a leg behind, a shadow, the shading inside a leg lit from one side) makes the
      // pair too wide or too narrow.
      auto width = [](const Eigen::Vector3d& l0, const Eigen::Vector3d& l1, const Vec2& p) {
        return std::abs(l0.x() * p.x() + l0.y() * p.y() + l0.z()) + std::abs(l1.x() * p.x() + l1.y() * p.y() + l1.z());
      };
      // Checked at both ends of the measured stretch and at its middle: a line pulled at one end keeps the
      // right width at the middle. Without a model (o.model_free) at the middle alone: there the prediction
      // is the image's own coarse pair of lines, less precise at its ends than the fit.
      const Vec2 end0 = 0.5 * (leg.segments_px[0][0] + leg.segments_px[1][0]);
      const Vec2 end1 = 0.5 * (leg.segments_px[0][1] + leg.segments_px[1][1]);
      const double len = (end1 - end0).norm();
      std::vector<double> where = {0.5};  // fractions of the way from end0 to end1
      if (!o.model_free && len > 2.0 * o.end_margin_px) where = {o.end_margin_px / len, 0.5, 1.0 - o.end_margin_px / len};
      // The largest |measured - predicted| width over the checked places (px).
      auto width_error = [&](const Eigen::Vector3d& l0, const Eigen::Vector3d& l1) {
        double worst = 0.0;
        for (const double t : where) {
          const Vec2 p = end0 + t * (end1 - end0);
          worst = std::max(worst, std::abs(width(l0, l1, p) - width(leg.lines_px[0], leg.lines_px[1], p)));
        }
        return worst;
      };
      auto width_consistent = [&](const Eigen::Vector3d& l0, const Eigen::Vector3d& l1) {
        return width_error(l0, l1) <= o.max_width_error_px;
      };
      bool consistent = width_consistent(obs.lines[0].line, obs.lines[1].line);
      if (!consistent && o.edge_candidates > 1 && !o.model_free) {
        // One outline is on another edge of its band: the outline beside a highlight or a shading edge inside
        // the leg, or beside a shadow or a floor edge. The band's other lines are robust fits of its points
        // farther than kCandidateApartPx from every line found before, kept when min_points support them, they
        // stay inside the band over the whole measured stretch (a line of edges that only crosses the band, such
        // as a neighbouring leg's, leaves it) and the refinement, as the first fit's, moves them by at most
        // half kCandidateApartPx at either end (farther, it went to another edge: the step fit's profiles
        // reach 4 px across). Of the pairs with one line replaced, the one whose width is closest to the
        // prediction's, if within max_width_error_px, is measured.
        std::array<std::vector<LineFit>, 2> refined;  // [i][0]: the first fit, then the kept candidates
        std::array<std::vector<std::vector<Vec2>>, 2> refined_points;  // their band points ([i][0] unused)
        for (size_t i = 0; i < 2; ++i) {
          refined[i].push_back(obs.lines[i]);
          refined_points[i].emplace_back();
          const Vec2 s0 = leg.segments_px[i][0], s1 = leg.segments_px[i][1];
          const Vec2 dir = (s1 - s0).normalized();
          const Vec2 n(leg.lines_px[i].x(), leg.lines_px[i].y());
          const Vec2 from = s0 + o.end_margin_px * dir, to = s1 - o.end_margin_px * dir;
          // Signed distance of p from line l (its normal a unit vector).
          const auto dist = [](const Eigen::Vector3d& l, const Vec2& p) { return l.x() * p.x() + l.y() * p.y() + l.z(); };
          std::vector<Eigen::Vector3d> found = {obs.lines[i].line};
          for (int c = 1; c < o.edge_candidates; ++c) {
            std::vector<Vec2> rest;
            for (const Vec2& p : obs.edge_points[i])
              if (std::all_of(found.begin(), found.end(), [&](const Eigen::Vector3d& l) { return std::abs(dist(l, p)) > kCandidateApartPx; }))
                rest.push_back(p);
            if (static_cast<int>(rest.size()) < o.min_points) break;
            const auto other = FitLine(rest, line_fit_options(leg, i));
            if (!other || other->points < o.min_points) break;
            found.push_back(other->line);
            const Eigen::Vector3d& l = other->line;
            bool keep = true;
            for (const Vec2& end : {from, to}) {
              // How far from the prediction, along its normal n, the line passes at this end.
              const double t = -dist(l, end) / (l.x() * n.x() + l.y() * n.y());
              keep = keep && std::isfinite(t) && std::abs(t) <= o.band_px;
            }
            if (!keep) continue;
            LineFit f = *other;
            if (refine)
              if (const auto step = refine_line(leg, i, l, o.step)) {
                for (const Vec2& end : {from, to}) {
                  const Vec2 q = end - dist(l, end) * Vec2(l.x(), l.y());  // on the unrefined line
                  keep = keep && std::abs(dist(step->line, q)) <= 0.5 * kCandidateApartPx;
                }
                f.line = step->line;
                add_model_error(*step, &f);
                if (keep) add_reach_error(leg, i, l, *step, &f);
              }
            if (!keep) continue;
            orient(leg, i, &f);
            refined[i].push_back(f);
            refined_points[i].push_back(std::move(rest));
          }
        }
        size_t best0 = 0, best1 = 0;
        double best_error = o.max_width_error_px;
        for (size_t c0 = 0; c0 < refined[0].size(); ++c0)
          for (size_t c1 = 0; c1 < refined[1].size(); ++c1) {
            // One line replaced, the other the first fit: when both first fits are off, a pair of two other
            // edges of about the predicted width is as likely a neighbouring leg's, or a leg's behind, as this
            // one's (suite scene 1: both lines 4 px off, on the leg behind).
            if ((c0 == 0) == (c1 == 0)) continue;
            const double e = width_error(refined[0][c0].line, refined[1][c1].line);
            if (e <= best_error) {
              best0 = c0;
              best1 = c1;
              best_error = e;
            }
          }
        const std::array<size_t, 2> best = {best0, best1};
        if (best0 != 0 || best1 != 0) {
          for (size_t i = 0; i < 2; ++i)
            if (best[i] != 0) {
              obs.lines[i] = refined[i][best[i]];
              obs.edge_points[i] = std::move(refined_points[i][best[i]]);
              obs.h_camera[i] = (Kt * obs.lines[i].line).normalized();
            }
          consistent = true;
        }
      }
      if (!consistent && o.pair_width_px > 0.0 && !o.model_free) {
        // The band points paired across the leg (DetectorOptions::pair_width_px): each point's place along the
        // leg (from end0 towards end1) and across it (signed distance from outline 0's prediction), and a point
        // kept when the other band has one within 1 px along, on outline 1's side of it, at the predicted width
        // within pair_width_px.
        const Vec2 axis = (end1 - end0) / len;
        const Vec2 n0(leg.lines_px[0].x(), leg.lines_px[0].y());
        const Vec2 mid1 = 0.5 * (leg.segments_px[1][0] + leg.segments_px[1][1]);
        const double side = n0.dot(mid1) + leg.lines_px[0].z() >= 0.0 ? 1.0 : -1.0;  // where outline 1 lies
        std::array<std::vector<Vec2>, 2> place;  // (along, across) of each band point
        for (size_t i = 0; i < 2; ++i)
          for (const Vec2& p : obs.edge_points[i]) place[i].emplace_back(axis.dot(p - end0), n0.dot(p) + leg.lines_px[0].z());
        std::vector<size_t> by_along(place[1].size());  // outline 1's points sorted along the leg
        for (size_t q = 0; q < by_along.size(); ++q) by_along[q] = q;
        std::sort(by_along.begin(), by_along.end(), [&](size_t a, size_t b) { return place[1][a].x() < place[1][b].x(); });
        std::array<std::vector<char>, 2> paired{std::vector<char>(place[0].size(), 0), std::vector<char>(place[1].size(), 0)};
        for (size_t q = 0; q < place[0].size(); ++q) {
          const Vec2& p0 = place[0][q];
          const double predicted = width(leg.lines_px[0], leg.lines_px[1], end0 + std::clamp(p0.x(), 0.0, len) * axis);
          auto it = std::lower_bound(by_along.begin(), by_along.end(), p0.x() - 1.0,
                                     [&](size_t m, double along) { return place[1][m].x() < along; });
          for (; it != by_along.end() && place[1][*it].x() <= p0.x() + 1.0; ++it)
            if (std::abs(side * (place[1][*it].y() - p0.y()) - predicted) <= o.pair_width_px) paired[0][q] = paired[1][*it] = 1;
        }
        std::array<LineFit, 2> lines;
        std::array<std::vector<Vec2>, 2> kept;
        bool fitted = true;
        for (size_t i = 0; i < 2 && fitted; ++i) {
          for (size_t q = 0; q < place[i].size(); ++q)
            if (paired[i][q]) kept[i].push_back(obs.edge_points[i][q]);
          const auto fit = static_cast<int>(kept[i].size()) >= o.min_points ? FitLine(kept[i], line_fit_options(leg, i))
                                                                             : std::nullopt;
          fitted = fit && fit->points >= o.min_points;
          if (!fitted) break;
          lines[i] = *fit;
          refine_and_orient(leg, i, &lines[i]);
        }
        if (fitted && width_consistent(lines[0].line, lines[1].line)) {
          for (size_t i = 0; i < 2; ++i) {
            obs.lines[i] = lines[i];
            obs.edge_points[i] = std::move(kept[i]);
            obs.h_camera[i] = (Kt * obs.lines[i].line).normalized();
          }
          consistent = true;
        }
      }
      if (!consistent && refine && o.width_rescue && !o.model_free) {
        // One outline locked onto another edge (a shadow, a leg behind, the shading inside a leg lit from one
        // side). The outline that moved farther from its prediction (at the middle or either end of the
        // stretch) is the suspect: the a priori model is off by about as much for both outlines, an outline on
        // another edge by more. It is refitted by the step fit alone, started where the other, measured outline
        // puts it (its prediction moved as the other outline moved from its own), and kept when the step is
        // there (its height at least 5x the image noise), the step model explains the profiles (residual RMS
        // at most 2x the noise), the band's edge points support it as they must a first fit (min_points of
        // them within 1 px: a refit placed by a wrong other outline lands on the floor's texture or the
        // leg's shading, where few edge points line up) and the pair then has the predicted width.
        // Refitting either outline instead finds more legs on the generalisation suite but keeps some whose
        // *other* outline was the wrong one (a highlight's edge inside the leg, 4-6 px off): docs/vision.md.
        auto moved_from_prediction = [&](size_t i) {
          double worst = 0.0;
          for (const double t : where) {
            const Vec2 p = end0 + t * (end1 - end0);
            const Vec2 ni(leg.lines_px[i].x(), leg.lines_px[i].y());
            const Vec2 q = p - (ni.dot(p) + leg.lines_px[i].z()) * ni;  // on outline i's prediction
            worst = std::max(worst, std::abs(obs.lines[i].line.dot(Eigen::Vector3d(q.x(), q.y(), 1.0))));
          }
          return worst;
        };
        const size_t j = moved_from_prediction(0) >= moved_from_prediction(1) ? 0 : 1;  // the suspect
        const size_t i = 1 - j;
        const Eigen::Vector3d& Pi = leg.lines_px[i];
        const Eigen::Vector3d& Li = obs.lines[i].line;  // oriented as Pi (the inside on the same side)
        const Vec2 ni(Pi.x(), Pi.y());
        std::array<Vec2, 2> moved;
        for (size_t e = 0; e < 2; ++e) {
          const Vec2 p = leg.segments_px[j][e];
          const Vec2 q = p - (ni.dot(p) + Pi.z()) * ni;  // the foot on outline i's prediction
          moved[e] = p - (Li.x() * q.x() + Li.y() * q.y() + Li.z()) * ni;
        }
        const Vec2 t = (moved[1] - moved[0]).normalized();
        Vec2 nj(-t.y(), t.x());
        if (nj.dot(Vec2(leg.lines_px[j].x(), leg.lines_px[j].y())) < 0.0) nj = -nj;
        const Eigen::Vector3d initial(nj.x(), nj.y(), -nj.dot(moved[0]));
        const auto step = refine_line(leg, j, initial, o.step);
        const double noise = edge_stats.image_noise;
        if (step && step->jump_grey >= 5.0 * noise && step->rms_grey <= 2.0 * noise) {
          // The band's edge points on the refitted line: its support, and its uncertainty as every outline's,
          // from their scatter (line_fit.h) and the step model's misfit.
          std::vector<Vec2> on_line;
          for (const Vec2& e : obs.edge_points[j])
            if (std::abs(step->line.x() * e.x() + step->line.y() * e.y() + step->line.z()) <= 1.0) on_line.push_back(e);
          const auto scatter = static_cast<int>(on_line.size()) >= o.min_points
                                   ? FitLine(on_line, line_fit_options(leg, j)) : std::nullopt;
          if (scatter && scatter->points >= o.min_points) {
            LineFit f = *scatter;
            f.line = step->line;
            const Vec2 n(f.line.x(), f.line.y());
            f.centroid_px -= (n.dot(f.centroid_px) + f.line.z()) * n;  // onto the refitted line
            add_model_error(*step, &f);
            add_reach_error(leg, j, initial, *step, &f);
            orient(leg, j, &f);
            if (width_consistent(j == 0 ? f.line : obs.lines[0].line, j == 1 ? f.line : obs.lines[1].line)) {
              obs.lines[j] = f;
              obs.edge_points[j] = std::move(on_line);
              obs.h_camera[j] = (Kt * f.line).normalized();
              consistent = true;
            }
          }
        }
      }
      if (!consistent) miss(LegStatus::kInconsistentWidth, LegMissReason::kWidth);
    }
    if (ok) {
      obs.axis = AxisFromOutlines(obs.h_camera[0], obs.h_camera[1], radius_m);
      obs.status = obs.axis ? LegStatus::kOk : LegStatus::kNotFound;
      obs.reason = obs.axis ? LegMissReason::kNone : LegMissReason::kAxis;
      if (obs.axis) PropagateAxisCovariance(Kt, radius_m, &obs);
    }
    out.push_back(obs);
  }
  return out;
}

}  // namespace sgcal
