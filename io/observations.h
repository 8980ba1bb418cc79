// Leg observations (conventions.md, "Observations"): per image, each leg's
// two measured outline lines (pixels and interpretation-plane normals h,
// eq. 1-3), its axis in the camera frame (u, M_LS, M_SVD; eq. 4-5) with
// first-order covariances, what the detector measured per line (edge points,
// RMS, the line's uncertainty), and the encoder readings.
//
// This is the one reader and writer of `sgcal-observations` files: `sgcal
// detect` writes them, `sgcal simulate --save-observations` too, and
// calibration reads them.
#pragma once

#include <array>
#include <optional>
#include <string>
#include <vector>

#include <Eigen/Core>
#include <nlohmann/json.hpp>

#include "scenes/geometry.h"

namespace sgcal {

// Which axis point of eq. 5 the calibration uses.
enum class AxisPoint { kLs, kSvd };
const char* ToString(AxisPoint p);
AxisPoint ParseAxisPoint(const std::string& s);  // "ls" | "svd"; InputError otherwise

// Why a leg has no measurement, or kOk.
enum class LegStatus {
  kOk,                 // measured
  kOutOfView,          // its outline does not project into the image (behind the camera, outside the frame)
  kOccluded,           // hidden by another part (from the truth; detection reports kNotFound)
  kNotFound,           // too few edge points, or no line fits
  kInconsistentWidth,  // the two fitted outlines are not as far apart as the prediction says
};
const char* ToString(LegStatus s);
// "ok", "out_of_view", "occluded", "not_found", "inconsistent_width";
// nothing for another word.
std::optional<LegStatus> ParseLegStatus(const std::string& s);

// What the detector measured on one outline line.
struct LineMeasurement {
  int edge_points = 0;           // points the line was fitted to
  double rms_px = 0.0;           // their RMS distance to the line
  double sigma_angle_rad = 0.0;  // standard deviations of the line's angle and offset
  double sigma_offset_px = 0.0;
};

struct LegAxisObservation {
  int leg = 0;                     // 1..6 (model-free cylinders: 1..N)
  LegStatus status = LegStatus::kOk;
  // Not measured: why, in a word (vision/leg_detector.h's LegMissReason: "occlusion", "clutter",
  // "contrast", "edges", "fit", "width", "axis"; empty when unknown), and for "contrast"/"edges" the
  // outline contrast and the image noise it was compared with (grey levels; 0 when unknown).
  std::string reason;
  double contrast_grey = 0.0, image_noise_grey = 0.0;
  Vec3 u_camera = Vec3::Zero();    // eq. 4, unit
  std::optional<Vec3> M_ls;        // eq. 5, axis point with y = 0
  Vec3 M_svd = Vec3::Zero();       // eq. 5, axis point closest to the camera centre
  // First-order covariances (zero when unknown).
  Eigen::Matrix3d u_covariance = Eigen::Matrix3d::Zero();
  Eigen::Matrix3d M_ls_covariance = Eigen::Matrix3d::Zero();
  Eigen::Matrix3d M_svd_covariance = Eigen::Matrix3d::Zero();
  std::vector<Vec3> h_camera;      // 2 interpretation-plane normals (empty when unknown)
  // Cov([h_1; h_2]) (6 x 6) propagated from the lines' angle and offset uncertainties, with the
  // correlation between the two planes' effect on u and M that the axis covariances above lose.
  std::optional<Eigen::Matrix<double, 6, 6>> h_covariance;
  std::vector<Vec3> lines_px;      // 2 lines a u + b v + c = 0 (empty when unknown)
  // Per outline line, what the detector measured; nothing for simulated observations.
  std::optional<std::array<LineMeasurement, 2>> measured;

  bool ok() const { return status == LegStatus::kOk; }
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
  std::string image;                          // relative to the dataset ("" when none)
  std::vector<LegAxisObservation> legs;
  std::vector<LegAxisObservation> cylinders;  // model-free detection: numbered cylinders, not legs
};

struct ObservationSet {
  std::string detector;  // what produced them ("model", "devernay", "simulated ...")
  std::string dataset;   // the dataset folder, relative to the observations file ("" when none)
  bool model_free = false;
  std::vector<FrameObservation> frames;
};

// Throws InputError naming the file and field ("frames[3].legs[1].u_camera")
// for missing, malformed or non-finite values, unknown legs or duplicates.
ObservationSet LoadObservations(const std::string& path);
nlohmann::json ObservationsJson(const ObservationSet& set);
// Atomic write of ObservationsJson.
void SaveObservations(const ObservationSet& set, const std::string& path);

}  // namespace sgcal
