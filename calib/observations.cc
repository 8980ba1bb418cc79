#include "calib/observations.h"

#include <algorithm>
#include <cmath>
#include <fstream>
#include <set>
#include <sstream>

#include <fmt/format.h>
#include <nlohmann/json.hpp>

#include "render/image_io.h"
#include "scenes/errors.h"

namespace sgcal {
namespace {

using nlohmann::json;

std::string Short(const json& j) {
  std::string s = j.dump();
  return s.size() > 60 ? s.substr(0, 57) + "..." : s;
}

struct Reader {
  const std::string& file;

  const json& Get(const json& j, const std::string& key, const std::string& path) const {
    if (!j.is_object()) throw InputError(file, path, "an object", Short(j));
    auto it = j.find(key);
    if (it == j.end()) throw InputError(file, path + (path.empty() ? "" : ".") + key, "the field", "nothing (missing)");
    return *it;
  }
  double Number(const json& j, const std::string& path) const {
    if (!j.is_number()) throw InputError(file, path, "a number", Short(j));
    const double v = j.get<double>();
    if (!std::isfinite(v)) throw InputError(file, path, "a finite number", Short(j));
    return v;
  }
  int Integer(const json& j, const std::string& path) const {
    if (!j.is_number_integer()) throw InputError(file, path, "an integer", Short(j));
    return j.get<int>();
  }
  std::string String(const json& j, const std::string& path) const {
    if (!j.is_string()) throw InputError(file, path, "a string", Short(j));
    return j.get<std::string>();
  }
  Vec3 Vector3(const json& j, const std::string& path) const {
    if (!j.is_array() || j.size() != 3) throw InputError(file, path, "3 numbers", Short(j));
    Vec3 v;
    for (int i = 0; i < 3; ++i) v[i] = Number(j[static_cast<size_t>(i)], fmt::format("{}[{}]", path, i));
    return v;
  }
  Eigen::Matrix3d Matrix3(const json& j, const std::string& path) const {
    if (!j.is_array() || j.size() != 3) throw InputError(file, path, "3 rows of 3 numbers", Short(j));
    Eigen::Matrix3d m;
    for (int r = 0; r < 3; ++r) m.row(r) = Vector3(j[static_cast<size_t>(r)], fmt::format("{}[{}]", path, r)).transpose();
    return m;
  }
};

json ToJson(const Vec3& v) { return json::array({v.x(), v.y(), v.z()}); }
json ToJson(const Eigen::Matrix3d& m) {
  json rows = json::array();
  for (int r = 0; r < 3; ++r) rows.push_back(json::array({m(r, 0), m(r, 1), m(r, 2)}));
  return rows;
}

}  // namespace

const char* ToString(AxisPoint p) { return p == AxisPoint::kLs ? "ls" : "svd"; }

AxisPoint ParseAxisPoint(const std::string& s) {
  if (s == "ls") return AxisPoint::kLs;
  if (s == "svd") return AxisPoint::kSvd;
  throw InputError(fmt::format("axis point: expected ls or svd, got '{}'", s));
}

ObservationSet LoadObservations(const std::string& path) {
  const json root = ReadJsonFile(path);
  const Reader r{path};
  if (!root.is_object()) throw InputError(path, "(top level)", "an object", Short(root));
  const std::string format = r.String(r.Get(root, "format", ""), "format");
  if (format != "sgcal-observations") throw InputError(path, "format", "\"sgcal-observations\"", "\"" + format + "\"");
  const int version = r.Integer(r.Get(root, "version", ""), "version");
  if (version != 1) throw InputError(path, "version", "1", std::to_string(version));
  ObservationSet set;
  if (root.contains("detector") && root["detector"].is_string()) set.detector = root["detector"].get<std::string>();
  const json& frames = r.Get(root, "frames", "");
  if (!frames.is_array()) throw InputError(path, "frames", "an array of frames", Short(frames));
  if (frames.empty()) throw InputError(path, "frames", "at least one frame", "an empty array");
  std::set<std::tuple<int, int, int>> seen;
  for (size_t f = 0; f < frames.size(); ++f) {
    const std::string fp = fmt::format("frames[{}]", f);
    const json& jf = frames[f];
    FrameObservation fo;
    fo.id = jf.is_object() && jf.contains("id") && jf["id"].is_string() ? jf["id"].get<std::string>() : fp;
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
    if (!q.is_array() || q.size() != 6) throw InputError(path, fp + ".encoder_readings", "6 numbers (m)", Short(q));
    for (size_t j = 0; j < 6; ++j) fo.encoder_readings_m[j] = r.Number(q[j], fmt::format("{}.encoder_readings[{}]", fp, j));
    const json& legs = r.Get(jf, "legs", fp);
    if (!legs.is_array()) throw InputError(path, fp + ".legs", "an array", Short(legs));
    std::set<int> leg_seen;
    for (size_t l = 0; l < legs.size(); ++l) {
      const std::string lp = fmt::format("{}.legs[{}]", fp, l);
      const json& jl = legs[l];
      LegAxisObservation o;
      o.leg = r.Integer(r.Get(jl, "index", lp), lp + ".index");
      if (o.leg < 1 || o.leg > 6) throw InputError(path, lp + ".index", "a leg 1..6", std::to_string(o.leg));
      if (!leg_seen.insert(o.leg).second) throw InputError(path, lp + ".index", "each leg once per frame", fmt::format("leg {} twice", o.leg));
      o.status = r.String(r.Get(jl, "status", lp), lp + ".status");
      if (o.status == "ok") {
        o.u_camera = r.Vector3(r.Get(jl, "u_camera", lp), lp + ".u_camera");
        if (std::abs(o.u_camera.norm() - 1.0) > 1e-6)
          throw InputError(path, lp + ".u_camera", "a unit vector", fmt::format("norm {:.9g}", o.u_camera.norm()));
        o.M_svd = r.Vector3(r.Get(jl, "M_svd", lp), lp + ".M_svd");
        const json& mls = r.Get(jl, "M_ls", lp);
        if (!mls.is_null()) o.M_ls = r.Vector3(mls, lp + ".M_ls");
        if (jl.contains("u_camera_covariance")) o.u_covariance = r.Matrix3(jl["u_camera_covariance"], lp + ".u_camera_covariance");
        if (jl.contains("M_svd_covariance")) o.M_svd_covariance = r.Matrix3(jl["M_svd_covariance"], lp + ".M_svd_covariance");
        if (jl.contains("M_ls_covariance")) o.M_ls_covariance = r.Matrix3(jl["M_ls_covariance"], lp + ".M_ls_covariance");
        if (jl.contains("h_camera") && jl["h_camera"].is_array() && jl["h_camera"].size() == 2)
          for (size_t i = 0; i < 2; ++i) o.h_camera.push_back(r.Vector3(jl["h_camera"][i], fmt::format("{}.h_camera[{}]", lp, i)));
        if (jl.contains("lines_px") && jl["lines_px"].is_array() && jl["lines_px"].size() == 2)
          for (size_t i = 0; i < 2; ++i) o.lines_px.push_back(r.Vector3(jl["lines_px"][i], fmt::format("{}.lines_px[{}]", lp, i)));
      }
      fo.legs.push_back(std::move(o));
    }
    set.frames.push_back(std::move(fo));
  }
  return set;
}

void SaveObservations(const ObservationSet& set, const std::string& path) {
  json frames = json::array();
  for (const FrameObservation& f : set.frames) {
    json legs = json::array();
    for (const LegAxisObservation& o : f.legs) {
      json l = {{"index", o.leg}, {"status", o.status}};
      if (o.status == "ok") {
        if (o.lines_px.size() == 2) l["lines_px"] = {ToJson(o.lines_px[0]), ToJson(o.lines_px[1])};
        if (o.h_camera.size() == 2) l["h_camera"] = {ToJson(o.h_camera[0]), ToJson(o.h_camera[1])};
        l["u_camera"] = ToJson(o.u_camera);
        l["M_ls"] = o.M_ls ? ToJson(*o.M_ls) : json(nullptr);
        l["M_svd"] = ToJson(o.M_svd);
        l["edge_points"] = json::array({0, 0});
        l["rms_px"] = json::array({0.0, 0.0});
        l["u_camera_covariance"] = ToJson(o.u_covariance);
        l["M_svd_covariance"] = ToJson(o.M_svd_covariance);
        l["M_ls_covariance"] = ToJson(o.M_ls_covariance);
      }
      legs.push_back(l);
    }
    json q = json::array();
    for (double v : f.encoder_readings_m) q.push_back(v);
    frames.push_back({{"id", f.id},
                      {"camera", f.camera},
                      {"camera_placement", f.camera_placement},
                      {"pose_index", f.pose_index},
                      {"shot_index", f.shot_index},
                      {"encoder_readings", q},
                      {"legs", legs}});
  }
  const json root = {{"format", "sgcal-observations"}, {"version", 1}, {"detector", set.detector}, {"frames", frames}};
  WriteTextFileAtomic(path, root.dump(2) + "\n");
}

std::vector<PlacementMeasurements> GroupByPose(const ObservationSet& set, AxisPoint which,
                                               const std::string& source_name) {
  struct Acc {
    Vec3 u = Vec3::Zero(), M = Vec3::Zero();
    Eigen::Matrix3d cu = Eigen::Matrix3d::Zero(), cm = Eigen::Matrix3d::Zero();
    Vec3 h1 = Vec3::Zero(), h2 = Vec3::Zero();
    int n = 0, nh = 0;
  };
  struct PoseAcc {
    PerLeg<double> q{};
    int shots = 0;
    PerLeg<Acc> legs{};
  };
  std::map<int, std::pair<std::string, std::map<int, PoseAcc>>> by_placement;
  for (const FrameObservation& f : set.frames) {
    auto [it, inserted] = by_placement.try_emplace(f.camera_placement, f.camera, std::map<int, PoseAcc>{});
    if (!inserted && it->second.first != f.camera)
      throw InputError(source_name, "frames '" + f.id + "'.camera",
                       fmt::format("camera '{}' like the other frames of placement {}", it->second.first, f.camera_placement),
                       "'" + f.camera + "'");
    PoseAcc& p = it->second.second[f.pose_index];
    for (size_t j = 0; j < 6; ++j) p.q[j] += f.encoder_readings_m[j];
    ++p.shots;
    for (const LegAxisObservation& o : f.legs) {
      if (o.status != "ok") continue;
      Acc& a = p.legs[static_cast<size_t>(o.leg - 1)];
      // Shots of one pose all point the same way; guard against a flipped sign anyway.
      const Vec3 u = (a.n > 0 && a.u.dot(o.u_camera) < 0.0) ? Vec3(-o.u_camera) : o.u_camera;
      a.u += u;
      a.M += o.M(which);
      a.cu += o.u_covariance;
      a.cm += o.M_covariance(which);
      if (o.h_camera.size() == 2) {
        a.h1 += o.h_camera[0].normalized();
        a.h2 += o.h_camera[1].normalized();
        ++a.nh;
      }
      ++a.n;
    }
  }
  std::vector<PlacementMeasurements> out;
  for (auto& [placement, cam_poses] : by_placement) {
    PlacementMeasurements pm;
    pm.placement = placement;
    pm.camera = cam_poses.first;
    for (auto& [k, p] : cam_poses.second) {
      PoseMeasurement m;
      m.pose_index = k;
      for (size_t j = 0; j < 6; ++j) {
        m.encoder_m[j] = p.q[j] / p.shots;
        const Acc& a = p.legs[j];
        if (a.n == 0) continue;
        AxisMeasurement am;
        am.u = a.u.normalized();
        am.M = a.M / a.n;
        // Mean of n shots: covariance of one shot / n (shots are independent).
        am.u_covariance = a.cu / (static_cast<double>(a.n) * a.n);
        am.M_covariance = a.cm / (static_cast<double>(a.n) * a.n);
        am.shots = a.n;
        if (a.nh == a.n) {
          am.h = {a.h1.normalized(), a.h2.normalized()};
          am.has_h = true;
        }
        m.legs[j] = am;
      }
      pm.poses.push_back(m);
    }
    out.push_back(std::move(pm));
  }
  return out;
}

}  // namespace sgcal
