#include "pipeline/detect.h"

#include <atomic>
#include <chrono>
#include <exception>
#include <mutex>
#include <thread>
#include <filesystem>

#include <fmt/format.h>
#include <nlohmann/json.hpp>
#include <opencv2/imgproc.hpp>

#include "render/image_io.h"
#include "scenes/errors.h"
#include "scenes/scene_yaml.h"
#include "vision/model_free.h"
#include "vision/prediction.h"

namespace sgcal {
namespace {

namespace fs = std::filesystem;
using nlohmann::json;

// A required field of a frame JSON, with the file and field in the error.
const json& Field(const json& j, const std::string& key, const fs::path& file, const std::string& prefix = "") {
  if (!j.is_object() || !j.contains(key))
    throw InputError(file.string(), prefix + key, "the field", "nothing (the field is missing)");
  return j.at(key);
}

double Number(const json& j, const fs::path& file, const std::string& field) {
  if (!j.is_number()) throw InputError(file.string(), field, "a number", j.dump());
  return j.get<double>();
}

PinholeIntrinsics ReadIntrinsics(const json& cam, const fs::path& file) {
  PinholeIntrinsics k;
  const json& K = Field(cam, "K", file, "camera.");
  if (!K.is_array() || K.size() != 3) throw InputError(file.string(), "camera.K", "3 rows of 3 numbers", K.dump());
  for (int r = 0; r < 3; ++r)
    if (!K[static_cast<size_t>(r)].is_array() || K[static_cast<size_t>(r)].size() != 3)
      throw InputError(file.string(), "camera.K", "3 rows of 3 numbers", K.dump());
  k.fx = Number(K[0][0], file, "camera.K");
  k.cx = Number(K[0][2], file, "camera.K");
  k.fy = Number(K[1][1], file, "camera.K");
  k.cy = Number(K[1][2], file, "camera.K");
  k.width = static_cast<int>(Number(Field(cam, "width", file, "camera."), file, "camera.width"));
  k.height = static_cast<int>(Number(Field(cam, "height", file, "camera."), file, "camera.height"));
  if (cam.contains("distortion")) {
    const json& d = cam["distortion"];
    if (!d.is_array() || d.size() != 5) throw InputError(file.string(), "camera.distortion", "5 numbers", d.dump());
    for (size_t i = 0; i < 5; ++i) k.distortion[i] = Number(d[i], file, "camera.distortion");
  }
  const std::string invalid = k.Validate();
  if (!invalid.empty()) throw InputError(file.string() + ": field 'camera': " + invalid);
  return k;
}

json Vec(const Vec3& v) { return {v.x(), v.y(), v.z()}; }

void WriteOverlay(const fs::path& path, const cv::Mat& grey8, const std::vector<LegObservation>& legs,
                  const std::vector<PredictedLeg>& predicted) {
  cv::Mat rgb;
  cv::cvtColor(grey8, rgb, cv::COLOR_GRAY2RGB);
  for (const LegObservation& obs : legs) {
    const PredictedLeg* pred = nullptr;
    for (const auto& p : predicted)
      if (p.index == obs.index) pred = &p;
    for (size_t i = 0; i < 2; ++i) {
      for (const Vec2& e : obs.edge_points[i]) {
        const int u = static_cast<int>(std::lround(e.x())), v = static_cast<int>(std::lround(e.y()));
        if (u >= 0 && v >= 0 && u < rgb.cols && v < rgb.rows) rgb.at<cv::Vec3b>(v, u) = cv::Vec3b(0, 255, 0);
      }
      if (obs.status != "ok" || !pred) continue;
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
      cv::putText(rgb, std::to_string(obs.index) + (obs.status == "ok" ? "" : " " + obs.status),
                  cv::Point(static_cast<int>(c.x()) + 12, static_cast<int>(c.y())), cv::FONT_HERSHEY_SIMPLEX, 0.6,
                  cv::Scalar(255, 220, 0), 2);
    }
  }
  WriteRgbImage(path.string(), rgb.cols, rgb.rows, rgb.data);
}

}  // namespace

std::string DetectSummary::BriefReport() const {
  return fmt::format("{} frames, {}/{} legs measured, {:.1f} s ({:.0f} ms per frame)", frames, legs_ok, legs, seconds,
                     frames ? 1e3 * seconds / frames : 0.0);
}

DetectSummary DetectDataset(const std::string& dataset_dir, const std::string& scene_file, const DetectorOptions& options,
                            const std::string& out_json, const std::string& overlay_dir,
                            const std::function<void(int, int)>& progress, int threads) {
  const std::string invalid = options.Validate();
  if (!invalid.empty()) throw InputError("detector options: " + invalid);
  const auto t0 = std::chrono::steady_clock::now();
  const fs::path dir(dataset_dir);
  const fs::path manifest_path = dir / "manifest.json";
  const json manifest = ReadJsonFile(manifest_path.string(), "sgcal-dataset");
  const json& frames = Field(manifest, "frames", manifest_path);
  if (!frames.is_array()) throw InputError(manifest_path.string(), "frames", "a list", frames.dump().substr(0, 40));
  const Scene scene = LoadSceneFile(scene_file.empty() ? (dir / "scene.yaml").string() : scene_file);
  if (!overlay_dir.empty()) {
    std::error_code ec;
    fs::create_directories(overlay_dir, ec);
    if (ec) throw InputError(fmt::format("--overlay {}: cannot create the folder ({})", overlay_dir, ec.message()));
  }
  DetectSummary summary;
  json out_frames = json::array();
  struct FrameResult {
    json frame;
    int legs = 0, legs_ok = 0;
  };
  // One frame: read, detect, describe. Frames are independent, so they run on
  // `threads` workers; the output is assembled in frame order (same bytes).
  auto process = [&](size_t f) {
    FrameResult r;
    const json& entry = frames[f];
    const std::string where = fmt::format("frames[{}]", f);
    const fs::path truth_path = dir / Field(entry, "truth", manifest_path, where + ".").get<std::string>();
    const fs::path image_path = dir / Field(entry, "image", manifest_path, where + ".").get<std::string>();
    const json frame = ReadJsonFile(truth_path.string());
    const json& cam_json = Field(frame, "camera", truth_path);
    const std::string cam_name = Field(cam_json, "name", truth_path, "camera.").get<std::string>();
    const Camera* nominal = nullptr;
    for (const Camera& c : scene.cameras)
      if (c.name == cam_name) nominal = &c;
    if (!nominal)
      throw InputError(truth_path.string(), "camera.name", "a camera of the scene", "'" + cam_name + "'");
    Camera cam = *nominal;
    cam.intrinsics = ReadIntrinsics(cam_json, truth_path);
    const json& q_json = Field(frame, "encoder_readings", truth_path);
    if (!q_json.is_array() || q_json.size() != 6)
      throw InputError(truth_path.string(), "encoder_readings", "6 numbers (m)", q_json.dump());
    PerLeg<double> q{};
    for (size_t j = 0; j < 6; ++j) q[j] = Number(q_json[j], truth_path, "encoder_readings");
    const GrayImage image = ReadGrayImage(image_path.string());
    if (image.width != cam.intrinsics.width || image.height != cam.intrinsics.height)
      throw InputError(image_path.string(), "size", fmt::format("{}x{} (camera '{}')", cam.intrinsics.width,
                                                                cam.intrinsics.height, cam_name),
                       fmt::format("{}x{}", image.width, image.height));
    // Grey levels on 0..255 whatever the bit depth, so edge thresholds mean the same everywhere.
    int bits = image.bits;
    if (frame.contains("image") && frame["image"].contains("bits") && frame["image"]["bits"].is_number_integer())
      bits = std::clamp(frame["image"]["bits"].get<int>(), 8, 16);
    cv::Mat grey(image.height, image.width, CV_32F);
    const float scale = 255.0f / static_cast<float>((1 << bits) - 1);
    for (int v = 0; v < image.height; ++v)
      for (int u = 0; u < image.width; ++u)
        grey.at<float>(v, u) = scale * image.values[static_cast<size_t>(v) * static_cast<size_t>(image.width) + static_cast<size_t>(u)];
    Prediction prediction;
    if (options.model_free)
      prediction.legs = FindParallelLinePairs(grey, cam.intrinsics);
    else
      prediction = PredictLegs(scene.platform, cam, q);
    const std::vector<LegObservation> legs = DetectLegs(grey, cam.intrinsics, prediction.legs, scene.platform.leg().radius_m, options);
    json legs_json = json::array();
    for (const LegObservation& obs : legs) {
      json l = {{"index", obs.index}, {"status", obs.status}};
      if (obs.status == "ok") {
        json lines = json::array(), h = json::array(), cov = json::array();
        for (size_t i = 0; i < 2; ++i) {
          lines.push_back(Vec(obs.lines[i].line));
          h.push_back(Vec(obs.h_camera[i]));
          cov.push_back({{"sigma_angle_rad", obs.lines[i].sigma_angle_rad}, {"sigma_offset_px", obs.lines[i].sigma_offset_px}});
        }
        l["lines_px"] = lines;
        l["h_camera"] = h;
        l["u_camera"] = Vec(obs.axis->u_camera);
        l["M_svd"] = Vec(obs.axis->M_svd);
        l["M_ls"] = obs.axis->M_ls ? Vec(*obs.axis->M_ls) : json(nullptr);
        l["edge_points"] = {obs.lines[0].points, obs.lines[1].points};
        l["rms_px"] = {obs.lines[0].rms_px, obs.lines[1].rms_px};
        l["line_uncertainty"] = cov;
        auto matrix = [](const auto& M) {
          json rows = json::array();
          for (int i = 0; i < M.rows(); ++i) {
            json one = json::array();
            for (int c = 0; c < M.cols(); ++c) one.push_back(M(i, c));
            rows.push_back(one);
          }
          return rows;
        };
        l["u_camera_covariance"] = matrix(Eigen::Matrix3d(obs.u_m_svd_covariance.topLeftCorner<3, 3>()));
        l["M_svd_covariance"] = matrix(Eigen::Matrix3d(obs.u_m_svd_covariance.bottomRightCorner<3, 3>()));
        l["M_ls_covariance"] = matrix(obs.m_ls_covariance);
        ++r.legs_ok;
      }
      ++r.legs;
      legs_json.push_back(l);
    }
    for (int leg : prediction.not_projected) {
      legs_json.push_back({{"index", leg}, {"status", "out_of_view"}});
      ++r.legs;
    }
    r.frame = json{{"id", frame.value("id", entry.value("id", ""))},
                          {"camera", cam_name},
                          {"camera_placement", frame.value("camera_placement", 0)},
                          {"pose_index", frame.value("pose_index", 0)},
                          {"shot_index", frame.value("shot_index", 0)},
                          {"encoder_readings", q_json},
                          {"image", entry["image"]},
                          {"legs", options.model_free ? json::array() : legs_json}};
    if (options.model_free) r.frame["cylinders"] = legs_json;  // not numbered legs: no model
    if (!overlay_dir.empty()) {
      cv::Mat grey8;
      grey.convertTo(grey8, CV_8U);
      WriteOverlay(fs::path(overlay_dir) / (r.frame["id"].get<std::string>() + ".png"), grey8, legs,
                   prediction.legs);
    }
      return r;
  };
  std::vector<FrameResult> results(frames.size());
  std::vector<std::exception_ptr> errors(frames.size());
  std::atomic<size_t> next{0};
  std::atomic<int> done{0};
  std::mutex progress_mutex;
  auto worker = [&] {
    for (size_t f = next++; f < frames.size(); f = next++) {
      try {
        results[f] = process(f);
      } catch (...) {
        errors[f] = std::current_exception();
      }
      const int n = ++done;
      if (progress) {
        std::lock_guard<std::mutex> lock(progress_mutex);
        progress(n, static_cast<int>(frames.size()));
      }
    }
  };
  {
    std::vector<std::thread> pool;
    for (int t = 1; t < std::max(1, threads); ++t) pool.emplace_back(worker);
    worker();
    for (std::thread& t : pool) t.join();
  }
  for (size_t f = 0; f < frames.size(); ++f) {
    if (errors[f]) std::rethrow_exception(errors[f]);  // the first failing frame, in order
    out_frames.push_back(std::move(results[f].frame));
    summary.legs += results[f].legs;
    summary.legs_ok += results[f].legs_ok;
    ++summary.frames;
  }
  const json out = {{"format", "sgcal-observations"}, {"version", 1}, {"detector", ToString(options.kind)},
                    // Relative to the observations file, so a folder of both can move (and same bytes every run).
                    {"dataset", fs::absolute(dir).lexically_normal()
                                    .lexically_relative(fs::absolute(fs::path(out_json)).parent_path().lexically_normal())
                                    .generic_string()},
                    {"frames", out_frames}};
  WriteTextFileAtomic(out_json, out.dump(2) + "\n");
  summary.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  return summary;
}

}  // namespace sgcal
