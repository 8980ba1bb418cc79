#include "calib/paper_calibration.h"

#include <cmath>

#include <ceres/gradient_checker.h>
#include <gtest/gtest.h>

#include "calib/simulation.h"
#include "scenes/default_scene.h"
#include "scenes/perturbation.h"

namespace sgcal {
namespace {

SimulationOptions NoiseFree() {
  SimulationOptions o;
  o.noise = AxisNoise{0, 0, 0, 0, 0, 0, 0};
  o.encoder_noise_m = 0.0;
  o.shots = 1;
  o.trials = 1;
  return o;
}

// A scene whose true platform is off the nominal (non-planar plates, like a real one).
Scene PerturbedTruthScene(std::uint64_t seed) {
  Scene scene = DefaultScene();
  scene.platform = PerturbPlatform(scene.platform, seed);
  return scene;
}

TEST(PaperCalibrationTest, NoiseFreeObservationsGiveTheTrueParameters) {
  for (std::uint64_t seed : {1u, 2u, 3u}) {
    const Scene scene = PerturbedTruthScene(seed);
    for (AxisPoint point : {AxisPoint::kLs, AxisPoint::kSvd}) {
      SimulationOptions o = NoiseFree();
      o.calibration.axis_point = point;
      const TrialResult r = RunTrial(scene, 100 + seed, 0, o);
      ASSERT_TRUE(r.ok) << r.error;
      double worst = 0.0;
      for (int i = 0; i < kNumParameters; ++i) worst = std::max(worst, std::abs(r.identified[i] - r.ground_truth[i]));
      EXPECT_LT(worst, 1e-9) << "seed " << seed << " point " << ToString(point) << "\n"
                             << r.calibration.FullReport();
      EXPECT_LT(r.position_error_after_m, 1e-9);
      for (const PlacementReport& p : r.calibration.placements)
        for (const JointCentreFit& f : p.joints) EXPECT_LT(f.rms_m, 1e-12);
    }
  }
}

}  // namespace
}  // namespace sgcal
