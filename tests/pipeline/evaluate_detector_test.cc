#include "pipeline/detector_evaluation.h"

#include <filesystem>
#include <fstream>
#include <sstream>

#include <unistd.h>

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include "scenes/errors.h"

namespace sgcal {
namespace {

namespace fs = std::filesystem;

TEST(EvaluateDetectorTest, ErrorsScaleWithNoiseAndRespectTheBound) {
  const fs::path dir = fs::temp_directory_path() / ("sgcal_evaluate_" + std::to_string(::getpid()));
  EvaluateDetectorOptions o;
  o.noise_dn = {1.0, 4.0};
  o.detectors = {DetectorKind::kDevernayTls, DetectorKind::kModelStep};
  o.shots = 4;
  o.samples_per_pixel = 4;
  fs::create_directories(dir);  // the command stages it; the library writes into an existing folder
  const EvaluateDetectorSummary s = EvaluateDetectors("", o, dir.string());
  EXPECT_TRUE(fs::exists(dir / "detector_evaluation.csv"));
  EXPECT_TRUE(fs::exists(dir / "detector_evaluation.json"));
  std::ifstream in(dir / "detector_evaluation.json");
  std::stringstream ss;
  ss << in.rdbuf();
  const auto j = nlohmann::json::parse(ss.str());
  EXPECT_EQ(j["format"], "sgcal-detector-evaluation");
  EXPECT_GE(s.lines, 30);  // 6 poses x 4 legs x 2 lines, less any not in view
  std::map<std::pair<std::string, double>, const DetectorErrorRow*> offset;
  for (const auto& r : s.rows)
    if (r.metric == "offset_px") offset[{r.detector, r.noise_dn}] = &r;
  for (const std::string det : {"devernay", "model"}) {
    const auto* lo = offset.at({det, 1.0});
    const auto* hi = offset.at({det, 4.0});
    // The bound scales with the noise; no estimator gets far below it.
    EXPECT_NEAR(hi->crlb / lo->crlb, 4.0, 1e-9);
    EXPECT_GT(lo->std, 0.8 * lo->crlb) << det;
    EXPECT_GT(hi->std, 0.8 * hi->crlb) << det;
    // Four times the noise: between twice and six times the spread (linear at the bound,
    // plus the fixed part from the edge-point and RANSAC discretisation).
    EXPECT_GT(hi->std / lo->std, 2.0) << det;
    EXPECT_LT(hi->std / lo->std, 6.0) << det;
  }
  fs::remove_all(dir);
  EvaluateDetectorOptions bad = o;
  bad.noise_dn.clear();
  EXPECT_THROW(EvaluateDetectors("", bad, dir.string()), InputError);
}

}  // namespace
}  // namespace sgcal
