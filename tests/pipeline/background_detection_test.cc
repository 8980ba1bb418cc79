// Detection overlapped with rendering (pipeline/background_detection.h): the
// frames detected while the dataset is still being written (from the pixels
// in memory, or read back), in whatever order the workers take them, give the
// bytes that `sgcal detect` writes for the finished dataset, and the same
// truth summary; a frame's error is reported
// with its file; a plot started early is made when told, and not otherwise.
#include "pipeline/background_detection.h"

#include <unistd.h>

#include <filesystem>
#include <fstream>
#include <memory>
#include <sstream>

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include "io/observations.h"
#include "pipeline/detection_truth.h"
#include "pipeline/plot.h"
#include "render/dataset.h"
#include "scenes/default_scene.h"
#include "scenes/errors.h"
#include "scenes/identification.h"
#include "scenes/perturbation.h"

namespace sgcal {
namespace {

namespace fs = std::filesystem;

std::string Bytes(const fs::path& p) {
  std::ifstream in(p, std::ios::binary);
  std::stringstream s;
  s << in.rdbuf();
  return s.str();
}

class BackgroundDetectionTest : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    dir_ = fs::temp_directory_path() / ("sgcal_background_detection_test_" + std::to_string(::getpid()));
    fs::remove_all(dir_);
    fs::create_directories(dir_);
    Scene scene = DefaultScene();
    scene.pose_plan.count = 2;
    // The detector predicts with an a priori model 1 mm off, as `sgcal run` does.
    PerturbationOptions p;
    p.size_m = 1e-3;
    a_priori_ = std::make_unique<Scene>(scene);
    a_priori_->platform = PerturbPlatform(scene.platform, 7, p);
    options_.threads = 2;
    // Photoreal, one pass with exact coverage (the renderer's default), 2 shots: 12 frames, each
    // handed over from the sensor workers while the next renders.
    DatasetOptions d;
    d.shots = 2;
    d.threads = 2;
    BackgroundDetection detection(*a_priori_, options_, /*score_against_truth=*/true);
    d.frame_written = [&](size_t i, const std::string& root, const DatasetEntry& e, GrayImage&& pixels) {
      EXPECT_TRUE(fs::exists(fs::path(root) / e.frame)) << e.frame;
      // The pixels handed over are the file's, as ReadGrayImage gives them back.
      const GrayImage file = ReadGrayImage((fs::path(root) / e.image).string());
      EXPECT_EQ(pixels.width, file.width);
      EXPECT_EQ(pixels.bits, file.bits);
      EXPECT_TRUE(pixels.values == file.values) << e.image;
      detection.FrameWritten(i, root, e, std::move(pixels));
    };
    bool committed = false;
    d.before_commit = [&] {
      EXPECT_FALSE(committed);
      committed = true;
      detection.Finish();
    };
    WriteDataset(scene, d, (dir_ / "ds").string());
    EXPECT_TRUE(committed);
    manifest_ = ReadDatasetManifest((dir_ / "ds").string());
    BackgroundDetection::Results results = detection.Take(manifest_.frames.size());
    SaveDatasetObservations(manifest_, std::move(results.observations), options_, (dir_ / "background.json").string());
    truth_ = SumDetectionTruth(results.truth);
  }
  static void TearDownTestSuite() {
    fs::remove_all(dir_);
    a_priori_.reset();
  }
  static fs::path dir_;
  static std::unique_ptr<Scene> a_priori_;
  static DetectDatasetOptions options_;
  static DatasetManifest manifest_;
  static DetectionTruthSummary truth_;
};
fs::path BackgroundDetectionTest::dir_;
std::unique_ptr<Scene> BackgroundDetectionTest::a_priori_;
DetectDatasetOptions BackgroundDetectionTest::options_;
DatasetManifest BackgroundDetectionTest::manifest_;
DetectionTruthSummary BackgroundDetectionTest::truth_;

TEST_F(BackgroundDetectionTest, WhileRenderingGivesTheBytesOfDetectingTheFinishedDataset) {
  ASSERT_EQ(manifest_.frames.size(), 12u);
  const DetectSummary after = DetectDataset(manifest_, *a_priori_, options_, (dir_ / "after.json").string());
  EXPECT_EQ(after.frames, 12);
  EXPECT_GE(after.legs_ok, 40);  // of 48: the legs are found, so the comparison means something
  EXPECT_EQ(Bytes(dir_ / "background.json"), Bytes(dir_ / "after.json"));
  // The truth summary too, field by field (the JSON holds every figure).
  const DetectionTruthSummary direct =
      EvaluateDetectionAgainstTruth(manifest_, LoadObservations((dir_ / "after.json").string()), 2);
  EXPECT_EQ(truth_.ToJson().dump(), direct.ToJson().dump());
  EXPECT_EQ(direct.frames, 12);
  EXPECT_GT(direct.offset_samples, 100);
}

TEST_F(BackgroundDetectionTest, AnyOrderAndOneWorkerGiveTheSameBytes) {
  DetectDatasetOptions one = options_;
  one.threads = 1;
  BackgroundDetection detection(*a_priori_, one, /*score_against_truth=*/false);
  for (size_t i = manifest_.frames.size(); i-- > 0;) detection.FrameWritten(i, manifest_.dir, manifest_.frames[i]);
  detection.Finish();
  BackgroundDetection::Results results = detection.Take(manifest_.frames.size());
  EXPECT_TRUE(results.truth.empty());  // not asked for
  SaveDatasetObservations(manifest_, std::move(results.observations), one, (dir_ / "reversed.json").string());
  EXPECT_EQ(Bytes(dir_ / "background.json"), Bytes(dir_ / "reversed.json"));
}

TEST_F(BackgroundDetectionTest, AFrameErrorNamesItsFileAndComesOutInFrameOrder) {
  const fs::path spoilt = dir_ / "spoilt";
  fs::remove_all(spoilt);
  fs::copy(dir_ / "ds", spoilt, fs::copy_options::recursive);
  DatasetManifest m = manifest_;
  m.dir = spoilt.string();
  std::ofstream(spoilt / m.frames[3].frame) << "{ not json";
  std::ofstream(spoilt / m.frames[7].image) << "not an image";
  BackgroundDetection detection(*a_priori_, options_, /*score_against_truth=*/true);
  for (size_t i = 0; i < m.frames.size(); ++i) detection.FrameWritten(i, m.dir, m.frames[i]);
  detection.Finish();  // does not throw: the dataset is kept, the error comes with the results
  try {
    detection.Take(m.frames.size());
    FAIL() << "expected an InputError";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find(m.frames[3].frame), std::string::npos) << e.what();
  }
}

TEST_F(BackgroundDetectionTest, StoppedBeforeFinishDropsWhatWaits) {
  // A render that fails: the object goes away with frames still waiting. What this test asserts is that
  // this returns (no worker left waiting, no thread unjoined) and that ASan sees no use after free.
  BackgroundDetection detection(*a_priori_, options_, /*score_against_truth=*/true);
  for (size_t i = 0; i < manifest_.frames.size(); ++i) detection.FrameWritten(i, manifest_.dir, manifest_.frames[i]);
}

TEST(PendingPlotTest, MadeWhenToldAndNotOtherwise) {
  if (!fs::exists("/usr/bin/python3") || !fs::exists("/usr/lib/python3/dist-packages/matplotlib"))
    GTEST_SKIP() << "needs /usr/bin/python3 and python3-matplotlib";
  const fs::path dir = fs::temp_directory_path() / ("sgcal_pending_plot_test_" + std::to_string(::getpid()));
  fs::remove_all(dir);
  fs::create_directories(dir);
  const std::string report = (dir / "report.json").string();
  {
    PendingPlot never("plot_figure5.py", {report, (dir / "never.png").string()});
  }  // destroyed untold (before the report exists): the script ends without writing
  EXPECT_FALSE(fs::exists(dir / "never.png"));
  PendingPlot told("plot_figure5.py", {report, (dir / "told.png").string()});
  // The report is written after the script started, as in `sgcal run`.
  nlohmann::json parameters = nlohmann::json::object();
  for (const std::string& n : ParameterNames())
    parameters[n] = {{"ground_truth", 0.1}, {"abs_error_m", 1e-5}, {"initial", 0.102}};
  const nlohmann::json r = {{"format", "sgcal-report"}, {"scene", "test"}, {"seed", 1}, {"parameters", parameters},
                            {"accuracy", {{"position_error_before_m", 8e-3}, {"position_error_after_m", 4e-5},
                                          {"orientation_error_before_rad", 0.018}, {"orientation_error_after_rad", 2e-4}}}};
  std::ofstream(report) << r.dump();
  EXPECT_TRUE(told.Go());
  EXPECT_GT(fs::file_size(dir / "told.png"), 10000u);
  EXPECT_EQ(Bytes(dir / "told.png").substr(1, 3), "PNG");
  EXPECT_FALSE(told.Go());  // once
  fs::remove_all(dir);
}

}  // namespace
}  // namespace sgcal
