#include "io/observations.h"

#include <cmath>
#include <set>
#include <tuple>

#include <fmt/format.h>

#include "io/json_file.h"
#include "scenes/errors.h"

namespace sgcal {
namespace {

using nlohmann::json;

constexpr std::array<const char*, 5> kStatusNames = {"ok", "out_of_view", "occluded", "not_found", "inconsistent_width"};

LegAxisObservation ReadLeg(const JsonReader& r, const json& jl, const std::string& lp, int max_index) {
  LegAxisObservation o;
  o.leg = r.Integer(r.Get(jl, "index", lp), lp + ".index");
  if (o.leg < 1 || o.leg > max_index)
    throw InputError(r.file, lp + ".index", max_index == 6 ? "a leg 1..6" : "an index >= 1", std::to_string(o.leg));
  const std::string status = r.String(r.Get(jl, "status", lp), lp + ".status");
  const std::optional<LegStatus> s = ParseLegStatus(status);
  if (!s) throw InputError(r.file, lp + ".status", "ok, out_of_view, occluded, not_found or inconsistent_width", "'" + status + "'");
  o.status = *s;
  if (!o.ok()) {
    if (r.Has(jl, "reason") && !jl["reason"].is_null()) o.reason = r.String(jl["reason"], lp + ".reason");
    if (r.Has(jl, "contrast_grey")) o.contrast_grey = r.Number(jl["contrast_grey"], lp + ".contrast_grey");
    if (r.Has(jl, "image_noise_grey")) o.image_noise_grey = r.Number(jl["image_noise_grey"], lp + ".image_noise_grey");
    return o;
  }
  o.u_camera = r.Vector3(r.Get(jl, "u_camera", lp), lp + ".u_camera");
  if (std::abs(o.u_camera.norm() - 1.0) > 1e-6)
    throw InputError(r.file, lp + ".u_camera", "a unit vector", fmt::format("norm {:.9g}", o.u_camera.norm()));
  o.M_svd = r.Vector3(r.Get(jl, "M_svd", lp), lp + ".M_svd");
  const json& mls = r.Get(jl, "M_ls", lp);
  if (!mls.is_null()) o.M_ls = r.Vector3(mls, lp + ".M_ls");
  if (r.Has(jl, "u_camera_covariance")) o.u_covariance = r.Matrix3(jl["u_camera_covariance"], lp + ".u_camera_covariance");
  if (r.Has(jl, "M_svd_covariance")) o.M_svd_covariance = r.Matrix3(jl["M_svd_covariance"], lp + ".M_svd_covariance");
  if (r.Has(jl, "M_ls_covariance")) o.M_ls_covariance = r.Matrix3(jl["M_ls_covariance"], lp + ".M_ls_covariance");
  if (r.Has(jl, "h_camera_covariance") && !jl["h_camera_covariance"].is_null()) {
    const json& c = jl["h_camera_covariance"];
    const std::string cp = lp + ".h_camera_covariance";
    if (!c.is_array() || c.size() != 6) throw InputError(r.file, cp, "6 rows of 6 numbers", ShortJson(c));
    Eigen::Matrix<double, 6, 6> m;
    for (size_t i = 0; i < 6; ++i) {
      if (!c[i].is_array() || c[i].size() != 6)
        throw InputError(r.file, fmt::format("{}[{}]", cp, i), "6 numbers", ShortJson(c[i]));
      for (size_t k = 0; k < 6; ++k)
        m(static_cast<long>(i), static_cast<long>(k)) = r.Number(c[i][k], fmt::format("{}[{}][{}]", cp, i, k));
    }
    if ((m - m.transpose()).cwiseAbs().maxCoeff() > 1e-9 * std::max(1e-300, m.cwiseAbs().maxCoeff()))
      throw InputError(r.file, cp, "a symmetric matrix", "an asymmetric one");
    o.h_covariance = m;
  }
  for (auto [key, out] : {std::pair{"h_camera", &o.h_camera}, {"lines_px", &o.lines_px}}) {
    if (!r.Has(jl, key) || jl[key].is_null()) continue;
    const json& two = jl[key];
    if (!two.is_array() || two.size() != 2) throw InputError(r.file, lp + "." + key, "2 rows of 3 numbers", ShortJson(two));
    for (size_t i = 0; i < 2; ++i) out->push_back(r.Vector3(two[i], fmt::format("{}.{}[{}]", lp, key, i)));
  }
  if (r.Has(jl, "edge_points") && !jl["edge_points"].is_null()) {
    std::array<LineMeasurement, 2> m{};
    const json& n = jl["edge_points"];
    const json& rms = r.Get(jl, "rms_px", lp);
    if (!n.is_array() || n.size() != 2) throw InputError(r.file, lp + ".edge_points", "2 integers", ShortJson(n));
    if (!rms.is_array() || rms.size() != 2) throw InputError(r.file, lp + ".rms_px", "2 numbers", ShortJson(rms));
    for (size_t i = 0; i < 2; ++i) {
      m[i].edge_points = r.Integer(n[i], fmt::format("{}.edge_points[{}]", lp, i));
      m[i].rms_px = r.Number(rms[i], fmt::format("{}.rms_px[{}]", lp, i));
    }
    if (r.Has(jl, "line_uncertainty")) {
      const json& lu = jl["line_uncertainty"];
      if (!lu.is_array() || lu.size() != 2) throw InputError(r.file, lp + ".line_uncertainty", "2 objects", ShortJson(lu));
      for (size_t i = 0; i < 2; ++i) {
        const std::string up = fmt::format("{}.line_uncertainty[{}]", lp, i);
        m[i].sigma_angle_rad = r.Number(r.Get(lu[i], "sigma_angle_rad", up), up + ".sigma_angle_rad");
        m[i].sigma_offset_px = r.Number(r.Get(lu[i], "sigma_offset_px", up), up + ".sigma_offset_px");
      }
    }
    o.measured = m;
  }
  return o;
}

std::vector<LegAxisObservation> ReadLegs(const JsonReader& r, const json& legs, const std::string& path, int max_index) {
  if (!legs.is_array()) throw InputError(r.file, path, "an array", ShortJson(legs));
  std::vector<LegAxisObservation> out;
  std::set<int> seen;
  for (size_t l = 0; l < legs.size(); ++l) {
    const std::string lp = fmt::format("{}[{}]", path, l);
    LegAxisObservation o = ReadLeg(r, legs[l], lp, max_index);
    if (!seen.insert(o.leg).second)
      throw InputError(r.file, lp + ".index", "each leg once per frame", fmt::format("leg {} twice", o.leg));
    out.push_back(std::move(o));
  }
  return out;
}

json LegJson(const LegAxisObservation& o) {
  json l = {{"index", o.leg}, {"status", ToString(o.status)}};
  if (!o.ok()) {
    if (!o.reason.empty()) l["reason"] = o.reason;
    if (o.contrast_grey > 0.0 || o.image_noise_grey > 0.0) {
      l["contrast_grey"] = o.contrast_grey;
      l["image_noise_grey"] = o.image_noise_grey;
    }
    return l;
  }
  if (o.lines_px.size() == 2) l["lines_px"] = {ToJson(o.lines_px[0]), ToJson(o.lines_px[1])};
  if (o.h_camera.size() == 2) l["h_camera"] = {ToJson(o.h_camera[0]), ToJson(o.h_camera[1])};
  l["u_camera"] = ToJson(o.u_camera);
  l["M_ls"] = o.M_ls ? ToJson(*o.M_ls) : json(nullptr);
  l["M_svd"] = ToJson(o.M_svd);
  if (o.measured) {
    const auto& m = *o.measured;
    l["edge_points"] = {m[0].edge_points, m[1].edge_points};
    l["rms_px"] = {m[0].rms_px, m[1].rms_px};
    l["line_uncertainty"] = json::array();
    for (const LineMeasurement& line : m)
      l["line_uncertainty"].push_back({{"sigma_angle_rad", line.sigma_angle_rad}, {"sigma_offset_px", line.sigma_offset_px}});
  } else {
    l["edge_points"] = nullptr;  // not measured on an image (simulated)
    l["rms_px"] = nullptr;
  }
  l["u_camera_covariance"] = ToJson(o.u_covariance);
  l["M_svd_covariance"] = ToJson(o.M_svd_covariance);
  l["M_ls_covariance"] = ToJson(o.M_ls_covariance);
  if (o.h_covariance) {
    json rows = json::array();
    for (long i = 0; i < 6; ++i) {
      json row = json::array();
      for (long k = 0; k < 6; ++k) row.push_back((*o.h_covariance)(i, k));
      rows.push_back(row);
    }
    l["h_camera_covariance"] = rows;
  }
  return l;
}

}  // namespace

const char* ToString(AxisPoint p) { return p == AxisPoint::kLs ? "ls" : "svd"; }

AxisPoint ParseAxisPoint(const std::string& s) {
  if (s == "ls") return AxisPoint::kLs;
  if (s == "svd") return AxisPoint::kSvd;
  throw InputError(fmt::format("axis point: expected ls or svd, got '{}'", s));
}

const char* ToString(LegStatus s) { return kStatusNames[static_cast<size_t>(s)]; }

std::optional<LegStatus> ParseLegStatus(const std::string& s) {
  for (size_t i = 0; i < kStatusNames.size(); ++i)
    if (s == kStatusNames[i]) return static_cast<LegStatus>(i);
  return std::nullopt;
}

ObservationSet LoadObservations(const std::string& path) {
  const json root = ReadJsonFile(path);
  const JsonReader r{path};
  r.CheckFormat(root, "sgcal-observations", 1);
  ObservationSet set;
  if (r.Has(root, "detector") && root["detector"].is_string()) set.detector = root["detector"].get<std::string>();
  if (r.Has(root, "dataset") && root["dataset"].is_string()) set.dataset = root["dataset"].get<std::string>();
  const json& frames = r.Get(root, "frames", "");
  if (!frames.is_array()) throw InputError(path, "frames", "an array of frames", ShortJson(frames));
  if (frames.empty()) throw InputError(path, "frames", "at least one frame", "an empty array");
  std::set<std::tuple<int, int, int>> seen;
  for (size_t f = 0; f < frames.size(); ++f) {
    const std::string fp = fmt::format("frames[{}]", f);
    const json& jf = frames[f];
    FrameObservation fo;
    fo.id = r.Has(jf, "id") ? r.String(jf["id"], fp + ".id") : fp;
    fo.camera = r.String(r.Get(jf, "camera", fp), fp + ".camera");
    fo.camera_placement = r.Integer(r.Get(jf, "camera_placement", fp), fp + ".camera_placement");
    fo.pose_index = r.Integer(r.Get(jf, "pose_index", fp), fp + ".pose_index");
    fo.shot_index = r.Integer(r.Get(jf, "shot_index", fp), fp + ".shot_index");
    if (fo.camera_placement < 0) throw InputError(path, fp + ".camera_placement", "an index >= 0", std::to_string(fo.camera_placement));
    if (fo.pose_index < 0) throw InputError(path, fp + ".pose_index", "an index >= 0", std::to_string(fo.pose_index));
    if (!seen.insert({fo.camera_placement, fo.pose_index, fo.shot_index}).second)
      throw InputError(path, fp, "one frame per (camera_placement, pose_index, shot_index)",
                       fmt::format("a second frame ({}, {}, {})", fo.camera_placement, fo.pose_index, fo.shot_index));
    const json& q = r.Get(jf, "encoder_readings", fp);
    if (!q.is_array() || q.size() != 6) throw InputError(path, fp + ".encoder_readings", "6 numbers (m)", ShortJson(q));
    for (size_t j = 0; j < 6; ++j) fo.encoder_readings_m[j] = r.Number(q[j], fmt::format("{}.encoder_readings[{}]", fp, j));
    if (r.Has(jf, "image") && jf["image"].is_string()) fo.image = jf["image"].get<std::string>();
    fo.legs = ReadLegs(r, r.Get(jf, "legs", fp), fp + ".legs", 6);
    if (r.Has(jf, "cylinders")) {
      fo.cylinders = ReadLegs(r, jf["cylinders"], fp + ".cylinders", 1 << 20);
      set.model_free = true;
    }
    set.frames.push_back(std::move(fo));
  }
  return set;
}

json ObservationsJson(const ObservationSet& set) {
  json frames = json::array();
  for (const FrameObservation& f : set.frames) {
    json legs = json::array(), cylinders = json::array();
    for (const LegAxisObservation& o : f.legs) legs.push_back(LegJson(o));
    for (const LegAxisObservation& o : f.cylinders) cylinders.push_back(LegJson(o));
    json q = json::array();
    for (double v : f.encoder_readings_m) q.push_back(v);
    json frame = {{"id", f.id},
                  {"camera", f.camera},
                  {"camera_placement", f.camera_placement},
                  {"pose_index", f.pose_index},
                  {"shot_index", f.shot_index},
                  {"encoder_readings", q},
                  {"legs", legs}};
    if (!f.image.empty()) frame["image"] = f.image;
    if (set.model_free) frame["cylinders"] = cylinders;
    frames.push_back(frame);
  }
  json root = {{"format", "sgcal-observations"}, {"version", 1}, {"detector", set.detector}, {"frames", frames}};
  if (!set.dataset.empty()) root["dataset"] = set.dataset;
  return root;
}

void SaveObservations(const ObservationSet& set, const std::string& path) {
  WriteTextFileAtomic(path, ObservationsJson(set).dump(2) + "\n");
}

}  // namespace sgcal
