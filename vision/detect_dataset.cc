#include "vision/detect_dataset.h"

#include <algorithm>
#include <chrono>
#include <filesystem>

#include <fmt/format.h>
#include <opencv2/imgproc.hpp>

#include "io/dataset_file.h"
#include "io/image_io.h"
#include "scenes/errors.h"
#include "scenes/parallel.h"
#include "vision/model_free.h"
#include "vision/prediction.h"

namespace sgcal {
namespace {

namespace fs = std::filesystem;

// One frame's inputs: its frame JSON, the scene camera it names (with the
// frame's own intrinsics) and its image as grey levels on 0..255.
struct FrameInput {
  FrameInfo info;
  Camera camera;
  cv::Mat grey;  // CV_32F
  bool grey_at_file_depth = false;  // scaled by the file's own bit depth (the frame JSON says no other)
};

FrameInput ReadFrame(const DatasetManifest& manifest, const DatasetEntry& entry, const Scene& scene,
                     const GrayImage* pixels = nullptr) {
  FrameInput in;
  const std::string frame_path = manifest.Path(entry.frame);
  in.info = ReadFrameInfo(frame_path);
  CheckEncoderReadings(in.info.encoder_readings_m, scene.platform, frame_path, "encoder_readings");
  const Camera* nominal = nullptr;
  for (const Camera& c : scene.cameras)
    if (c.name == in.info.camera_name) nominal = &c;
  if (!nominal) throw InputError(frame_path, "camera.name", "a camera of the scene", "'" + in.info.camera_name + "'");
  in.camera = *nominal;
  in.camera.intrinsics = in.info.intrinsics;
  const std::string image_path = manifest.Path(entry.image);
  GrayImage read;
  if (!pixels) read = ReadGrayImage(image_path);
  const GrayImage& image = pixels ? *pixels : read;
  const PinholeIntrinsics& k = in.camera.intrinsics;
  if (image.width != k.width || image.height != k.height)
    throw InputError(image_path, "size", fmt::format("{}x{} (camera '{}')", k.width, k.height, in.info.camera_name),
                     fmt::format("{}x{}", image.width, image.height));
  // Grey levels on 0..255 whatever the bit depth, so edge thresholds mean the same everywhere.
  const int bits = std::clamp(in.info.image_bits.value_or(image.bits), 8, 16);
  in.grey_at_file_depth = bits == std::clamp(image.bits, 8, 16);
  const float scale = 255.0f / static_cast<float>((1 << bits) - 1);
  in.grey.create(image.height, image.width, CV_32F);
  for (int v = 0; v < image.height; ++v)
    for (int u = 0; u < image.width; ++u)
      in.grey.at<float>(v, u) =
          scale * image.values[static_cast<size_t>(v) * static_cast<size_t>(image.width) + static_cast<size_t>(u)];
  return in;
}

// The observation file's record of one detected leg.
LegAxisObservation ToObservation(const LegObservation& obs) {
  LegAxisObservation o;
  o.leg = obs.index;
  o.status = obs.status;
  if (!o.ok()) {
    o.reason = ToString(obs.reason);
    o.contrast_grey = obs.contrast_grey;
    o.image_noise_grey = obs.image_noise_grey;
    return o;
  }
  std::array<LineMeasurement, 2> measured{};
  for (size_t i = 0; i < 2; ++i) {
    o.lines_px.push_back(obs.lines[i].line);
    o.h_camera.push_back(obs.h_camera[i]);
    measured[i] = {obs.lines[i].points, obs.lines[i].rms_px, obs.lines[i].sigma_angle_rad, obs.lines[i].sigma_offset_px};
  }
  o.measured = measured;
  o.u_camera = obs.axis->u_camera;
  o.M_svd = obs.axis->M_svd;
  o.M_ls = obs.axis->M_ls;
  o.u_covariance = obs.u_m_svd_covariance.topLeftCorner<3, 3>();
  o.M_svd_covariance = obs.u_m_svd_covariance.bottomRightCorner<3, 3>();
  o.M_ls_covariance = obs.m_ls_covariance;
  if (!obs.h_covariance.isZero(0.0)) o.h_covariance = obs.h_covariance;
  return o;
}

void WriteOverlay(const std::string& path, const cv::Mat& grey8, const std::vector<LegObservation>& legs,
                  const std::vector<PredictedLeg>& predicted) {
  cv::Mat rgb;
  cv::cvtColor(grey8, rgb, cv::COLOR_GRAY2RGB);
  for (const LegObservation& obs : legs) {
    const PredictedLeg* pred = nullptr;
    for (const auto& p : predicted)
      if (p.index == obs.index) pred = &p;
    for (size_t i = 0; i < 2; ++i) {
      // Where the prediction says another part hides (magenta) or crowds (orange) the outline.
      if (pred && !pred->clearance[i].empty()) {
        const auto& c = pred->clearance[i];
        const Vec2 s0 = pred->segments_px[i][0], s1 = pred->segments_px[i][1];
        for (size_t k = 0; k < c.size(); ++k) {
          if (c[k] == OutlineSample::kClear) continue;
          const Vec2 p = s0 + ((static_cast<double>(k) + 0.5) / static_cast<double>(c.size())) * (s1 - s0);
          cv::circle(rgb, cv::Point(static_cast<int>(std::lround(p.x())), static_cast<int>(std::lround(p.y()))), 1,
                     c[k] == OutlineSample::kHidden ? cv::Scalar(255, 0, 255) : cv::Scalar(255, 140, 0), -1);
        }
      }
      for (const Vec2& e : obs.edge_points[i]) {
        const int u = static_cast<int>(std::lround(e.x())), v = static_cast<int>(std::lround(e.y()));
        if (u >= 0 && v >= 0 && u < rgb.cols && v < rgb.rows) rgb.at<cv::Vec3b>(v, u) = cv::Vec3b(0, 255, 0);
      }
      if (obs.status != LegStatus::kOk || !pred) continue;
      // The fitted line across the predicted segment's extent.
      const Eigen::Vector3d& l = obs.lines[i].line;
      const Vec2 n(l.x(), l.y());
      std::array<cv::Point, 2> ends;
      for (size_t e = 0; e < 2; ++e) {
        const Vec2 p = pred->segments_px[i][e];
        const Vec2 q = p - (n.dot(p) + l.z()) * n;  // foot on the fitted line
        ends[e] = cv::Point(static_cast<int>(std::lround(q.x() * 16)), static_cast<int>(std::lround(q.y() * 16)));
      }
      cv::line(rgb, ends[0], ends[1], cv::Scalar(255, 0, 0), 1, cv::LINE_AA, 4);
    }
    if (pred) {
      const Vec2 c = 0.5 * (pred->segments_px[0][0] + pred->segments_px[1][1]);
      std::string label = std::to_string(obs.index);
      if (obs.status != LegStatus::kOk) label += std::string(" ") + ToString(obs.status);
      if (obs.reason != LegMissReason::kNone) label += std::string(" (") + ToString(obs.reason) + ")";
      cv::putText(rgb, label,
                  cv::Point(static_cast<int>(c.x()) + 12, static_cast<int>(c.y())), cv::FONT_HERSHEY_SIMPLEX, 0.6,
                  cv::Scalar(255, 220, 0), 2);
    }
  }
  WriteRgbImage(path, rgb.cols, rgb.rows, rgb.data);
}


// Predict, detect, describe one frame (and draw its overlay).
FrameObservation DetectFrame(const DatasetEntry& entry, const FrameInput& in, const Scene& scene,
                             const DetectDatasetOptions& options) {
  const DetectorOptions& det = options.detector;
  Prediction prediction;
  if (det.model_free)
    prediction.legs = FindParallelLinePairs(in.grey, in.camera.intrinsics);
  else
    prediction = PredictLegs(scene.platform, in.camera, in.info.encoder_readings_m,
                             OutlineClassOptions{96, det.band_px + det.clearance_margin_px});
  const std::vector<LegObservation> legs =
      DetectLegs(in.grey, in.camera.intrinsics, prediction.legs, scene.platform.leg().radius_m, det);
  FrameObservation f;
  f.id = !in.info.id.empty() ? in.info.id : entry.id;
  f.camera = in.info.camera_name;
  f.camera_placement = in.info.camera_placement;
  f.pose_index = in.info.pose_index;
  f.shot_index = in.info.shot_index;
  f.encoder_readings_m = in.info.encoder_readings_m;
  f.image = entry.image;
  std::vector<LegAxisObservation>& out = det.model_free ? f.cylinders : f.legs;  // no model: not numbered legs
  for (const LegObservation& obs : legs) out.push_back(ToObservation(obs));
  for (int leg : prediction.not_projected) {
    LegAxisObservation o;
    o.leg = leg;
    o.status = LegStatus::kOutOfView;
    out.push_back(o);
  }
  if (!options.overlay_dir.empty()) {
    cv::Mat grey8;
    in.grey.convertTo(grey8, CV_8U);
    WriteOverlay((fs::path(options.overlay_dir) / (f.id + ".png")).string(), grey8, legs, prediction.legs);
  }
  return f;
}

}  // namespace

std::string DetectDatasetOptions::Validate() const {
  if (std::string e = detector.Validate(); !e.empty()) return e;
  if (threads < 1 || threads > 256) return fmt::format("threads: expected 1..256, got {}", threads);
  return "";
}

std::string DetectSummary::BriefReport() const {
  return fmt::format("{} frames, {}/{} legs measured, {:.1f} s ({:.0f} ms per frame)", frames, legs_ok, legs, seconds,
                     frames ? 1e3 * seconds / frames : 0.0);
}

void CreateOverlayFolder(const DetectDatasetOptions& options) {
  if (options.overlay_dir.empty()) return;
  std::error_code ec;
  fs::create_directories(options.overlay_dir, ec);
  if (ec) throw InputError(fmt::format("--overlay {}: cannot create the folder ({})", options.overlay_dir, ec.message()));
}

FrameObservation DetectDatasetFrame(const DatasetManifest& dataset, const DatasetEntry& entry, const Scene& scene,
                                    const DetectDatasetOptions& options, cv::Mat* grey_at_file_depth,
                                    const GrayImage* pixels) {
  const FrameInput in = ReadFrame(dataset, entry, scene, pixels);
  FrameObservation f = DetectFrame(entry, in, scene, options);
  if (grey_at_file_depth) *grey_at_file_depth = in.grey_at_file_depth ? in.grey : cv::Mat();
  return f;
}

namespace {

// The observation set's header (detector, dataset folder relative to the file).
ObservationSet ObservationSetFor(const DatasetManifest& manifest, const DetectDatasetOptions& options,
                                 const std::string& out_json) {
  ObservationSet set;
  set.detector = ToString(options.detector.kind);
  set.model_free = options.detector.model_free;
  // Relative to the observations file, so a folder of both can move (and same bytes every run).
  set.dataset = fs::absolute(fs::path(manifest.dir))
                    .lexically_normal()
                    .lexically_relative(fs::absolute(fs::path(out_json)).parent_path().lexically_normal())
                    .generic_string();
  return set;
}

void AddFrame(FrameObservation frame, ObservationSet& set, DetectSummary& summary) {
  for (const auto* legs : {&frame.legs, &frame.cylinders})
    for (const LegAxisObservation& o : *legs) {
      ++summary.legs;
      summary.legs_ok += o.ok();
    }
  ++summary.frames;
  set.frames.push_back(std::move(frame));
}

}  // namespace

DetectSummary SaveDatasetObservations(const DatasetManifest& dataset, std::vector<FrameObservation> frames,
                                      const DetectDatasetOptions& options, const std::string& out_json) {
  SGCAL_CHECK(frames.size() == dataset.frames.size(), "one detected frame per dataset frame");
  const auto t0 = std::chrono::steady_clock::now();
  ObservationSet set = ObservationSetFor(dataset, options, out_json);
  DetectSummary summary;
  for (FrameObservation& f : frames) AddFrame(std::move(f), set, summary);
  SaveObservations(set, out_json);
  summary.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  return summary;
}

DetectSummary DetectDataset(const DatasetManifest& manifest, const Scene& scene, const DetectDatasetOptions& options,
                            const std::string& out_json, const std::function<void(int, int)>& progress) {
  if (const std::string invalid = options.Validate(); !invalid.empty()) throw InputError("detector options: " + invalid);
  const auto t0 = std::chrono::steady_clock::now();
  CreateOverlayFolder(options);
  ObservationSet set = ObservationSetFor(manifest, options, out_json);
  std::vector<FrameObservation> results(manifest.frames.size());
  DetectSummary summary;
  // Frames are independent: they run on `threads` workers and are assembled in frame order (same bytes).
  ParallelForOrdered(
      results.size(), options.threads,
      [&](size_t f) { results[f] = DetectDatasetFrame(manifest, manifest.frames[f], scene, options); },
      [&](size_t f) {
        AddFrame(std::move(results[f]), set, summary);
        if (progress) progress(static_cast<int>(f) + 1, static_cast<int>(results.size()));
      });
  SaveObservations(set, out_json);
  summary.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  return summary;
}

}  // namespace sgcal
