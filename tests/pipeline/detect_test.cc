// sgcal detect on rendered datasets: the observations contract, accuracy on
// flat renders with predictions from the a priori model, and bad input.
#include "vision/detect_dataset.h"

#include <filesystem>
#include <fstream>
#include <sstream>

#include <unistd.h>

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include "render/dataset.h"
#include "io/image_io.h"
#include "io/json_file.h"
#include "scenes/errors.h"
#include "scenes/scene_yaml.h"
#include "tests/test_util.h"

namespace sgcal {
namespace {

namespace fs = std::filesystem;
using nlohmann::json;

json Read(const fs::path& p) { return ReadJsonFile(p.string()); }

// DetectDataset as `sgcal detect` calls it: the manifest, then the scene
// (the dataset's own unless given).
DetectSummary Detect(const fs::path& ds, const std::string& scene_file, const DetectorOptions& o, const std::string& out,
                     const std::string& overlay) {
  const DatasetManifest m = ReadDatasetManifest(ds.string());
  DetectDatasetOptions d;
  d.detector = o;
  d.overlay_dir = overlay;
  return DetectDataset(m, LoadSceneFile(scene_file.empty() ? m.Path(m.scene) : scene_file), d, out);
}

class DetectTest : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    dir_ = fs::temp_directory_path() / ("sgcal_detect_test_" + std::to_string(::getpid()));
    fs::remove_all(dir_);
    fs::create_directories(dir_);
    Scene scene = DefaultScene();
    scene.pose_plan.count = 2;
    DatasetOptions o;
    o.render.shading = Shading::kFlat;
    o.render.samples_per_pixel = 16;
    WriteDataset(scene, o, (dir_ / "flat").string());
  }
  static void TearDownTestSuite() { fs::remove_all(dir_); }
  // A copy of the flat dataset to spoil.
  fs::path Copy(const std::string& name) {
    const fs::path to = dir_ / name;
    fs::remove_all(to);
    fs::copy(dir_ / "flat", to, fs::copy_options::recursive);
    return to;
  }
  static fs::path dir_;
};
fs::path DetectTest::dir_;

TEST_F(DetectTest, ObservationsFollowTheConventionsAndMatchTheTruth) {
  DetectorOptions o;
  const DetectSummary s = Detect(dir_ / "flat", "", o, (dir_ / "obs.json").string(),
                                        (dir_ / "overlay").string());
  EXPECT_EQ(s.frames, 6);
  EXPECT_EQ(s.legs, 24);
  EXPECT_EQ(s.legs_ok, 24);
  const json obs = Read(dir_ / "obs.json");
  EXPECT_EQ(obs["format"], "sgcal-observations");
  EXPECT_EQ(obs["version"], 1);
  double worst = 0.0;
  for (const json& f : obs["frames"]) {
    for (const char* key : {"id", "camera", "camera_placement", "pose_index", "shot_index", "encoder_readings", "legs"})
      EXPECT_TRUE(f.contains(key)) << key;
    EXPECT_TRUE(fs::exists(dir_ / "overlay" / (f["id"].get<std::string>() + ".png")));
    const json truth = Read(dir_ / "flat" / "truth" / (f["id"].get<std::string>() + ".json"));
    for (const json& l : f["legs"]) {
      for (const char* key : {"index", "status", "lines_px", "h_camera", "u_camera", "M_ls", "M_svd", "edge_points", "rms_px"})
        EXPECT_TRUE(l.contains(key)) << key;
      const json& t = truth["legs"][l["index"].get<int>() - 1];
      for (int i = 0; i < 2; ++i) {
        // h = normalize(K^T l) keeps conventions' order and sign: h1.M = +R on the true axis.
        const Vec3 h(l["h_camera"][i][0], l["h_camera"][i][1], l["h_camera"][i][2]);
        const Vec3 A(t["A_camera"][0], t["A_camera"][1], t["A_camera"][2]);
        EXPECT_NEAR(h.dot(A), i == 0 ? 0.01 : -0.01, 1e-4);
        const auto& seg = t["segments_px"][i];
        const double mu = 0.5 * (seg[0][0].get<double>() + seg[1][0].get<double>());
        const double mv = 0.5 * (seg[0][1].get<double>() + seg[1][1].get<double>());
        const auto& line = l["lines_px"][i];
        worst = std::max(worst, std::abs(line[0].get<double>() * mu + line[1].get<double>() * mv + line[2].get<double>()));
      }
    }
  }
  // Flat renders at 16 samples/px (edge sampling RMS 0.047 px per row, averaged over ~150 rows)
  // with predictions from the model and encoder readings, not from the truth.
  EXPECT_LT(worst, 0.02);
}

TEST_F(DetectTest, BadInputNamesTheFileAndField) {
  DetectorOptions o;
  const std::string out = (dir_ / "bad.json").string();
  auto expect_error = [&](const fs::path& ds, const std::string& text) {
    try {
      Detect(ds, "", o, out, "");
      ADD_FAILURE() << "accepted: " << text;
    } catch (const InputError& e) {
      EXPECT_NE(std::string(e.what()).find(text), std::string::npos) << e.what();
    }
    EXPECT_FALSE(fs::exists(out)) << "an observations file was written for a failed run";
  };
  {  // a truncated image
    const fs::path ds = Copy("truncated");
    fs::resize_file(ds / "images/cam1/p000_s0.png", 100);
    expect_error(ds, "p000_s0.png: truncated or corrupt image");
  }
  {  // an image of the wrong size
    const fs::path ds = Copy("wrong_size");
    fs::copy_file(dir_ / "flat/images/cam1/p000_s0.png", ds / "x.png");
    json t = Read(ds / "truth/cam1_p000_s0.json");
    t["camera"]["width"] = 640;
    std::ofstream(ds / "truth/cam1_p000_s0.json") << t.dump();
    expect_error(ds, "field 'size': expected 640x768");
  }
  {  // no encoder readings
    const fs::path ds = Copy("no_readings");
    json t = Read(ds / "truth/cam2_p001_s0.json");
    t.erase("encoder_readings");
    std::ofstream(ds / "truth/cam2_p001_s0.json") << t.dump();
    expect_error(ds, "cam2_p001_s0.json: field 'encoder_readings': expected the field, got nothing");
  }
  {  // no truth file for a frame
    const fs::path ds = Copy("no_truth");
    fs::remove(ds / "truth/cam3_p000_s0.json");
    expect_error(ds, "cam3_p000_s0.json: cannot open");
  }
  {  // not a dataset
    expect_error(dir_ / "nowhere", "manifest.json: cannot open");
  }
}

TEST_F(DetectTest, ALegThatIsNotThereIsAStatusNotAFailure) {
  // Move camera 1 of the a priori scene: its predictions miss the legs.
  Scene scene = LoadSceneFile((dir_ / "flat/scene.yaml").string());
  scene.cameras[0].T_base_camera.translation() += Vec3(0.0, 0.03, 0.0);  // about 50 px, beyond the 6 px band
  const fs::path scene_file = dir_ / "moved.yaml";
  std::ofstream(scene_file) << SceneToYaml(scene);
  DetectorOptions o;
  const DetectSummary s = Detect(dir_ / "flat", scene_file.string(), o, (dir_ / "moved.json").string(), "");
  EXPECT_LT(s.legs_ok, s.legs);
  const json obs = Read(dir_ / "moved.json");
  int not_found = 0;
  for (const json& f : obs["frames"])
    for (const json& l : f["legs"]) not_found += l["status"] == "not_found";
  EXPECT_GT(not_found, 0);
}

}  // namespace
}  // namespace sgcal
