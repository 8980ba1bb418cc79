#include "calib/measurements.h"

#include <map>

#include <fmt/format.h>

#include "calib/outline_plane_covariance.h"
#include "scenes/errors.h"

namespace sgcal {

std::vector<PlacementMeasurements> GroupByPose(const ObservationSet& set, AxisPoint which,
                                               const std::string& source_name) {
  struct Acc {
    Vec3 u = Vec3::Zero(), M = Vec3::Zero();
    Eigen::Matrix3d cu = Eigen::Matrix3d::Zero(), cm = Eigen::Matrix3d::Zero();
    Vec3 h1 = Vec3::Zero(), h2 = Vec3::Zero();
    int n = 0, nh = 0, nhc = 0;
    bool measured = false;
    Eigen::Matrix<double, 6, 6> ch = Eigen::Matrix<double, 6, 6>::Zero();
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
      if (!o.ok()) continue;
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
        if (o.h_covariance) {
          a.ch += *o.h_covariance;
          ++a.nhc;
        }
      }
      a.measured = a.measured || o.measured.has_value();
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
        am.from_detector = a.measured;
        if (a.nh == a.n) {
          am.h = {a.h1.normalized(), a.h2.normalized()};
          am.has_h = true;
          if (a.nhc == a.n) {  // the detector's own, from the lines: mean of n shots
            am.h_covariance = a.ch / (static_cast<double>(a.n) * a.n);
            am.has_h_covariance = true;
            am.h_covariance_from_lines = true;
          } else if (const auto c = OutlinePlaneCovariance(am.u, am.M, am.h, am.u_covariance, am.M_covariance)) {
            am.h_covariance = *c;
            am.has_h_covariance = true;
          }
        }
        m.legs[j] = am;
      }
      pm.poses.push_back(m);
    }
    out.push_back(std::move(pm));
  }
  return out;
}


void CheckObservationsAgainstScene(const ObservationSet& set, const Scene& scene, const std::string& file) {
  for (size_t f = 0; f < set.frames.size(); ++f) {
    const FrameObservation& fr = set.frames[f];
    const std::string fp = fmt::format("frames[{}]", f);
    if (fr.camera_placement >= static_cast<int>(scene.cameras.size()))
      throw InputError(file, fp + ".camera_placement",
                       fmt::format("a placement of scene '{}' (0..{})", scene.name, scene.cameras.size() - 1),
                       std::to_string(fr.camera_placement));
    const Camera& cam = scene.cameras[static_cast<size_t>(fr.camera_placement)];
    if (fr.camera != cam.name)
      throw InputError(file, fp + ".camera",
                       fmt::format("'{}' (placement {} of scene '{}')", cam.name, fr.camera_placement, scene.name),
                       "'" + fr.camera + "'");
    CheckEncoderReadings(fr.encoder_readings_m, scene.platform, file, fp + ".encoder_readings");
  }
}


std::vector<PlacementMeasurements> LoadMeasurements(const std::string& file, const Scene& scene, AxisPoint axis_point,
                                                    const std::string& name_in_messages) {
  const ObservationSet set = LoadObservations(file);
  const std::string& name = name_in_messages.empty() ? file : name_in_messages;
  CheckObservationsAgainstScene(set, scene, name);
  return GroupByPose(set, axis_point, name);
}

}  // namespace sgcal
