// The observations file: one writer and one reader; what the detector
// measured survives a save and load bit for bit, and bad files are refused
// naming the file and field.
#include "io/observations.h"

#include <filesystem>
#include <fstream>

#include <gtest/gtest.h>

#include "io/json_file.h"
#include "scenes/errors.h"

namespace sgcal {
namespace {

namespace fs = std::filesystem;

ObservationSet Sample() {
  ObservationSet set;
  set.detector = "model";
  set.dataset = "dataset";
  FrameObservation f;
  f.id = "cam1_p000_s0";
  f.camera = "cam1";
  f.camera_placement = 0;
  f.pose_index = 3;
  f.shot_index = 1;
  f.encoder_readings_m = {0.01, 0.02, 0.03, 0.04, 0.05, 0.0612345678901234};
  f.image = "images/cam1/p003_s1.png";
  LegAxisObservation ok;
  ok.leg = 2;
  ok.u_camera = Vec3(1, 2, 3).normalized();
  ok.M_svd = Vec3(0.1, -0.2, 0.9);
  ok.M_ls = Vec3(0.12, 0.0, 0.95);
  ok.h_camera = {Vec3(0.6, 0.8, 0), Vec3(0, 0.6, 0.8)};
  ok.lines_px = {Vec3(0.6, 0.8, -400.25), Vec3(-0.8, 0.6, 10.5)};
  ok.measured = std::array<LineMeasurement, 2>{LineMeasurement{412, 0.0123, 1.5e-5, 0.0041},
                                               LineMeasurement{398, 0.0131, 1.7e-5, 0.0044}};
  ok.u_covariance = Eigen::Matrix3d::Identity() * 1e-8;
  ok.M_svd_covariance = Eigen::Matrix3d::Identity() * 2e-8;
  ok.M_ls_covariance = Eigen::Matrix3d::Identity() * 3e-8;
  LegAxisObservation missing;
  missing.leg = 5;
  missing.status = LegStatus::kInconsistentWidth;
  missing.reason = "width";
  missing.contrast_grey = 3.5;
  missing.image_noise_grey = 1.25;
  f.legs = {ok, missing};
  set.frames.push_back(f);
  return set;
}

TEST(ObservationsFileTest, SaveThenLoadKeepsWhatTheDetectorMeasured) {
  const std::string path = ::testing::TempDir() + "/sgcal_io_obs.json";
  const ObservationSet a = Sample();
  SaveObservations(a, path);
  const ObservationSet b = LoadObservations(path);
  EXPECT_EQ(b.detector, "model");
  EXPECT_EQ(b.dataset, "dataset");
  ASSERT_EQ(b.frames.size(), 1u);
  const FrameObservation& f = b.frames[0];
  EXPECT_EQ(f.image, a.frames[0].image);
  EXPECT_EQ(f.encoder_readings_m, a.frames[0].encoder_readings_m);
  ASSERT_EQ(f.legs.size(), 2u);
  const LegAxisObservation& l = f.legs[0];
  EXPECT_TRUE(l.ok());
  EXPECT_EQ(l.u_camera, a.frames[0].legs[0].u_camera);
  EXPECT_EQ(*l.M_ls, *a.frames[0].legs[0].M_ls);
  EXPECT_EQ(l.lines_px[0], a.frames[0].legs[0].lines_px[0]);
  ASSERT_TRUE(l.measured.has_value());
  EXPECT_EQ((*l.measured)[0].edge_points, 412);
  EXPECT_EQ((*l.measured)[1].rms_px, 0.0131);
  EXPECT_EQ((*l.measured)[1].sigma_offset_px, 0.0044);
  EXPECT_EQ(l.M_ls_covariance, a.frames[0].legs[0].M_ls_covariance);
  EXPECT_EQ(f.legs[1].status, LegStatus::kInconsistentWidth);
  EXPECT_EQ(f.legs[1].reason, "width");
  EXPECT_EQ(f.legs[1].contrast_grey, 3.5);
  EXPECT_EQ(f.legs[1].image_noise_grey, 1.25);
  // The same bytes when written again: one format, one writer.
  EXPECT_EQ(ObservationsJson(b).dump(2), ObservationsJson(a).dump(2));
}

TEST(ObservationsFileTest, SimulatedLegsSayTheyHaveNoImageMeasurements) {
  ObservationSet a = Sample();
  a.frames[0].legs[0].measured.reset();
  const nlohmann::json j = ObservationsJson(a);
  EXPECT_TRUE(j["frames"][0]["legs"][0]["edge_points"].is_null());
  EXPECT_TRUE(j["frames"][0]["legs"][0]["rms_px"].is_null());
  const std::string path = ::testing::TempDir() + "/sgcal_io_obs_sim.json";
  SaveObservations(a, path);
  EXPECT_FALSE(LoadObservations(path).frames[0].legs[0].measured.has_value());
}

TEST(ObservationsFileTest, ModelFreeCylindersAreKeptApartFromLegs) {
  ObservationSet a = Sample();
  a.model_free = true;
  a.frames[0].cylinders = a.frames[0].legs;
  a.frames[0].cylinders[0].leg = 17;  // cylinders are numbered, not legs 1..6
  a.frames[0].legs.clear();
  const std::string path = ::testing::TempDir() + "/sgcal_io_obs_mf.json";
  SaveObservations(a, path);
  const ObservationSet b = LoadObservations(path);
  EXPECT_TRUE(b.model_free);
  EXPECT_TRUE(b.frames[0].legs.empty());
  ASSERT_EQ(b.frames[0].cylinders.size(), 2u);
  EXPECT_EQ(b.frames[0].cylinders[0].leg, 17);
}

void ExpectRefused(const nlohmann::json& j, const std::string& words) {
  const std::string path = ::testing::TempDir() + "/sgcal_io_obs_bad.json";
  std::ofstream(path) << j.dump();
  try {
    LoadObservations(path);
    ADD_FAILURE() << "accepted; expected: " << words;
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find(path), std::string::npos) << e.what();
    EXPECT_NE(std::string(e.what()).find(words), std::string::npos) << e.what();
  }
}

TEST(ObservationsFileTest, BadFilesAreRefusedNamingTheField) {
  nlohmann::json good = ObservationsJson(Sample());
  nlohmann::json j = good;
  j["frames"][0]["legs"][1]["status"] = "lost";
  ExpectRefused(j, "field 'frames[0].legs[1].status': expected ok, out_of_view");
  j = good;
  j["frames"][0]["legs"][0]["edge_points"] = {1};
  ExpectRefused(j, "frames[0].legs[0].edge_points");
  j = good;
  j["frames"][0]["legs"][0]["line_uncertainty"][1].erase("sigma_offset_px");
  ExpectRefused(j, "frames[0].legs[0].line_uncertainty[1].sigma_offset_px");
  j = good;
  j["frames"][0]["legs"][0]["index"] = 7;
  ExpectRefused(j, "expected a leg 1..6, got 7");
  j = good;
  j["version"] = 2;
  ExpectRefused(j, "field 'version': expected 1, got 2");
}

}  // namespace
}  // namespace sgcal
