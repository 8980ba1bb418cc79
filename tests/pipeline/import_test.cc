// sgcal import: rendered images stripped of their truth, brought back through
// the real-camera path (a folder of images, a CSV of encoder readings, an
// OpenCV camera file), give the same observations as the rendered dataset.
#include "pipeline/import_dataset.h"

#include <unistd.h>

#include <filesystem>
#include <fstream>
#include <optional>

#include <fmt/format.h>
#include <gtest/gtest.h>
#include <opencv2/core.hpp>

#include "io/dataset_file.h"
#include "io/image_io.h"
#include "io/json_file.h"
#include "io/observations.h"
#include "render/dataset.h"
#include "scenes/default_scene.h"
#include "scenes/errors.h"
#include "scenes/scene_yaml.h"
#include "vision/detect_dataset.h"

namespace sgcal {
namespace {

namespace fs = std::filesystem;

class ImportTest : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    dir_ = fs::temp_directory_path() / ("sgcal_import_test_" + std::to_string(::getpid()));
    fs::remove_all(dir_);
    fs::create_directories(dir_ / "real");
    scene_ = DefaultScene();
    scene_->pose_plan.count = 2;
    scene_->cameras[1].intrinsics.distortion = {-0.08, 0.01, 0.0, 0.0, 0.0};  // a real lens on one camera
    DatasetOptions o;
    o.render.shading = Shading::kFlat;
    o.render.samples_per_pixel = 16;
    o.encoder_noise_m = 3e-6;
    WriteDataset(*scene_, o, (dir_ / "rendered").string());
    // Strip the truth: the images under other names, the readings in a CSV, the camera as OpenCV writes it.
    const DatasetManifest m = ReadDatasetManifest((dir_ / "rendered").string());
    std::ofstream csv(dir_ / "real/encoders.csv");
    csv << "image,camera_placement,pose_index,shot_index,q1_m,q2_m,q3_m,q4_m,q5_m,q6_m\n";
    for (const DatasetEntry& e : m.frames) {
      const FrameInfo f = ReadFrameInfo(m.Path(e.frame));
      const std::string name = fmt::format("IMG_{}_{}.png", f.camera_placement, f.pose_index);
      fs::copy_file(m.Path(e.image), dir_ / "real" / name);
      csv << name << "," << f.camera_placement << "," << f.pose_index << "," << f.shot_index;
      for (double q : f.encoder_readings_m) csv << fmt::format(",{:.17g}", q);
      csv << "\n";
      cameras_[static_cast<size_t>(f.camera_placement)] = f.intrinsics;
    }
  }
  static void TearDownTestSuite() { fs::remove_all(dir_); }

  static std::string WriteCamera(const PinholeIntrinsics& k, const std::string& name) {
    const std::string path = (dir_ / name).string();
    cv::FileStorage out(path, cv::FileStorage::WRITE);
    cv::Mat K = (cv::Mat_<double>(3, 3) << k.fx, 0, k.cx, 0, k.fy, k.cy, 0, 0, 1);
    cv::Mat d = (cv::Mat_<double>(1, 5) << k.distortion[0], k.distortion[1], k.distortion[2], k.distortion[3],
                 k.distortion[4]);
    out << "image_width" << k.width << "image_height" << k.height << "camera_matrix" << K
        << "distortion_coefficients" << d;
    return path;
  }

  static nlohmann::json Observations(const fs::path& dataset, const std::string& out) {
    const DatasetManifest m = ReadDatasetManifest(dataset.string());
    DetectDatasetOptions o;
    o.detector.kind = DetectorKind::kModelStep;
    DetectDataset(m, *scene_, o, out);
    return ReadJsonFile(out, "sgcal-observations");
  }

  static fs::path dir_;
  static std::optional<Scene> scene_;
  static std::array<PinholeIntrinsics, 3> cameras_;
};
fs::path ImportTest::dir_;
std::optional<Scene> ImportTest::scene_;
std::array<PinholeIntrinsics, 3> ImportTest::cameras_;

TEST_F(ImportTest, ImportedImagesGiveTheSameObservationsAsTheRenderedDataset) {
  const nlohmann::json rendered = Observations(dir_ / "rendered", (dir_ / "rendered.json").string());
  // One physical camera per import: import each placement's images with its camera file, then detect each.
  int legs_compared = 0;
  for (int placement = 0; placement < 3; ++placement) {
    const fs::path csv_one = dir_ / fmt::format("encoders_{}.csv", placement);
    {
      std::ifstream in(dir_ / "real/encoders.csv");
      std::ofstream out(csv_one);
      std::string line;
      std::getline(in, line);
      out << line << "\n";
      while (std::getline(in, line))
        if (line.rfind(fmt::format("IMG_{}_", placement), 0) == 0) out << line << "\n";
    }
    ImportOptions o;
    o.images_dir = (dir_ / "real").string();
    o.encoders_csv = csv_one.string();
    o.camera_file = WriteCamera(cameras_[static_cast<size_t>(placement)], fmt::format("camera_{}.yaml", placement));
    for (const Camera& c : scene_->cameras) o.placements.push_back(c.name);
    const fs::path out = dir_ / fmt::format("imported_{}", placement);
    fs::create_directories(out);
    const ImportSummary s = ImportDataset(o, &*scene_, out.string());
    EXPECT_EQ(s.frames, 2);
    EXPECT_EQ(s.intrinsics.distortion, cameras_[static_cast<size_t>(placement)].distortion);
    const nlohmann::json imported = Observations(out, (dir_ / fmt::format("imported_{}.json", placement)).string());
    for (const nlohmann::json& f : imported["frames"]) {
      const nlohmann::json* twin = nullptr;
      for (const nlohmann::json& g : rendered["frames"])
        if (g["id"] == f["id"]) twin = &g;
      ASSERT_NE(twin, nullptr) << f["id"];
      EXPECT_EQ(f["encoder_readings"], (*twin)["encoder_readings"]);
      EXPECT_EQ(f["camera_placement"], (*twin)["camera_placement"]);
      // Bit-identical lines, axes and covariances: the same pixels, K and readings went in.
      EXPECT_EQ(f["legs"], (*twin)["legs"]) << f["id"];
      legs_compared += static_cast<int>(f["legs"].size());
    }
  }
  EXPECT_EQ(legs_compared, 3 * 2 * 4);
}

TEST_F(ImportTest, ColourImagesAreReadAsTheirLuma) {
  const DatasetManifest m = ReadDatasetManifest((dir_ / "rendered").string());
  const GrayImage grey = ReadGrayImage(m.Path(m.frames[0].image));
  // The same grey in R, G and B (8 bit) reads back as that grey; a colour pixel as its BT.601 luma.
  std::vector<std::uint8_t> rgb(grey.values.size() * 3);
  std::vector<std::uint16_t> expected(grey.values.size());
  for (size_t i = 0; i < grey.values.size(); ++i) {
    const auto g = static_cast<std::uint8_t>(grey.values[i] >> 8);
    rgb[3 * i] = rgb[3 * i + 1] = rgb[3 * i + 2] = g;
    expected[i] = g;
  }
  rgb[0] = 200, rgb[1] = 100, rgb[2] = 50;
  expected[0] = 124;  // 0.299 * 200 + 0.587 * 100 + 0.114 * 50 = 124.2
  const std::string path = (dir_ / "colour.png").string();
  WriteRgbImage(path, grey.width, grey.height, rgb.data());
  const GrayImage back = ReadGrayImage(path);
  EXPECT_EQ(back.bits, 8);
  EXPECT_EQ(back.values, expected);
}

TEST_F(ImportTest, BadInputNamesTheFileAndField) {
  ImportOptions o;
  o.images_dir = (dir_ / "real").string();
  o.camera_file = WriteCamera(cameras_[0], "camera_bad.yaml");
  o.placements = {"cam1", "cam2", "cam3"};
  auto expect_error = [&](const std::string& csv_text, const std::string& words) {
    const fs::path csv = dir_ / "bad.csv";
    std::ofstream(csv) << csv_text;
    o.encoders_csv = csv.string();
    const fs::path out = dir_ / "bad_out";
    fs::remove_all(out);
    fs::create_directories(out);
    try {
      ImportDataset(o, nullptr, out.string());
      ADD_FAILURE() << "accepted: " << words;
    } catch (const InputError& e) {
      EXPECT_NE(std::string(e.what()).find(words), std::string::npos) << e.what();
    }
  };
  const std::string head = "image,camera_placement,pose_index,shot_index,q1_m,q2_m,q3_m,q4_m,q5_m,q6_m\n";
  expect_error("image,pose_index\nIMG_0_0.png,0\n", "no column 'camera_placement'");
  expect_error(head + "IMG_0_0.png,0,0,0,0.1,0.1,0.1,x,0.1,0.1\n", "line 2, column 'q4_m'");
  expect_error(head + "IMG_0_0.png,0,0,-1,0.1,0.1,0.1,0.1,0.1,0.1\n", "line 2, column 'shot_index'");
  expect_error(head + "IMG_0_0.png,5,0,0,0.1,0.1,0.1,0.1,0.1,0.1\n", "expected a placement 0..2");
  expect_error(head + "missing.png,0,0,0,0.1,0.1,0.1,0.1,0.1,0.1\n", "'missing.png'");
  expect_error(head + "IMG_0_0.png,0,0,0,0.1,0.1,0.1,0.1,0.1,0.1\nIMG_0_1.png,0,0,0,0.1,0.1,0.1,0.1,0.1,0.1\n",
               "a second row (0, 0, 0)");
  std::ofstream(dir_ / "not_a_camera.yaml") << "%YAML:1.0\n---\nfoo: 1\n";
  o.camera_file = (dir_ / "not_a_camera.yaml").string();
  expect_error(head + "IMG_0_0.png,0,0,0,0.1,0.1,0.1,0.1,0.1,0.1\n", "field 'camera_matrix': expected a 3x3 matrix");
}

}  // namespace
}  // namespace sgcal
