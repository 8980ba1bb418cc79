// Leg outlines detected on flat renders, against the analytic truth.
#include "vision/leg_detector.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <map>
#include <tuple>

#include <gtest/gtest.h>

#include "render/distortion.h"
#include "render/ground_truth.h"
#include "render/renderer.h"
#include "render/sensor_model.h"
#include "scenes/kinematics.h"
#include "scenes/outline_visibility.h"
#include "scenes/random_scene.h"
#include "vision/prediction.h"
#include "tests/test_util.h"

namespace sgcal {
namespace {

struct Stats {
  int lines = 0, legs = 0;
  double offset2 = 0, angle2 = 0, worst_offset = 0, axis_angle2 = 0, m_svd2 = 0;
};

// At the renderer's default settings (one pass, exact coverage of the legs' silhouettes).
TEST(LegDetectorTest, FlatRendersGiveTheAnalyticOutlines) {
  const Scene scene = DefaultScene();
  RenderOptions ro;
  ro.shading = Shading::kFlat;
  Renderer renderer(ro);
  PosePlan plan = scene.pose_plan;
  plan.count = 3;
  const std::vector<Iso3> poses = ResolvePosePlan(scene.platform, plan, 5);
  Stats stats[3];
  for (size_t c = 0; c < scene.cameras.size(); ++c) {
    const Camera& cam = scene.cameras[c];
    for (size_t k = 0; k < poses.size(); ++k) {
      const RenderedImage img = renderer.Render(scene, cam, cam.intrinsics, poses[k]);
      const cv::Mat image(img.height, img.width, CV_32F, const_cast<float*>(img.value.data()));
      cv::Mat grey;
      image.convertTo(grey, CV_32F, 255.0);  // grey levels 0..255
      const FrameTruth truth = ComputeFrameTruth(scene, static_cast<int>(c), static_cast<int>(k), 0, poses[k],
                                                 InverseKinematics(scene.platform, poses[k]).encoder_m);
      std::vector<PredictedLeg> predicted;
      for (int leg : cam.observed_legs) {
        const LegTruth& t = truth.legs[static_cast<size_t>(leg - 1)];
        if (!t.in_view) continue;
        predicted.push_back({leg, t.image.lines_px, t.image.segments_px, {}});
      }
      for (int d = 0; d < 3; ++d) {
        DetectorOptions o;
        o.kind = d == 0 ? DetectorKind::kPixelLeastSquares : d == 1 ? DetectorKind::kDevernayTls : DetectorKind::kModelStep;
        for (const LegObservation& obs : DetectLegs(grey, cam.intrinsics, predicted, scene.platform.leg().radius_m, o)) {
          ASSERT_EQ(obs.status, LegStatus::kOk) << "camera " << c << " pose " << k << " leg " << obs.index;
          const LegTruth& t = truth.legs[static_cast<size_t>(obs.index - 1)];
          for (size_t i = 0; i < 2; ++i) {
            const auto& l = obs.lines[i].line;
            const auto& lt = t.image.lines_px[i];
            EXPECT_GT(l.head<2>().dot(lt.head<2>()), 0.0);  // oriented as the truth
            const Vec2 mid = 0.5 * (t.image.segments_px[i][0] + t.image.segments_px[i][1]);
            const double offset = l.x() * mid.x() + l.y() * mid.y() + l.z();
            const double angle = std::asin(std::clamp(l.x() * lt.y() - l.y() * lt.x(), -1.0, 1.0));
            Stats& s = stats[d];
            ++s.lines;
            s.offset2 += offset * offset;
            s.angle2 += angle * angle;
            s.worst_offset = std::max(s.worst_offset, std::abs(offset));
          }
          ASSERT_TRUE(obs.axis.has_value());
          stats[d].axis_angle2 += std::pow(std::acos(std::clamp(obs.axis->u_camera.dot(t.u_camera), -1.0, 1.0)), 2);
          const Vec3 closest = t.A_camera - t.A_camera.dot(t.u_camera) * t.u_camera;
          stats[d].m_svd2 += (obs.axis->M_svd - closest).squaredNorm();
          ++stats[d].legs;
        }
      }
    }
  }
  for (int d = 0; d < 3; ++d) {
    const Stats& s = stats[d];
    std::printf("[ figures  ] %s on flat renders: %d lines, offset RMS %.4f px (worst %.4f), angle RMS %.2e rad; "
                "%d axes: direction RMS %.2e rad, M_svd RMS %.3f mm\n",
                d == 0 ? "baseline" : d == 1 ? "devernay" : "model", s.lines, std::sqrt(s.offset2 / s.lines), s.worst_offset,
                std::sqrt(s.angle2 / s.lines), s.legs, std::sqrt(s.axis_angle2 / s.legs),
                1e3 * std::sqrt(s.m_svd2 / s.legs));
  }
  EXPECT_GE(stats[1].lines, 60);
  // Issue target: every fully visible outline within 0.01 px of the analytic line (the
  // renderer itself is exact to 0.002 px on a line's mean at 64 samples/px).
  EXPECT_LT(stats[1].worst_offset, 0.01);
  // The blurred-step refinement does not reach that target on flat renders (worst 0.0169 px
  // measured with its two-sided shading ramps, which photoreal legs need: an erf profile is not
  // the box-filtered ramp of a flat render); this guards what it does reach.
  EXPECT_LT(stats[2].worst_offset, 0.02);
  EXPECT_LT(std::sqrt(stats[1].angle2 / stats[1].lines), 2e-5);
  // Sub-pixel edges must beat pixel edges clearly on the same images.
  EXPECT_LT(std::sqrt(stats[1].offset2 / stats[1].lines), 0.5 * std::sqrt(stats[0].offset2 / stats[0].lines));
}

}  // namespace
}  // namespace sgcal

namespace sgcal {
namespace {

// The propagated axis covariance against the scatter of repeated noisy shots.
TEST(LegDetectorTest, PredictedAxisUncertaintyMatchesTheShotToShotScatter) {
  const Scene scene = DefaultScene();
  RenderOptions ro;
  ro.shading = Shading::kFlat;
  ro.samples_per_pixel = 16;
  Renderer renderer(ro);
  const Camera& cam = scene.cameras[0];
  const Iso3& home = scene.platform.T_base_effector_home();
  const RenderedImage img = renderer.Render(scene, cam, cam.intrinsics, home);
  const FrameTruth truth = ComputeFrameTruth(scene, 0, 0, 0, home, InverseKinematics(scene.platform, home).encoder_m);
  std::vector<PredictedLeg> predicted;
  for (int leg : cam.observed_legs) {
    const LegTruth& t = truth.legs[static_cast<size_t>(leg - 1)];
    predicted.push_back({leg, t.image.lines_px, t.image.segments_px, {}});
  }
  const int shots = 24;
  std::map<int, std::vector<double>> z_ls, u_x;
  std::map<int, double> predicted_z, predicted_u;
  Rng rng(9, 0);
  for (int s = 0; s < shots; ++s) {
    cv::Mat grey(img.height, img.width, CV_32F);
    for (int i = 0; i < img.width * img.height; ++i)
      grey.at<float>(i / img.width, i % img.width) =
          static_cast<float>(40.0 + 160.0 * static_cast<double>(img.value[static_cast<size_t>(i)]) + 3.0 * rng.Normal());
    for (const LegObservation& o : DetectLegs(grey, cam.intrinsics, predicted, scene.platform.leg().radius_m, {})) {
      ASSERT_EQ(o.status, LegStatus::kOk);
      ASSERT_TRUE(o.axis->M_ls.has_value());
      z_ls[o.index].push_back(o.axis->M_ls->z());
      u_x[o.index].push_back(o.axis->u_camera.x());
      predicted_z[o.index] += std::sqrt(o.m_ls_covariance(2, 2)) / shots;
      predicted_u[o.index] += std::sqrt(o.u_m_svd_covariance(0, 0)) / shots;
      // The planes' covariance (what calibration whitens with) and the axis's are the same first-order
      // propagation: Cov u from Cov [h1; h2] through u = h1 x h2 / |h1 x h2| (eq. 4) gives u's back.
      Eigen::Matrix<double, 3, 6> Ju;
      for (int k = 0; k < 6; ++k) {
        std::array<Vec3, 2> hp = {o.h_camera[0], o.h_camera[1]}, hm = hp;
        const double step = 1e-7;
        hp[static_cast<size_t>(k / 3)][k % 3] += step;
        hm[static_cast<size_t>(k / 3)][k % 3] -= step;
        Vec3 up = hp[0].cross(hp[1]).normalized(), um = hm[0].cross(hm[1]).normalized();
        if (up.dot(o.axis->u_camera) < 0) up = -up;
        if (um.dot(o.axis->u_camera) < 0) um = -um;
        Ju.col(k) = (up - um) / (2 * step);
      }
      const Eigen::Matrix3d Cu = Ju * o.h_covariance * Ju.transpose(), Cu_axis = o.u_m_svd_covariance.topLeftCorner<3, 3>();
      EXPECT_NEAR(Cu.trace() / Cu_axis.trace(), 1.0, 1e-3) << "leg " << o.index;
    }
  }
  auto stdev = [](const std::vector<double>& v) {
    double m = 0, s2 = 0;
    for (double x : v) m += x;
    m /= static_cast<double>(v.size());
    for (double x : v) s2 += (x - m) * (x - m);
    return std::sqrt(s2 / static_cast<double>(v.size() - 1));
  };
  for (const auto& [leg, v] : z_ls) {
    const double rz = stdev(v) / predicted_z[leg], ru = stdev(u_x[leg]) / predicted_u[leg];
    std::printf("[ figures  ] leg %d: observed / predicted std of z_MLS %.2f, of u_x %.2f\n", leg, rz, ru);
    // Edge points share the smoothing kernel, so the scatter-based prediction is optimistic
    // by the square root of their correlation length (2 to 4 points: 1.4 to 2); 24 shots know
    // a standard deviation to 15 %. Measured: 1.1 to 1.9.
    EXPECT_GT(rz, 0.85);
    EXPECT_LT(rz, 2.3);
    EXPECT_GT(ru, 0.85);
    EXPECT_LT(ru, 2.3);
  }
}

}  // namespace
}  // namespace sgcal

namespace sgcal {
namespace {

struct OffsetStats {
  int lines = 0;
  double offset2 = 0.0;
  double sigma2 = 0.0;     // the sum of the detector's sigma_offset_px^2 over the same samples
  std::vector<double> z;  // |offset| / the detector's sigma_offset_px of that line
  double rms() const { return lines ? std::sqrt(offset2 / lines) : 0.0; }
  double sigma_rms() const { return lines ? std::sqrt(sigma2 / lines) : 0.0; }
  double median_z() const {
    std::vector<double> v = z;
    std::nth_element(v.begin(), v.begin() + static_cast<long>(v.size() / 2), v.end());
    return v.empty() ? 0.0 : v[v.size() / 2];
  }
};

// Photoreal, noisy images of camera 1 at three poses, through a lens without
// and with distortion (k1 = -0.08, k2 = 0.01, as a real 6 mm lens): the model
// detector's outlines against the analytic ideal lines, one OffsetStats per detector variant (the images
// rendered once for all of them).
DetectorOptions WithKind(DetectorKind kind) {
  DetectorOptions o;
  o.kind = kind;
  return o;
}

std::vector<OffsetStats> PhotorealOffsets(bool distorted,
                                          const std::vector<DetectorOptions>& variants = {
                                              WithKind(DetectorKind::kModelStep)}) {
  Scene scene = DefaultScene();
  Camera& cam = scene.cameras[0];
  if (distorted) cam.intrinsics.distortion = {-0.08, 0.01, 0.0, 0.0, 0.0};
  RenderOptions ro;
  ro.samples_per_pixel = 16;
  Renderer renderer(ro);
  PosePlan plan = scene.pose_plan;
  plan.count = 3;
  const std::vector<Iso3> poses = ResolvePosePlan(scene.platform, plan, 9);
  const DistortionRemap remap = distorted ? MakeDistortionRemap(cam.intrinsics) : DistortionRemap{};
  std::vector<OffsetStats> stats(variants.size());
  for (size_t k = 0; k < poses.size(); ++k) {
    RenderedImage img = renderer.Render(scene, cam, distorted ? remap.wide : cam.intrinsics, poses[k]);
    std::vector<float> value = distorted ? Remap(remap, img.value, false) : img.value;
    const SensorImage dn = ApplySensor(value, cam.intrinsics.width, cam.intrinsics.height, scene.sensor, 3, k);
    cv::Mat grey;
    cv::Mat(cam.intrinsics.height, cam.intrinsics.width, CV_16U, const_cast<std::uint16_t*>(dn.dn.data()))
        .convertTo(grey, CV_32F);
    const FrameTruth truth = ComputeFrameTruth(scene, 0, static_cast<int>(k), 0, poses[k],
                                               InverseKinematics(scene.platform, poses[k]).encoder_m);
    // What the detector's prediction also says (vision/prediction.h): where other parts crowd the outlines.
    const std::vector<CameraSolid> solids = SolidsInCamera(scene.platform, poses[k], cam.T_camera_base());
    std::vector<PredictedLeg> predicted;
    for (int leg : cam.observed_legs) {
      const LegTruth& t = truth.legs[static_cast<size_t>(leg - 1)];
      if (t.in_view && t.visible_fraction[0] == 1.0 && t.visible_fraction[1] == 1.0)
        predicted.push_back({leg, t.image.lines_px, t.image.segments_px,
                             ClassifyOutline(solids, cam.intrinsics, leg, t.image, {96, 8.0})});
    }
    for (size_t v = 0; v < variants.size(); ++v) {
      OffsetStats& s = stats[v];
      for (const LegObservation& obs :
           DetectLegs(grey, cam.intrinsics, predicted, scene.platform.leg().radius_m, variants[v])) {
        if (obs.status != LegStatus::kOk) continue;
        const LegTruth& t = truth.legs[static_cast<size_t>(obs.index - 1)];
        for (size_t i = 0; i < 2; ++i) {
          const auto& l = obs.lines[i].line;
          for (double f : {0.25, 0.5, 0.75}) {
            const Vec2 p = t.image.segments_px[i][0] + f * (t.image.segments_px[i][1] - t.image.segments_px[i][0]);
            const double offset = l.x() * p.x() + l.y() * p.y() + l.z();
            s.offset2 += offset * offset;
            s.z.push_back(std::abs(offset) / obs.lines[i].sigma_offset_px);
            s.sigma2 += obs.lines[i].sigma_offset_px * obs.lines[i].sigma_offset_px;
            ++s.lines;
          }
        }
      }
    }
  }
  return stats;
}

DetectorOptions WithErrorScales(double model_error_scale, double reach_error_scale) {
  DetectorOptions o = WithKind(DetectorKind::kModelStep);
  o.model_error_scale = model_error_scale;
  o.reach_error_scale = reach_error_scale;
  return o;
}

// Issue 11's target: with distortion within 1.2x of the same scene without.
TEST(LegDetectorTest, ModelDetectorIsAsAccurateThroughADistortingLens) {
  const OffsetStats pinhole = PhotorealOffsets(false)[0];
  // With the lens: the model detector, and without the step fit (what it fell back to with distortion before).
  const std::vector<OffsetStats> with_lens =
      PhotorealOffsets(true, {WithKind(DetectorKind::kModelStep), WithKind(DetectorKind::kDevernayTls)});
  const OffsetStats &lens = with_lens[0], &lens_edges = with_lens[1];
  std::printf("[ figures  ] model detector, photoreal + sensor noise, camera 1, 3 poses: outline offset RMS %.4f px "
              "(%d samples) without distortion, %.4f px (%d) with k1 = -0.08, k2 = 0.01: ratio %.2f; sub-pixel "
              "edges alone with the lens: %.4f px\n",
              pinhole.rms(), pinhole.lines, lens.rms(), lens.lines, lens.rms() / pinhole.rms(), lens_edges.rms());
  EXPECT_LT(lens.rms(), lens_edges.rms());
  ASSERT_GE(pinhole.lines, 3 * 2 * 3 * 3);  // at least 3 legs per pose found
  ASSERT_GE(lens.lines, pinhole.lines - 6);
  EXPECT_LE(lens.rms(), 1.2 * pinhole.rms());
}


// The reported outline sigma against the actual error (issue 15): the edge
// points' scatter alone claims too little (median |offset| / sigma 1.3 on the
// default run's images, 4.6 on Cycles'); adding the step model's misfit over
// the edge slope (model_error_scale 3) brings the median toward that of a
// standard normal, 0.674 (0.83 on the default run, 1.6 on Cycles; docs/vision.md;
// on this test's 16-spp frames measured 1.71 -> 1.30). The step fit's dependence on its window
// (reach_error_scale 1, on by default) adds what the misfit does not show: the RMS of the reported sigmas
// against the RMS of the actual offsets (issue 15: within 1.5x) went 0.92 -> 1.11 on the default run's images,
// 0.55 -> 0.86 on Cycles' (cli.detect_reach_error_cycles), 0.14-0.70 -> 0.64-1.13 on the generalisation suite;
// on this test's frames 0.91 -> 1.02, the median |offset| / sigma 1.30 -> 0.70.
TEST(LegDetectorTest, ReportedOffsetSigmaHoldsTheModelError) {
  const std::vector<OffsetStats> variants =
      PhotorealOffsets(false, {WithErrorScales(0.0, 0.0), WithErrorScales(3.0, 0.0),
                               WithKind(DetectorKind::kModelStep)});
  const OffsetStats &scatter_only = variants[0], &with_model = variants[1], &with_reach = variants[2];
  std::printf("[ figures  ] model detector, camera 1, 3 poses: median |offset| / sigma_offset %.2f with the edge "
              "scatter alone, %.2f with the model error, %.2f with the reach error too (a standard normal: 0.674); "
              "sigma_offset RMS / offset RMS %.2f, %.2f, %.2f\n",
              scatter_only.median_z(), with_model.median_z(), with_reach.median_z(),
              scatter_only.sigma_rms() / scatter_only.rms(), with_model.sigma_rms() / with_model.rms(),
              with_reach.sigma_rms() / with_reach.rms());
  ASSERT_EQ(scatter_only.lines, with_model.lines);  // the same lines: only the sigmas differ
  ASSERT_EQ(scatter_only.lines, with_reach.lines);
  EXPECT_NEAR(scatter_only.rms(), with_model.rms(), 1e-12);
  EXPECT_NEAR(scatter_only.rms(), with_reach.rms(), 1e-12);
  EXPECT_LT(std::abs(with_model.median_z() - 0.674), std::abs(scatter_only.median_z() - 0.674));
  EXPECT_GT(with_model.median_z(), 0.4);  // not inflated beyond the actual error
  EXPECT_GT(with_reach.median_z(), 0.4);
  EXPECT_GE(with_reach.sigma_rms(), with_model.sigma_rms());
  EXPECT_GE(with_reach.sigma_rms() / with_reach.rms(), 1.0 / 1.5);
  EXPECT_LE(with_reach.sigma_rms() / with_reach.rms(), 1.5);
}

// Seeded varied scenes (scenes/random_scene.h), every camera at 2 poses of each plan, the exact model's
// prediction with its clearance (vision/prediction.h): `visit(variant, seed, camera, pose, truth, observation)`
// for every leg DetectLegs reports with each of `variants` on the same image. Flat renders are the render's
// values x 255, without lens distortion (the occlusion logic does not depend on it); photoreal ones keep the
// lens and go through the sensor model.
template <typename Visit>
void DetectOnRandomScenes(std::uint64_t last_seed, const RenderOptions& ro, const std::vector<DetectorOptions>& variants,
                          Visit&& visit) {
  const bool flat = ro.shading == Shading::kFlat;
  Renderer renderer(ro);
  for (std::uint64_t seed = 1; seed <= last_seed; ++seed) {
    Scene scene = RandomScene(seed);
    if (flat)
      for (Camera& cam : scene.cameras) cam.intrinsics.distortion = {0, 0, 0, 0, 0};
    PosePlan plan = scene.pose_plan;
    plan.count = 2;
    const std::vector<Iso3> poses = ResolvePosePlan(scene.platform, plan, seed);
    for (size_t c = 0; c < scene.cameras.size(); ++c) {
      const Camera& cam = scene.cameras[c];
      const bool distorted = cam.intrinsics.has_distortion();
      const DistortionRemap remap = distorted ? MakeDistortionRemap(cam.intrinsics) : DistortionRemap{};
      for (size_t k = 0; k < poses.size(); ++k) {
        const RenderedImage img = renderer.Render(scene, cam, distorted ? remap.wide : cam.intrinsics, poses[k]);
        cv::Mat grey;
        if (flat) {
          cv::Mat(img.height, img.width, CV_32F, const_cast<float*>(img.value.data())).convertTo(grey, CV_32F, 255.0);
        } else {
          const std::vector<float> value = distorted ? Remap(remap, img.value, false) : img.value;
          const SensorImage dn = ApplySensor(value, cam.intrinsics.width, cam.intrinsics.height, scene.sensor, seed,
                                             static_cast<std::uint64_t>(c * 16 + k));
          cv::Mat(cam.intrinsics.height, cam.intrinsics.width, CV_16U, const_cast<std::uint16_t*>(dn.dn.data()))
              .convertTo(grey, CV_32F);
        }
        const PerLeg<double> q = InverseKinematics(scene.platform, poses[k]).encoder_m;
        const FrameTruth truth = ComputeFrameTruth(scene, static_cast<int>(c), static_cast<int>(k), 0, poses[k], q);
        for (size_t v = 0; v < variants.size(); ++v) {
          const DetectorOptions& o = variants[v];
          const Prediction prediction =
              PredictLegs(scene.platform, cam, q, OutlineClassOptions{96, o.band_px + o.clearance_margin_px});
          for (const LegObservation& obs :
               DetectLegs(grey, cam.intrinsics, prediction.legs, scene.platform.leg().radius_m, o))
            visit(v, seed, cam, k, truth.legs[static_cast<size_t>(obs.index - 1)], obs);
        }
      }
    }
  }
}

bool FullyVisible(const LegTruth& t) { return t.in_view && t.visible_fraction[0] == 1.0 && t.visible_fraction[1] == 1.0; }

// Flat renders: no leg the truth marks hidden by another part is reported ok, and the legs the truth calls
// fully visible are found.
TEST(LegDetectorTest, NoLegTheTruthCallsOccludedIsReportedOk) {
  int occluded = 0, occluded_ok = 0, fully_visible = 0, fully_visible_ok = 0, crowded_or_hidden = 0;
  std::map<std::string, int> reasons;
  RenderOptions ro;
  ro.shading = Shading::kFlat;
  ro.samples_per_pixel = 16;
  DetectorOptions devernay;
  devernay.kind = DetectorKind::kDevernayTls;
  DetectOnRandomScenes(5, ro, {devernay},
                       [&](size_t, std::uint64_t seed, const Camera& cam, size_t k, const LegTruth& t,
                           const LegObservation& obs) {
                         const bool ok = obs.status == LegStatus::kOk;
                         if (t.status == "occluded") {
                           ++occluded;
                           occluded_ok += ok;
                           EXPECT_FALSE(ok) << "seed " << seed << " " << cam.name << " pose " << k << " leg " << obs.index;
                         }
                         if (FullyVisible(t)) {
                           ++fully_visible;
                           fully_visible_ok += ok;
                           if (!ok) ++reasons[ToString(obs.reason)];
                         }
                         crowded_or_hidden += obs.reason == LegMissReason::kOcclusion || obs.reason == LegMissReason::kClutter;
                       });
  std::string missed;
  for (const auto& [reason, n] : reasons) missed += " " + reason + ": " + std::to_string(n);
  std::printf("[ figures  ] 5 random scenes, flat renders: %d legs occluded in the truth, %d reported ok; %d/%d fully "
              "visible legs found (missed:%s); %d legs left out as hidden or crowded by the prediction\n",
              occluded, occluded_ok, fully_visible_ok, fully_visible, missed.c_str(), crowded_or_hidden);
  EXPECT_GT(occluded, 0);  // the scenes do hide legs: the test can fail
  // Recall is issue 11's open part: 130 of 152 (85.5 %) measured when this test was written; the misses are
  // outlines crowded by another part (clutter) and outlines with too few edge points in the band (edges).
  // A guard against regressions, not the target (99.5 %).
  EXPECT_GE(fully_visible_ok, 0.8 * fully_visible);
}

// Photoreal with sensor noise, lenses with their distortion: lit from one side, a leg's shaded outline can be
// nearly as dark as its backdrop, and the edges nearest it are then the shading inside the leg or a shadow
// beside it. The width of a leg is checked at both ends of its measured stretch and at its middle, so no
// outline reported ok is farther from the truth (at 10, 50 and 90 % of its segment) than the width tolerance
// allows. Checked at the middle alone, a line pulled toward another edge at one end passed: on these frames
// outline offset RMS 0.28 px, worst 1.65 px (0.12 / 0.64 px with the three checks); on random scene 1's run
// 2.2 px at one end (docs/vision.md).
TEST(LegDetectorTest, VariedPhotorealScenesReportNoOutlineOnAnotherEdge) {
  // Variant 0: the model detector with the first fit alone (edge_candidates 1, no width_rescue); 1: the
  // default, where a leg of inconsistent width tries its bands' other lines, then a second try
  // (DetectorOptions::edge_candidates, width_rescue); 2: variant 0 with the whole frame's edges instead of the
  // search region's (DetectorOptions::full_frame_edges); all on the same images, variant 0 visited first.
  DetectorOptions first_fit_only, model, full_frame;
  first_fit_only.kind = model.kind = DetectorKind::kModelStep;
  first_fit_only.edge_candidates = 1;
  first_fit_only.width_rescue = false;
  full_frame = first_fit_only;
  full_frame.full_frame_edges = true;
  struct Tally {
    int fully_visible = 0, found = 0, samples = 0;
    double offset2 = 0.0, worst_offset = 0.0;
    double rms() const { return std::sqrt(offset2 / std::max(samples, 1)); }
  };
  std::array<Tally, 3> tally;
  Tally rescued;  // legs variant 1 reports ok and variant 0 does not
  auto score = [](const LegTruth& t, const LegObservation& obs, Tally* s) {
    for (size_t i = 0; i < 2; ++i)
      for (double f : {0.1, 0.5, 0.9}) {
        const Vec2 p = t.image.segments_px[i][0] + f * (t.image.segments_px[i][1] - t.image.segments_px[i][0]);
        const auto& l = obs.lines[i].line;
        const double offset = l.x() * p.x() + l.y() * p.y() + l.z();
        s->offset2 += offset * offset;
        s->worst_offset = std::max(s->worst_offset, std::abs(offset));
        ++s->samples;
      }
  };
  std::map<std::tuple<std::uint64_t, std::string, size_t, int>, LegObservation> first;  // variant 0's legs
  int unchanged = 0, first_ok = 0;
  DetectOnRandomScenes(3, RenderOptions{}, {first_fit_only, model, full_frame},
                       [&](size_t v, std::uint64_t seed, const Camera& cam, size_t k, const LegTruth& t,
                           const LegObservation& obs) {
                         const auto key = std::make_tuple(seed, cam.name, k, obs.index);
                         if (FullyVisible(t)) {
                           ++tally[v].fully_visible;
                           tally[v].found += obs.status == LegStatus::kOk;
                         }
                         if (v == 0) {
                           first[key] = obs;
                           first_ok += obs.status == LegStatus::kOk;
                         }
                         if (obs.status != LegStatus::kOk) return;
                         score(t, obs, &tally[v]);
                         if (v != 1) return;
                         const LegObservation& before = first.at(key);
                         if (before.status == LegStatus::kOk) {
                           // A leg the first fit measured is left exactly as it was.
                           for (size_t i = 0; i < 2; ++i)
                             EXPECT_TRUE(obs.lines[i].line == before.lines[i].line) << "leg " << obs.index;
                           ++unchanged;
                         } else {
                           // The only legs given a second try.
                           EXPECT_EQ(before.status, LegStatus::kInconsistentWidth) << "leg " << obs.index;
                           score(t, obs, &rescued);
                           ++rescued.found;
                         }
                       });
  std::printf("[ figures  ] random scenes 1-3, 2 poses, photoreal + noise, exact model: %d/%d fully visible legs "
              "found; outline offset RMS %.4f px, worst %.3f px (%d samples at 10/50/90 %%); with the other lines "
              "and the second try at legs of inconsistent width (the default) %d/%d, offset RMS %.4f px, worst %.3f px; the %d legs it adds: offset RMS "
              "%.4f px, worst %.3f px\n",
              tally[0].found, tally[0].fully_visible, tally[0].rms(), tally[0].worst_offset, tally[0].samples,
              tally[1].found, tally[1].fully_visible, tally[1].rms(), tally[1].worst_offset, rescued.found,
              rescued.rms(), rescued.worst_offset);
  std::printf("[ figures  ] the same with the whole frame's edges instead of the search region's: %d/%d found, outline "
              "offset RMS %.4f px, worst %.3f px\n",
              tally[2].found, tally[2].fully_visible, tally[2].rms(), tally[2].worst_offset);
  ASSERT_GT(tally[0].fully_visible, 60);
  ASSERT_GT(tally[0].found, tally[0].fully_visible / 2);
  EXPECT_EQ(unchanged, first_ok);  // no leg the first fit measured is lost either
  // The width tolerance (1 px) bounds how far one outline can be from where the other one puts it; with the
  // other outline's own error and the 10/90 % samples lying beyond the checked stretch, 1.5 px.
  EXPECT_LT(tally[0].worst_offset, 1.5);
  EXPECT_LT(tally[1].worst_offset, 1.5);
  // The fallbacks find legs (52 -> 71 of 88 with the second try alone, when written), and what they add is
  // held to the same bound.
  EXPECT_GE(tally[1].found, tally[0].found + 5);
  EXPECT_LT(rescued.worst_offset, 1.5);
  // The search region loses next to nothing against the whole frame's edges: at most a leg in 50 (a weak
  // outline whose fit, on fewer edge points, fails the width check) and no accuracy beyond 10 %.
  EXPECT_GE(tally[0].found, tally[2].found - tally[2].fully_visible / 50);
  EXPECT_LE(tally[0].rms(), 1.1 * tally[2].rms());
  EXPECT_LT(tally[2].worst_offset, 1.5);
}

}  // namespace
}  // namespace sgcal
