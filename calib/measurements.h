// Observations as calibration uses them: grouped per placement and pose.
//
// `GroupByPose` averages the shots of one pose seen from one placement (the
// paper takes three images per pose "to reduce the measurement noise",
// section 4.3.2): u = normalize(sum u), M = mean M, q = mean q, covariances
// divided by the number of shots.
#pragma once

#include <array>
#include <optional>
#include <string>
#include <vector>

#include <Eigen/Core>

#include "io/observations.h"
#include "scenes/scene.h"

namespace sgcal {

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
  // Cov([h_1; h_2]): the observations' own (`h_covariance`, from the lines) when every shot has it, else
  // propagated from u_covariance and M_covariance (calib/outline_plane_covariance.h).
  Eigen::Matrix<double, 6, 6> h_covariance = Eigen::Matrix<double, 6, 6>::Zero();
  bool has_h_covariance = false;
  bool from_detector = false;  // some shot carries what a detector measured (LegAxisObservation::measured)
  bool h_covariance_from_lines = false;  // h_covariance is the observations' own (propagated from the lines)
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


// Observations against a scene: placements must exist and carry that
// placement's camera name. InputError naming the frame otherwise.
void CheckObservationsAgainstScene(const ObservationSet& set, const Scene& scene, const std::string& file);

// Loads an observations file, checks it against the scene and groups it per
// pose (shots averaged). Messages name the file `name_in_messages` (default
// observations_file), e.g. its final path when it is read from a staging folder.
std::vector<PlacementMeasurements> LoadMeasurements(const std::string& observations_file, const Scene& a_priori_scene,
                                                    AxisPoint axis_point, const std::string& name_in_messages = "");

}  // namespace sgcal
