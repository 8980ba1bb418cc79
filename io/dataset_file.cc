#include "io/dataset_file.h"

#include <filesystem>

#include <fmt/format.h>

#include "io/json_file.h"
#include "scenes/errors.h"

namespace sgcal {

namespace fs = std::filesystem;
using nlohmann::json;

std::string DatasetManifest::manifest_path() const { return (fs::path(dir) / "manifest.json").string(); }
std::string DatasetManifest::Path(const std::string& relative) const { return (fs::path(dir) / relative).string(); }

DatasetManifest ReadDatasetManifest(const std::string& dataset_dir) {
  DatasetManifest m;
  m.dir = dataset_dir;
  const std::string path = m.manifest_path();
  const json root = ReadJsonFile(path, "sgcal-dataset");
  const JsonReader r{path};
  if (r.Has(root, "seed") && root["seed"].is_number_unsigned()) m.seed = root["seed"].get<std::uint64_t>();
  m.scene = r.Has(root, "scene") ? r.String(root["scene"], "scene") : "scene.yaml";
  if (r.Has(root, "joint_clearance_m")) {
    m.joint_clearance_m = r.Number(root["joint_clearance_m"], "joint_clearance_m");
    if (!(m.joint_clearance_m >= 0.0))
      throw InputError(path, "joint_clearance_m", "a clearance >= 0 m", ShortJson(root["joint_clearance_m"]));
  }
  const json& frames = r.Get(root, "frames", "");
  if (!frames.is_array()) throw InputError(path, "frames", "a list", ShortJson(frames, 40));
  for (size_t f = 0; f < frames.size(); ++f) {
    const std::string fp = fmt::format("frames[{}]", f);
    const json& jf = frames[f];
    DatasetEntry e;
    e.image = r.String(r.Get(jf, "image", fp), fp + ".image");
    if (r.Has(jf, "frame")) {
      e.frame = r.String(jf["frame"], fp + ".frame");
      e.frame_is_truth = false;
    } else {
      e.frame = r.String(r.Get(jf, "truth", fp), fp + ".truth");
    }
    e.id = r.Has(jf, "id") ? r.Name(jf["id"], fp + ".id") : "";
    if (r.Has(jf, "camera")) e.camera = r.Name(jf["camera"], fp + ".camera");
    if (r.Has(jf, "camera_placement")) e.camera_placement = r.Integer(jf["camera_placement"], fp + ".camera_placement");
    if (r.Has(jf, "pose_index")) e.pose_index = r.Integer(jf["pose_index"], fp + ".pose_index");
    if (r.Has(jf, "shot_index")) e.shot_index = r.Integer(jf["shot_index"], fp + ".shot_index");
    for (auto [key, field] : {std::pair{"depth", &e.depth}, {"mask", &e.mask}, {"exr", &e.exr}})
      if (r.Has(jf, key)) *field = r.String(jf[key], fp + "." + key);
    m.frames.push_back(std::move(e));
  }
  return m;
}

json DatasetManifestJson(const DatasetManifest& m) {
  json frames = json::array();
  for (const DatasetEntry& e : m.frames) {
    json entry = {{"id", e.id},
                  {"image", e.image},
                  {e.frame_is_truth ? "truth" : "frame", e.frame},
                  {"camera", e.camera},
                  {"camera_placement", e.camera_placement},
                  {"pose_index", e.pose_index},
                  {"shot_index", e.shot_index}};
    for (auto [key, field] : {std::pair{"depth", &e.depth}, {"mask", &e.mask}, {"exr", &e.exr}})
      if (!field->empty()) entry[key] = *field;
    frames.push_back(entry);
  }
  json out = {{"format", "sgcal-dataset"}, {"version", 1}, {"seed", m.seed}, {"scene", m.scene}};
  if (m.joint_clearance_m > 0.0) out["joint_clearance_m"] = m.joint_clearance_m;
  out["frames"] = frames;
  return out;
}

FrameInfo ReadFrameInfo(const std::string& path) {
  const json root = ReadJsonFile(path);
  const JsonReader r{path};
  FrameInfo f;
  if (!root.is_object()) throw InputError(path, "(top level)", "an object", ShortJson(root));
  f.id = r.Has(root, "id") ? r.Name(root["id"], "id") : "";
  const json& cam = r.Get(root, "camera", "");
  f.camera_name = r.Name(r.Get(cam, "name", "camera"), "camera.name");
  const Eigen::Matrix3d K = r.Matrix3(r.Get(cam, "K", "camera"), "camera.K");
  PinholeIntrinsics& k = f.intrinsics;
  k.fx = K(0, 0);
  k.cx = K(0, 2);
  k.fy = K(1, 1);
  k.cy = K(1, 2);
  k.width = r.Integer(r.Get(cam, "width", "camera"), "camera.width");
  k.height = r.Integer(r.Get(cam, "height", "camera"), "camera.height");
  if (r.Has(cam, "distortion")) {
    const json& d = cam["distortion"];
    if (!d.is_array() || d.size() != 5) throw InputError(path, "camera.distortion", "5 numbers (k1, k2, p1, p2, k3)", ShortJson(d));
    for (size_t i = 0; i < 5; ++i) k.distortion[i] = r.Number(d[i], fmt::format("camera.distortion[{}]", i));
  }
  if (const std::string invalid = k.Validate(); !invalid.empty()) throw InputError(path + ": field 'camera': " + invalid);
  f.camera_placement = r.Integer(r.Get(root, "camera_placement", ""), "camera_placement");
  f.pose_index = r.Integer(r.Get(root, "pose_index", ""), "pose_index");
  f.shot_index = r.Integer(r.Get(root, "shot_index", ""), "shot_index");
  for (auto [name, v] : {std::pair{"camera_placement", f.camera_placement}, {"pose_index", f.pose_index}, {"shot_index", f.shot_index}})
    if (v < 0) throw InputError(path, name, "an index >= 0", std::to_string(v));
  const json& q = r.Get(root, "encoder_readings", "");
  if (!q.is_array() || q.size() != 6) throw InputError(path, "encoder_readings", "6 numbers (m)", ShortJson(q));
  for (size_t j = 0; j < 6; ++j) f.encoder_readings_m[j] = r.Number(q[j], fmt::format("encoder_readings[{}]", j));
  if (r.Has(root, "image") && r.Has(root["image"], "bits")) {
    const int bits = r.Integer(root["image"]["bits"], "image.bits");
    if (bits < 1 || bits > 16) throw InputError(path, "image.bits", "1..16", std::to_string(bits));
    f.image_bits = bits;
  }
  return f;
}

json CameraJson(const std::string& name, const PinholeIntrinsics& k) {
  const auto& d = k.distortion;
  return {{"name", name},
          {"K", ToJson(k.K())},
          {"distortion", {d[0], d[1], d[2], d[3], d[4]}},
          {"width", k.width},
          {"height", k.height}};
}

json FrameInfoJson(const FrameInfo& f, const std::string& format) {
  json q = json::array();
  for (double v : f.encoder_readings_m) q.push_back(v);
  return {{"format", format},
          {"version", 1},
          {"id", f.id},
          {"camera", CameraJson(f.camera_name, f.intrinsics)},
          {"camera_placement", f.camera_placement},
          {"pose_index", f.pose_index},
          {"shot_index", f.shot_index},
          {"encoder_readings", q}};
}

}  // namespace sgcal
