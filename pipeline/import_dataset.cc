#include "pipeline/import_dataset.h"

#include <cmath>
#include <filesystem>
#include <fstream>
#include <map>
#include <set>
#include <sstream>
#include <tuple>

#include <fmt/format.h>
#include <opencv2/core.hpp>

#include "io/dataset_file.h"
#include "io/image_io.h"
#include "io/json_file.h"
#include "scenes/errors.h"
#include "scenes/scene_yaml.h"

namespace sgcal {
namespace {

namespace fs = std::filesystem;

struct CsvRow {
  int line = 0;
  std::string image;
  int placement = 0, pose = 0, shot = 0;
  PerLeg<double> q{};
};

std::vector<std::string> SplitCsvLine(const std::string& line) {
  std::vector<std::string> cells;
  std::string cell;
  std::stringstream ss(line);
  while (std::getline(ss, cell, ',')) {
    const auto b = cell.find_first_not_of(" \t\r"), e = cell.find_last_not_of(" \t\r");
    cells.push_back(b == std::string::npos ? "" : cell.substr(b, e - b + 1));
  }
  if (!line.empty() && line.back() == ',') cells.push_back("");
  return cells;
}

std::vector<CsvRow> ReadEncoderCsv(const std::string& path) {
  std::error_code ec;
  if (!fs::exists(path, ec)) throw InputError(fmt::format("{}: cannot open (expected a CSV of encoder readings)", path));
  if (!fs::is_regular_file(path, ec)) throw InputError(fmt::format("{}: not a regular file (expected a CSV of encoder readings)", path));
  std::ifstream in(path);
  if (!in) throw InputError(fmt::format("{}: cannot open (expected a CSV of encoder readings)", path));
  std::string line;
  int line_no = 0;
  std::map<std::string, size_t> column;
  while (column.empty() && std::getline(in, line)) {
    ++line_no;
    if (line.find_first_not_of(" \t\r") == std::string::npos || line[0] == '#') continue;
    const std::vector<std::string> head = SplitCsvLine(line);
    for (size_t i = 0; i < head.size(); ++i) column[head[i]] = i;
  }
  const std::vector<std::string> required = {"image", "camera_placement", "pose_index", "shot_index", "q1_m", "q2_m",
                                             "q3_m",  "q4_m",             "q5_m",       "q6_m"};
  for (const std::string& c : required)
    if (!column.count(c))
      throw InputError(path, "header", "the columns image, camera_placement, pose_index, shot_index, q1_m..q6_m",
                       fmt::format("no column '{}'", c));
  std::vector<CsvRow> rows;
  while (std::getline(in, line)) {
    ++line_no;
    if (line.find_first_not_of(" \t\r") == std::string::npos || line[0] == '#') continue;
    const std::vector<std::string> cells = SplitCsvLine(line);
    auto cell = [&](const std::string& name) -> const std::string& {
      const size_t i = column.at(name);
      if (i >= cells.size())
        throw InputError(path, fmt::format("line {}, column '{}'", line_no, name), "a value", "nothing (short row)");
      return cells[i];
    };
    auto integer = [&](const std::string& name) {
      const std::string& s = cell(name);
      size_t used = 0;
      long v = -1;
      try {
        v = std::stol(s, &used);
      } catch (const std::exception&) {
        used = 0;
      }
      if (used != s.size() || v < 0 || v > 1000000)
        throw InputError(path, fmt::format("line {}, column '{}'", line_no, name), "an index 0..1000000", "'" + s + "'");
      return static_cast<int>(v);
    };
    CsvRow r;
    r.line = line_no;
    r.image = cell("image");
    if (r.image.empty()) throw InputError(path, fmt::format("line {}, column 'image'", line_no), "a file name", "nothing");
    r.placement = integer("camera_placement");
    r.pose = integer("pose_index");
    r.shot = integer("shot_index");
    for (size_t j = 0; j < 6; ++j) {
      const std::string name = fmt::format("q{}_m", j + 1);
      const std::string& s = cell(name);
      size_t used = 0;
      double v = NAN;
      try {
        v = std::stod(s, &used);
      } catch (const std::exception&) {
        used = 0;
      }
      if (used != s.size() || !std::isfinite(v))
        throw InputError(path, fmt::format("line {}, column '{}'", line_no, name), "a finite number (m)", "'" + s + "'");
      r.q[j] = v;
    }
    rows.push_back(r);
  }
  if (rows.empty()) throw InputError(path, "rows", "at least one image", "none");
  return rows;
}

}  // namespace

std::string ImportOptions::Validate() const {
  if (images_dir.empty()) return "images: expected a folder";
  if (encoders_csv.empty()) return "encoders: expected a CSV file";
  if (camera_file.empty()) return "camera: expected a cv::FileStorage YAML or JSON file";
  if (placements.empty()) return "placements: expected the camera name of each placement";
  for (const std::string& p : placements)
    if (const std::string bad = PortableNameProblem(p); !bad.empty())
      return fmt::format("placements: expected {}, got {}", kPortableNameRule, bad);
  return "";
}

std::string ImportSummary::BriefReport() const {
  return fmt::format("{} frames from {} placements and {} poses, camera {}x{} fx {:.2f} fy {:.2f} px{}", frames,
                     placements, poses, intrinsics.width, intrinsics.height, intrinsics.fx, intrinsics.fy,
                     intrinsics.has_distortion() ? ", with distortion" : "");
}

PinholeIntrinsics ReadOpenCvCamera(const std::string& path) {
  if (!fs::is_regular_file(path)) throw InputError(fmt::format("{}: cannot open (expected a camera file)", path));
  cv::FileStorage fsr;
  try {
    fsr.open(path, cv::FileStorage::READ);
  } catch (const cv::Exception& e) {
    throw InputError(fmt::format("{}: not a cv::FileStorage YAML/JSON file ({})", path, e.err));
  }
  if (!fsr.isOpened()) throw InputError(fmt::format("{}: not a cv::FileStorage YAML/JSON file", path));
  cv::Mat K, d;
  int width = 0, height = 0;
  try {
    fsr["camera_matrix"] >> K;
    fsr["distortion_coefficients"] >> d;
    if (!fsr["image_width"].empty()) fsr["image_width"] >> width;
    if (!fsr["image_height"].empty()) fsr["image_height"] >> height;
  } catch (const cv::Exception& e) {
    throw InputError(fmt::format("{}: unreadable camera fields ({})", path, e.err));
  }
  if (K.empty() || K.rows != 3 || K.cols != 3)
    throw InputError(path, "camera_matrix", "a 3x3 matrix", K.empty() ? "nothing" : fmt::format("{}x{}", K.rows, K.cols));
  K.convertTo(K, CV_64F);
  PinholeIntrinsics k;
  k.fx = K.at<double>(0, 0);
  k.fy = K.at<double>(1, 1);
  k.cx = K.at<double>(0, 2);
  k.cy = K.at<double>(1, 2);
  if (K.at<double>(0, 1) != 0.0 || K.at<double>(1, 0) != 0.0 || K.at<double>(2, 0) != 0.0 || K.at<double>(2, 1) != 0.0 ||
      K.at<double>(2, 2) != 1.0)
    throw InputError(path, "camera_matrix", "[[fx, 0, cx], [0, fy, cy], [0, 0, 1]] (no skew)", "other entries");
  if (!d.empty()) {
    d.convertTo(d, CV_64F);
    const size_t n = d.total();
    if (n != 4 && n != 5 && n != 8 && n != 12 && n != 14)
      throw InputError(path, "distortion_coefficients", "4, 5, 8, 12 or 14 values (OpenCV's)", std::to_string(n));
    for (size_t i = 0; i < n; ++i) {
      const double v = d.at<double>(static_cast<int>(i));
      if (i < 5)
        k.distortion[i] = v;
      else if (v != 0.0)
        throw InputError(path, fmt::format("distortion_coefficients[{}]", i),
                         "0 (sgcal models k1, k2, p1, p2, k3 only)", fmt::format("{}", v));
    }
  }
  k.width = width;
  k.height = height;
  return k;
}

ImportSummary ImportDataset(const ImportOptions& o, const Scene* scene, const std::string& out_dir) {
  if (std::string e = o.Validate(); !e.empty()) throw InputError("import: " + e);
  if (!fs::is_directory(o.images_dir))
    throw InputError(fmt::format("--images {}: expected a folder of images", o.images_dir));
  const std::vector<CsvRow> rows = ReadEncoderCsv(o.encoders_csv);
  ImportSummary summary;
  summary.intrinsics = ReadOpenCvCamera(o.camera_file);
  const fs::path out(out_dir);
  DatasetManifest manifest;
  manifest.scene = "scene.yaml";
  std::set<std::tuple<int, int, int>> seen;
  std::set<int> poses, placements;
  for (const CsvRow& r : rows) {
    const std::string where = fmt::format("line {}", r.line);
    if (r.placement >= static_cast<int>(o.placements.size()))
      throw InputError(o.encoders_csv, where + ", column 'camera_placement'",
                       fmt::format("a placement 0..{} (--placements)", o.placements.size() - 1), std::to_string(r.placement));
    if (!seen.insert({r.placement, r.pose, r.shot}).second)
      throw InputError(o.encoders_csv, where, "one image per (camera_placement, pose_index, shot_index)",
                       fmt::format("a second row ({}, {}, {})", r.placement, r.pose, r.shot));
    const std::string camera = o.placements[static_cast<size_t>(r.placement)];
    const fs::path image_in = fs::path(o.images_dir) / r.image;
    if (!fs::is_regular_file(image_in))
      throw InputError(o.encoders_csv, where + ", column 'image'", "an image file in " + o.images_dir, "'" + r.image + "'");
    const GrayImage image = ReadGrayImage(image_in.string());
    PinholeIntrinsics& k = summary.intrinsics;
    if (k.width == 0 && k.height == 0) {
      k.width = image.width;
      k.height = image.height;
      if (const std::string invalid = k.Validate(); !invalid.empty())
        throw InputError(o.camera_file + ": field 'camera_matrix': " + invalid);
    }
    if (image.width != k.width || image.height != k.height)
      throw InputError(image_in.string(), "size", fmt::format("{}x{} (the camera file's)", k.width, k.height),
                       fmt::format("{}x{}", image.width, image.height));
    FrameInfo f;
    f.id = fmt::format("{}_p{:03d}_s{}", camera, r.pose, r.shot);
    f.camera_name = camera;
    f.intrinsics = k;
    f.camera_placement = r.placement;
    f.pose_index = r.pose;
    f.shot_index = r.shot;
    f.encoder_readings_m = r.q;
    f.image_bits = image.bits;
    const std::string image_rel = fmt::format("images/{}/p{:03d}_s{}.png", camera, r.pose, r.shot);
    const std::string frame_rel = fmt::format("frames/{}.json", f.id);
    fs::create_directories(out / "images" / camera);
    fs::create_directories(out / "frames");
    ImageMetadata meta;
    meta.K = k.K();
    meta.description = f.id;
    WriteGrayImage((out / image_rel).string(), image.width, image.height, image.values, image.bits, meta);
    nlohmann::json frame = FrameInfoJson(f, "sgcal-frame");
    frame["image"] = {{"path", image_rel}, {"bits", image.bits}, {"source", r.image}};
    WriteTextFileAtomic((out / frame_rel).string(), frame.dump(2) + "\n");
    DatasetEntry e;
    e.id = f.id;
    e.image = image_rel;
    e.frame = frame_rel;
    e.frame_is_truth = false;
    e.camera = camera;
    e.camera_placement = r.placement;
    e.pose_index = r.pose;
    e.shot_index = r.shot;
    manifest.frames.push_back(e);
    poses.insert(r.pose);
    placements.insert(r.placement);
  }
  if (const std::string invalid = summary.intrinsics.Validate(); !invalid.empty())
    throw InputError(o.camera_file + ": field 'camera_matrix': " + invalid);
  if (scene) WriteTextFileAtomic((out / "scene.yaml").string(), SceneToYaml(*scene));
  WriteTextFileAtomic((out / "manifest.json").string(), DatasetManifestJson(manifest).dump(2) + "\n");
  summary.frames = static_cast<int>(manifest.frames.size());
  summary.poses = static_cast<int>(poses.size());
  summary.placements = static_cast<int>(placements.size());
  return summary;
}

}  // namespace sgcal
