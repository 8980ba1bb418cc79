// Leg observations as calibration sees them: per image, the measured axis of
// every leg (u, M in the camera frame, paper eq. 4-5) and the encoder readings.
//
// Read from / written to the `sgcal-observations` JSON of conventions.md.
// `GroupByPose` averages the shots of one pose seen from one placement (the
// paper takes three images per pose "to reduce the measurement noise",
// section 4.3.2): u = normalize(sum u), M = mean M, q = mean q, covariances
// divided by the number of shots.
#pragma once

#include <array>
#include <map>
#include <optional>
#include <string>
#include <vector>

#include <Eigen/Core>

#include "scenes/geometry.h"

namespace sgcal {

// Which axis point of eq. 5 the calibration uses.
enum class AxisPoint { kLs, kSvd };
const char* ToString(AxisPoint p);
AxisPoint ParseAxisPoint(const std::string& s);  // "ls" | "svd"; InputError otherwise

struct LegAxisObservation {
  int leg = 0;                     // 1..6
  std::string status = "ok";       // "ok" or why it was not measured
  Vec3 u_camera = Vec3::Zero();    // eq. 4, unit
  std::optional<Vec3> M_ls;        // eq. 5, axis point with y = 0
  Vec3 M_svd = Vec3::Zero();       // eq. 5, axis point closest to the camera centre
  // Optional first-order covariances (zero when unknown).
  Eigen::Matrix3d u_covariance = Eigen::Matrix3d::Zero();
  Eigen::Matrix3d M_ls_covariance = Eigen::Matrix3d::Zero();
  Eigen::Matrix3d M_svd_covariance = Eigen::Matrix3d::Zero();
  // Kept for writing complete files (simulate --save-observations); empty when unknown.
  std::vector<Vec3> h_camera;      // 2 interpretation-plane normals
  std::vector<Vec3> lines_px;      // 2 lines a u + b v + c = 0

  // The point `which` selects; M_svd when M_ls does not exist.
  const Vec3& M(AxisPoint which) const { return which == AxisPoint::kLs && M_ls ? *M_ls : M_svd; }
  const Eigen::Matrix3d& M_covariance(AxisPoint which) const {
    return which == AxisPoint::kLs && M_ls ? M_ls_covariance : M_svd_covariance;
  }
};

struct FrameObservation {
  std::string id;
  std::string camera;
  int camera_placement = 0;
  int pose_index = 0;
  int shot_index = 0;
  PerLeg<double> encoder_readings_m{};
  std::vector<LegAxisObservation> legs;
};

struct ObservationSet {
  std::string detector;  // what produced them ("devernay", "simulated", ...)
  std::vector<FrameObservation> frames;
};

// Throws InputError naming the file and field ("frames[3].legs[1].u_camera")
// for missing, malformed or non-finite values, unknown legs or duplicates.
ObservationSet LoadObservations(const std::string& path);
// Atomic write; the format of conventions.md.
void SaveObservations(const ObservationSet& set, const std::string& path);

// One leg seen at one pose from one placement, shots averaged.
struct AxisMeasurement {
  Vec3 u = Vec3::Zero();
  Vec3 M = Vec3::Zero();
  Eigen::Matrix3d u_covariance = Eigen::Matrix3d::Zero();
  Eigen::Matrix3d M_covariance = Eigen::Matrix3d::Zero();
  // Interpretation-plane normals of the two outlines (h1.M = +R, h2.M = -R),
  // mean over the shots, when the observations carry them.
  std::array<Vec3, 2> h{Vec3::Zero(), Vec3::Zero()};
  bool has_h = false;
  int shots = 0;
};

struct PoseMeasurement {
  int pose_index = 0;
  PerLeg<double> encoder_m{};                       // mean over the shots
  PerLeg<std::optional<AxisMeasurement>> legs{};    // index 0..5 for legs 1..6
};

struct PlacementMeasurements {
  int placement = 0;
  std::string camera;
  std::vector<PoseMeasurement> poses;  // sorted by pose_index
};

// Only legs with status "ok" are used. Frames of one placement must share a
// camera name (InputError otherwise, naming the frame).
std::vector<PlacementMeasurements> GroupByPose(const ObservationSet& set, AxisPoint which,
                                               const std::string& source_name);

}  // namespace sgcal
