// RunExperiment's checks before rendering: an a priori model whose forward
// kinematics fails at a planned pose is found in milliseconds, not after the
// render.
#include "pipeline/run_experiment.h"

#include <gtest/gtest.h>

#include "scenes/default_scene.h"
#include "scenes/errors.h"
#include "scenes/platform.h"

namespace sgcal {
namespace {

TEST(RunExperimentTest, APrioriForwardKinematicsIsCheckedAtEveryPlannedPose) {
  const Scene scene = DefaultScene();
  EXPECT_EQ(APrioriForwardKinematicsProblem(scene, scene.platform), "");
  RunExperimentOptions o;  // the run's default 2 mm perturbation is fine on deltalab
  EXPECT_EQ(APrioriForwardKinematicsProblem(scene, DrawAPriori(scene, o).platform), "");
  // Encoder offsets 40 mm off, alternately short and long (the home pose
  // stays inside the stroke): the extreme planned poses have no solution.
  PlatformSpec spec = scene.platform.spec();
  for (int j = 0; j < 6; ++j) spec.q0_m[static_cast<size_t>(j)] += j % 2 == 0 ? -0.04 : 0.04;
  const Platform wrong = Platform::Create(spec);
  const std::string why = APrioriForwardKinematicsProblem(scene, wrong);
  EXPECT_NE(why.find("of 15"), std::string::npos) << why;
  EXPECT_NE(why.find("no forward kinematics solution"), std::string::npos) << why;
}

// The default render: one pass refined by 12 passes near the outlines; edge passes need that one pass.
TEST(RunExperimentTest, EdgeSamplesRefineTheOnePassOnly) {
  RunExperimentOptions o;
  EXPECT_EQ(o.samples_per_pixel, 1);
  EXPECT_EQ(o.edge_samples, 12);
  EXPECT_EQ(o.Validate(), "");
  o.samples_per_pixel = 12;
  EXPECT_NE(o.Validate().find("render: edge_samples: expected samples_per_pixel = 1"), std::string::npos) << o.Validate();
  o.edge_samples = 0;
  EXPECT_EQ(o.Validate(), "");
  o.samples_per_pixel = 1;
  o.edge_samples = 5000;
  EXPECT_NE(o.Validate().find("render: edge_samples: expected 0..4096, got 5000"), std::string::npos) << o.Validate();
}

TEST(RunExperimentTest, FailsBeforeRenderingWhenTheAPrioriModelCannotPredictTheLegs) {
  const Scene scene = DefaultScene();
  RunExperimentOptions o;
  o.perturbation_m = 0.02;  // a priori parameters off by up to 20 mm
  ASSERT_NE(APrioriForwardKinematicsProblem(scene, DrawAPriori(scene, o).platform), "");
  try {
    RunExperiment(scene, o, ::testing::TempDir() + "/never-written");
    FAIL() << "expected a RunError";
  } catch (const RunError& e) {
    EXPECT_NE(std::string(e.what()).find("before rendering"), std::string::npos) << e.what();
  }
  // Off by up to 60 mm, the model is not even a platform (its home pose leaves
  // the stroke): a bad option, named.
  o.perturbation_m = 0.06;
  try {
    DrawAPriori(scene, o);
    FAIL() << "expected an InputError";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("--perturbation-mm"), std::string::npos) << e.what();
  }
}

}  // namespace
}  // namespace sgcal

namespace sgcal {
namespace {

// The brief report names the joints the joint-clearance test flags, with their p-values, and methods with
// the same verdicts share one line.
TEST(RunExperimentTest, BriefReportNamesTheFlaggedJointsOncePerVerdict) {
  RunExperimentResult r;
  for (CalibrationMethod m : {CalibrationMethod::kMaximumLikelihood, CalibrationMethod::kPaper}) {
    RunMethodResult mr;
    mr.method = m;
    mr.ok = true;
    mr.calibration.method = m;
    mr.calibration.clearance = {{1, 3, 30.0, 24, 0.2, false}, {3, 2, 70.0, 24, 0.0012, true}};
    r.methods.push_back(mr);
  }
  std::string brief = r.BriefReport();
  EXPECT_NE(brief.find("ml, paper joint-clearance test (eq. 6 distances, chi^2): 1 of 2 base joints flagged: A3 "
                       "(p = 0.0012)"),
            std::string::npos)
      << brief;
  r.methods[1].calibration.clearance[1].clearance = false;  // the paper method's test now flags none
  brief = r.BriefReport();
  EXPECT_NE(brief.find("ml     joint-clearance test (eq. 6 distances, chi^2): 1 of 2 base joints flagged: A3"),
            std::string::npos)
      << brief;
  EXPECT_NE(brief.find("paper  joint-clearance test (eq. 6 distances, chi^2): 0 of 2 base joints flagged\n"),
            std::string::npos)
      << brief;
}

}  // namespace
}  // namespace sgcal
