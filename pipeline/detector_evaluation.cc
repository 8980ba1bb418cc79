#include "pipeline/detector_evaluation.h"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <map>
#include <sstream>

#include <fmt/format.h>
#include <nlohmann/json.hpp>

#include "pipeline/log.h"
#include "pipeline/plot.h"
#include "io/output_dir.h"
#include "render/ground_truth.h"
#include "io/image_io.h"
#include "io/json_file.h"
#include "render/renderer.h"
#include "render/sensor_model.h"
#include "scenes/default_scene.h"
#include "scenes/errors.h"
#include "scenes/kinematics.h"
#include "scenes/random.h"
#include "scenes/scene_yaml.h"

namespace sgcal {
namespace {

namespace fs = std::filesystem;
constexpr std::uint64_t kNoiseStream = 0x4556414c4e4f4953ULL;  // "EVALNOIS"

// Running mean and variance.
struct Moments {
  int n = 0;
  double sum = 0, sum2 = 0;
  void Add(double x) {
    ++n;
    sum += x;
    sum2 += x * x;
  }
  double Mean() const { return n ? sum / n : 0.0; }
  double Std() const { return n > 1 ? std::sqrt(std::max(0.0, (sum2 - sum * sum / n) / (n - 1))) : 0.0; }
};

const std::vector<std::string> kMetrics = {"offset_px", "angle_rad", "psi_rad",  "theta_rad", "x_MLS_m",
                                           "z_MLS_m",   "x_MSVD_m",  "y_MSVD_m", "z_MSVD_m"};
// The paper's Table 1 upper bounds, as printed (angles labelled rad, positions mm).
const std::map<std::string, double> kPaper = {{"psi_rad", 0.05},       {"theta_rad", 0.06},     {"x_MLS_m", 0.05e-3},
                                              {"z_MLS_m", 0.1e-3},     {"x_MSVD_m", 0.05e-3},   {"y_MSVD_m", 0.70e-3},
                                              {"z_MSVD_m", 0.26e-3}};

double Psi(const Vec3& u) { return std::atan2(u.y(), u.x()); }
double Theta(const Vec3& u) { return std::asin(std::clamp(u.z(), -1.0, 1.0)); }

// Fisher information about a line's offset and angle in the noise-free image
// (per unit noise variance): shifting the edge by delta moves the local
// pattern along the normal n, so d(mu)/d(delta) = -grad(mu).n at each pixel;
// summed over the pixels within 3 px of the line, along the part of the
// segment the detector uses (6 px clear of its ends).
void LineInformation(const std::vector<float>& img, int W, int H, const LegTruth& t, size_t i, double* info_offset,
                     double* info_angle) {
  const Eigen::Vector3d& l = t.image.lines_px[i];
  const Vec2 n(l.x(), l.y());
  const auto& seg = t.image.segments_px[i];
  const Vec2 dir = (seg[1] - seg[0]).normalized();
  const double len = (seg[1] - seg[0]).norm();
  const Vec2 mid = 0.5 * (seg[0] + seg[1]);
  auto at = [&](int u, int v) { return static_cast<double>(img[static_cast<size_t>(v) * static_cast<size_t>(W) + static_cast<size_t>(u)]); };
  *info_offset = *info_angle = 0.0;
  const Vec2 lo = seg[0].cwiseMin(seg[1]) - Vec2(4, 4), hi = seg[0].cwiseMax(seg[1]) + Vec2(4, 4);
  for (int v = std::max(1, static_cast<int>(lo.y())); v <= std::min(H - 2, static_cast<int>(hi.y()) + 1); ++v)
    for (int u = std::max(1, static_cast<int>(lo.x())); u <= std::min(W - 2, static_cast<int>(hi.x()) + 1); ++u) {
      const Vec2 q(u, v);
      if (std::abs(n.dot(q) + l.z()) > 3.0) continue;
      const double along = dir.dot(q - seg[0]);
      if (along < 6.0 || along > len - 6.0) continue;
      const double gn = 0.5 * (at(u + 1, v) - at(u - 1, v)) * n.x() + 0.5 * (at(u, v + 1) - at(u, v - 1)) * n.y();
      const double tau = dir.dot(q - mid);
      *info_offset += gn * gn;
      *info_angle += tau * tau * gn * gn;
    }
}

}  // namespace

std::string EvaluateDetectorOptions::Validate() const {
  if (noise_dn.empty()) return "noise: expected at least one level, got none";
  for (double n : noise_dn)
    if (!(n >= 0.0 && n < 1000.0)) return fmt::format("noise: expected levels in [0, 1000) DN, got {}", n);
  if (detectors.empty()) return "detectors: expected at least one, got none";
  if (shots < 2 || shots > 10000) return fmt::format("shots: expected 2..10000, got {}", shots);
  if (samples_per_pixel < 1) return fmt::format("samples_per_pixel: expected >= 1, got {}", samples_per_pixel);
  StepFitOptions step;  // the step fit's own rules for the reach into the leg
  step.inside_half_width_px = inside_reach_px;
  if (std::string e = step.Validate(); !e.empty()) return "detector: step." + e;
  return "";
}

EvaluateDetectorSummary EvaluateDetectors(const std::string& scene_file, const EvaluateDetectorOptions& options,
                                          const std::string& out_dir) {
  const std::string invalid = options.Validate();
  if (!invalid.empty()) throw InputError("evaluate-detector: " + invalid);
  std::error_code ec;
  if (!fs::is_directory(out_dir, ec)) throw InputError(fmt::format("--out {}: expected an existing folder", out_dir));
  const Scene scene = scene_file.empty() ? DefaultScene() : LoadSceneFile(scene_file);
  const Platform& p = scene.platform;
  const Camera& cam = scene.cameras[0];
  const int W = cam.intrinsics.width, H = cam.intrinsics.height;
  SensorOptions sensor = scene.sensor;
  const double grey_scale = 255.0 / (std::pow(2.0, sensor.bits) - 1.0);  // DN -> 0..255, as sgcal detect

  // Six leg orientations: all legs at equally spaced readings across the stroke.
  std::vector<Iso3> poses;
  const double stroke = p.q_max_m() - p.q_min_m();
  for (int i = 0; i < 6; ++i) {
    PerLeg<double> q;
    q.fill(p.q_min_m() + stroke * (0.05 + 0.9 * i / 5.0));
    Iso3 T;
    const auto s = ForwardKinematics(p, q, p.T_base_effector_home(), {}, &T);
    if (!s.ok()) throw RunError("evaluate-detector: no pose for equal leg lengths: " + s.BriefReport());
    poses.push_back(T);
  }
  RenderOptions ro;
  ro.samples_per_pixel = options.samples_per_pixel;
  ro.reflections = options.reflections;
  Renderer renderer(ro);

  // errors[(noise, detector, metric, line or leg id)] over the shots
  std::map<std::tuple<size_t, size_t, std::string, int>, Moments> errors;
  std::map<std::pair<size_t, int>, double> crlb_offset, crlb_angle;  // (noise, line id)
  std::map<size_t, std::vector<double>> ms;
  EvaluateDetectorSummary summary;
  for (size_t k = 0; k < poses.size(); ++k) {
    LogInfo("evaluate-detector: pose {}/{}", k + 1, poses.size());
    const RenderedImage img = renderer.Render(scene, cam, cam.intrinsics, poses[k]);
    const std::vector<float> mean = MeanSignalDn(img.value, W, H, sensor);
    const FrameTruth truth = ComputeFrameTruth(scene, 0, static_cast<int>(k), 0, poses[k], InverseKinematics(p, poses[k]).encoder_m);
    std::vector<PredictedLeg> predicted;
    for (int leg : cam.observed_legs) {
      const LegTruth& t = truth.legs[static_cast<size_t>(leg - 1)];
      if (t.in_view) predicted.push_back({leg, t.image.lines_px, t.image.segments_px, {}});
    }
    for (size_t ni = 0; ni < options.noise_dn.size(); ++ni) {
      const double sigma = options.noise_dn[ni];
      for (const PredictedLeg& pl : predicted) {
        const LegTruth& t = truth.legs[static_cast<size_t>(pl.index - 1)];
        for (size_t i = 0; i < 2; ++i) {
          const int id = static_cast<int>(k) * 100 + pl.index * 10 + static_cast<int>(i);
          double info_offset = 0.0, info_angle = 0.0;
          LineInformation(mean, W, H, t, i, &info_offset, &info_angle);
          crlb_offset[{ni, id}] = sigma / std::sqrt(std::max(info_offset, 1e-12));
          crlb_angle[{ni, id}] = sigma / std::sqrt(std::max(info_angle, 1e-12));
        }
      }
      for (int shot = 0; shot < options.shots; ++shot) {
        cv::Mat grey(H, W, CV_32F);
        const std::uint64_t stream = kNoiseStream ^ Mix64((k * 1000 + ni) * 100000 + static_cast<std::uint64_t>(shot));
        Rng rng(options.seed, stream);
        for (int r = 0; r < H; ++r)
          for (int c = 0; c < W; ++c)
            grey.at<float>(r, c) = static_cast<float>(
                grey_scale * (static_cast<double>(mean[static_cast<size_t>(r) * static_cast<size_t>(W) + static_cast<size_t>(c)]) + sigma * rng.Normal()));
        for (size_t d = 0; d < options.detectors.size(); ++d) {
          DetectorOptions dopt;
          dopt.kind = options.detectors[d];
          dopt.step.inside_half_width_px = options.inside_reach_px;
          const auto t0 = std::chrono::steady_clock::now();
          const std::vector<LegObservation> obs = DetectLegs(grey, cam.intrinsics, predicted, p.leg().radius_m, dopt);
          ms[d].push_back(std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count());
          for (const LegObservation& o : obs) {
            if (o.status != LegStatus::kOk) {
              ++summary.failures;
              continue;
            }
            const LegTruth& t = truth.legs[static_cast<size_t>(o.index - 1)];
            const auto exact = AxisFromOutlines(t.image.h_camera[0], t.image.h_camera[1], p.leg().radius_m);
            for (size_t i = 0; i < 2; ++i) {
              const int id = static_cast<int>(k) * 100 + o.index * 10 + static_cast<int>(i);
              const Eigen::Vector3d& l = o.lines[i].line;
              const Eigen::Vector3d& lt = t.image.lines_px[i];
              const Vec2 mid = 0.5 * (t.image.segments_px[i][0] + t.image.segments_px[i][1]);
              errors[{ni, d, "offset_px", id}].Add(l.x() * mid.x() + l.y() * mid.y() + l.z());
              errors[{ni, d, "angle_rad", id}].Add(std::asin(std::clamp(l.x() * lt.y() - l.y() * lt.x(), -1.0, 1.0)));
            }
            const int leg_id = static_cast<int>(k) * 100 + o.index * 10;
            const Vec3& u = o.axis->u_camera;
            errors[{ni, d, "psi_rad", leg_id}].Add(Psi(u) - Psi(exact->u_camera));
            errors[{ni, d, "theta_rad", leg_id}].Add(Theta(u) - Theta(exact->u_camera));
            if (o.axis->M_ls && exact->M_ls) {
              errors[{ni, d, "x_MLS_m", leg_id}].Add(o.axis->M_ls->x() - exact->M_ls->x());
              errors[{ni, d, "z_MLS_m", leg_id}].Add(o.axis->M_ls->z() - exact->M_ls->z());
            }
            errors[{ni, d, "x_MSVD_m", leg_id}].Add(o.axis->M_svd.x() - exact->M_svd.x());
            errors[{ni, d, "y_MSVD_m", leg_id}].Add(o.axis->M_svd.y() - exact->M_svd.y());
            errors[{ni, d, "z_MSVD_m", leg_id}].Add(o.axis->M_svd.z() - exact->M_svd.z());
          }
        }
      }
    }
  }
  // Aggregate: bias = RMS over lines (legs) of the mean error; std = RMS of the per-line std.
  for (size_t ni = 0; ni < options.noise_dn.size(); ++ni)
    for (size_t d = 0; d < options.detectors.size(); ++d)
      for (const std::string& m : kMetrics) {
        DetectorErrorRow row;
        row.noise_dn = options.noise_dn[ni];
        row.detector = ToString(options.detectors[d]);
        row.metric = m;
        double b2 = 0, s2 = 0, c2 = 0;
        int n = 0;
        for (const auto& [key, mom] : errors) {
          if (std::get<0>(key) != ni || std::get<1>(key) != d || std::get<2>(key) != m || mom.n < 2) continue;
          b2 += mom.Mean() * mom.Mean();
          s2 += mom.Std() * mom.Std();
          if (m == "offset_px") c2 += std::pow(crlb_offset[{ni, std::get<3>(key)}], 2);
          if (m == "angle_rad") c2 += std::pow(crlb_angle[{ni, std::get<3>(key)}], 2);
          row.samples += mom.n;
          ++n;
        }
        if (!n) continue;
        row.bias = std::sqrt(b2 / n);
        row.std = std::sqrt(s2 / n);
        row.crlb = std::sqrt(c2 / n);
        row.paper = kPaper.count(m) ? kPaper.at(m) : 0.0;
        if (m == "offset_px" && d == 0 && ni == 0) summary.lines = n;
        summary.rows.push_back(row);
      }
  for (size_t d = 0; d < options.detectors.size(); ++d) {
    auto v = ms[d];
    std::nth_element(v.begin(), v.begin() + static_cast<long>(v.size() / 2), v.end());
    summary.ms_per_image.emplace_back(ToString(options.detectors[d]), v[v.size() / 2]);
  }
  // Files.
  std::ostringstream csv;
  csv << "noise_dn,detector,metric,bias,std,crlb,paper_table1,samples\n";
  nlohmann::json rows = nlohmann::json::array();
  for (const auto& r : summary.rows) {
    csv << fmt::format("{},{},{},{:.6g},{:.6g},{:.6g},{:.6g},{}\n", r.noise_dn, r.detector, r.metric, r.bias, r.std,
                       r.crlb, r.paper, r.samples);
    rows.push_back({{"noise_dn", r.noise_dn}, {"detector", r.detector}, {"metric", r.metric}, {"bias", r.bias},
                    {"std", r.std}, {"crlb", r.crlb}, {"paper_table1", r.paper}, {"samples", r.samples}});
  }
  nlohmann::json timing = nlohmann::json::object();
  for (const auto& [name, t] : summary.ms_per_image) timing[name] = t;
  const nlohmann::json out = {{"format", "sgcal-detector-evaluation"}, {"version", 1}, {"scene", scene.name},
                              {"camera", cam.name}, {"shots", options.shots}, {"seed", options.seed},
                              {"reflections", options.reflections}, {"inside_reach_px", options.inside_reach_px},
                              {"rows", rows}, {"ms_per_image", timing},
                              {"failures", summary.failures}};
  const fs::path dir(out_dir);
  WriteTextFileAtomic((dir / "detector_evaluation.csv").string(), csv.str());
  WriteTextFileAtomic((dir / "detector_evaluation.json").string(), out.dump(2) + "\n");
  // The plot, with Debian's python3-matplotlib (scripts/plot_detector_evaluation.py).
  RunPlotScript("plot_detector_evaluation.py",
                {(dir / "detector_evaluation.csv").string(), (dir / "detector_evaluation.png").string()});
  return summary;
}

}  // namespace sgcal
