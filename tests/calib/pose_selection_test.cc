// Pose selection: the per-pose information adds up to the Cramer-Rao bound
// computed on the whole design, and the chosen poses beat the paper's plan of
// the same size on the bound they optimise.
#include "calib/pose_selection.h"

#include <cmath>

#include <gtest/gtest.h>

#include "calib/bundle_adjustment.h"
#include "scenes/default_scene.h"
#include "scenes/errors.h"
#include "scenes/perturbation.h"
#include "scenes/pose_plan.h"

namespace sgcal {
namespace {

// Information is additive over poses once each pose's effector pose is
// eliminated: the bound from the summed PoseInformation equals the bound of
// the ml problem solved on the whole design (CramerRaoBound), to 1e-6.
TEST(PoseSelectionTest, PoseInformationAddsUpToTheBound) {
  for (std::uint64_t seed : {3u, 4u}) {
    Scene scene = DefaultScene();
    scene.platform = PerturbPlatform(scene.platform, seed);  // non-planar joints
    SimulationOptions o;
    const std::vector<Iso3> poses = ResolvePosePlan(scene.platform, scene.pose_plan, seed);
    const auto grouped = GroupByPose(ExactObservations(scene, poses, o), AxisPoint::kLs, "test");
    const double sigma_q = o.encoder_noise_m / std::sqrt(3.0);
    const BundleAdjustmentSummary whole = CramerRaoBound(grouped, scene.platform, sigma_q);
    const auto info = PoseInformation(grouped, scene.platform, sigma_q);
    ASSERT_EQ(info.size(), poses.size());
    Eigen::MatrixXd sum = Eigen::MatrixXd::Zero(info.begin()->second.rows(), info.begin()->second.cols());
    for (const auto& [k, I] : info) sum += I;
    const auto std_m = BoundFromInformation(sum);
    ASSERT_TRUE(std_m.has_value());
    for (int i = 0; i < kNumParameters; ++i) {
      const size_t k = static_cast<size_t>(i);
      EXPECT_GT(whole.std_m[k], 0.0);
      EXPECT_NEAR((*std_m)[k] / whole.std_m[k], 1.0, 1e-6) << ParameterNames()[k];
    }
  }
}

// A pose with an observation that cannot be weighted (no covariance, as for a leg seen end-on, whose
// covariance is singular) gives no information entry, and the others are unchanged; before, the whole
// plan failed on it (plan-poses on cameras 1 m up: candidate 1659 of 3000).
TEST(PoseSelectionTest, APoseWithAnUnweightableObservationIsLeftOut) {
  Scene scene = DefaultScene();
  SimulationOptions o;
  const std::vector<Iso3> poses = ResolvePosePlan(scene.platform, scene.pose_plan, 2);
  auto grouped = GroupByPose(ExactObservations(scene, poses, o), AxisPoint::kLs, "test");
  const double sigma_q = o.encoder_noise_m / std::sqrt(3.0);
  const auto all = PoseInformation(grouped, scene.platform, sigma_q);
  ASSERT_EQ(all.size(), poses.size());
  for (PoseMeasurement& p : grouped[1].poses)
    if (p.pose_index == 3) p.legs[1]->has_h_covariance = false;
  const auto some = PoseInformation(grouped, scene.platform, sigma_q);
  EXPECT_EQ(some.size(), poses.size() - 1);
  EXPECT_EQ(some.count(3), 0u);
  for (const auto& [k, I] : some) EXPECT_LT((I - all.at(k)).norm(), 1e-9 * all.at(k).norm()) << "pose " << k;
}

double GeometricMean(const std::array<double, kNumParameters>& v) {
  double s = 0.0;
  for (double x : v) s += std::log(x);
  return std::exp(s / kNumParameters);
}

// The chosen poses have a larger D-index than the paper's plan of the same
// size (they are chosen for it, from candidates that include such poses), and
// a smaller bound; too many poses asked for is refused.
TEST(PoseSelectionTest, BeatsThePaperPlanOnTheBound) {
  for (std::uint64_t seed : {5u, 6u}) {
    Scene scene = DefaultScene();
    scene.platform = PerturbPlatform(scene.platform, seed);
    PoseSelectionOptions o;
    o.count = 12;
    o.candidates = 300;
    const PoseSelectionResult r = SelectPoses(scene, seed, o);
    ASSERT_EQ(r.poses.size(), 12u);
    EXPECT_GT(r.log_det, r.reference_log_det);
    EXPECT_LT(r.GeometricMeanStd(), r.ReferenceGeometricMeanStd());
    EXPECT_NEAR(r.GeometricMeanStd(), GeometricMean(r.std_m), 1e-15);
    for (const Iso3& T : r.poses) EXPECT_EQ(WorkspaceViolation(scene.platform, T, scene.pose_plan.workspace), "");
  }
  PoseSelectionOptions bad;
  bad.count = 50;
  bad.candidates = 20;
  EXPECT_THROW(SelectPoses(DefaultScene(), 1, bad), InputError);
}

// Cameras that look down on the legs from 1 m (the built-in scene's, raised): the paper's axis point
// M_ls (where the axis crosses the camera's y = 0 plane) then lies behind the camera, yet every leg is
// imaged, so every simulated observation carries its two outline planes, tangent to the true cylinder
// (h_i.A = eps_i R at the leg's base joint), and plan-poses plans on them. Before, the planes were
// projected around M_ls and went missing, and plan-poses failed on "no outline normals".
TEST(PoseSelectionTest, CamerasLookingDownOnTheLegsStillGiveEveryLegsOutlines) {
  Scene scene = DefaultScene();
  for (Camera& cam : scene.cameras) {
    const Vec3 eye = cam.T_base_camera.translation();
    const auto T = LookAt(Vec3(eye.x(), eye.y(), 1.0), Vec3(0.0, 0.0, 0.15), Vec3::UnitZ());
    ASSERT_TRUE(T.has_value());
    cam.T_base_camera = *T;
  }
  SimulationOptions o;
  const std::vector<Iso3> poses = ResolvePosePlan(scene.platform, scene.pose_plan, 7);
  const ObservationSet obs = ExactObservations(scene, poses, o);
  const double R = scene.platform.leg().radius_m;
  int behind = 0, legs = 0;
  for (const FrameObservation& f : obs.frames) {
    const Camera& cam = scene.cameras[static_cast<size_t>(f.camera_placement)];
    EXPECT_EQ(f.legs.size(), cam.observed_legs.size()) << f.id;
    for (const LegAxisObservation& leg : f.legs) {
      ++legs;
      if (leg.M_ls && leg.M_ls->z() <= 0.0) ++behind;
      ASSERT_EQ(leg.h_camera.size(), 2u) << f.id << " leg " << leg.leg;
      const Vec3 A_camera = cam.T_camera_base() * scene.platform.A_in_base(leg.leg - 1);
      EXPECT_NEAR(leg.h_camera[0].dot(A_camera), R, 1e-9) << f.id << " leg " << leg.leg;
      EXPECT_NEAR(leg.h_camera[1].dot(A_camera), -R, 1e-9) << f.id << " leg " << leg.leg;
    }
  }
  EXPECT_GT(behind, 0) << legs << " legs";  // the case this is about
  PoseSelectionOptions plan;
  plan.count = 15;
  plan.candidates = 200;
  const PoseSelectionResult r = SelectPoses(scene, 7, plan);
  EXPECT_EQ(r.poses.size(), 15u);
  EXPECT_LT(r.GeometricMeanStd(), r.ReferenceGeometricMeanStd());
}

}  // namespace
}  // namespace sgcal
