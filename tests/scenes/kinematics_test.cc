#include "scenes/kinematics.h"

#include <cstdio>
#include <map>

#include <gtest/gtest.h>

#include "scenes/pose_plan.h"
#include "tests/test_util.h"

namespace sgcal {
namespace {

using testing::PositionError;
using testing::RotationError;

Platform Deltalab() { return Platform::Create(DeltalabPlatformSpec()); }

// Box well beyond the extreme-leg-length poses of the paper's plan (about
// 25 deg of tilt); poses are kept only inside the workspace (stroke, joint
// limits, scaled Jacobian rcond >= 1e-3).
PosePlan WideWorkspace() {
  PosePlan plan;
  plan.kind = PosePlan::Kind::kRandomWorkspace;
  plan.translation_half_range_m = Vec3(0.08, 0.08, 0.05);
  plan.rotation_half_range_rad = Vec3(0.45, 0.45, 0.6);
  plan.workspace.min_rcond = 1e-3;
  return plan;
}

TEST(KinematicsTest, InverseKinematicsClosesEachLeg) {
  const Platform p = Deltalab();
  Rng rng(1, 0);
  for (int i = 0; i < 100; ++i) {
    const Iso3 T = p.T_base_effector_home() * testing::RandomRigid(rng, 0.3, 0.03);
    const LegState s = InverseKinematics(p, T);
    for (int j = 0; j < 6; ++j) {
      const auto k = static_cast<size_t>(j);
      EXPECT_NEAR(s.u_in_base[k].norm(), 1.0, 1e-15);
      // A_j + L_j u_j lands on B_j expressed in the base frame.
      EXPECT_NEAR((p.A_in_base(j) + s.length_m[k] * s.u_in_base[k] - T * p.B_in_effector(j)).norm(), 0.0, 1e-15);
      EXPECT_DOUBLE_EQ(s.encoder_m[k], s.length_m[k] - p.q0_m(j));
    }
  }
}

TEST(KinematicsTest, HomeLegLengthOfTheDefaultPlatform) {
  // Hand computation: A1 = 0.2 (cos -15, sin -15, 0), B1 = 0.12 (cos -45, sin -45, 0) + (0, 0, 0.3).
  const double dx = 0.12 * std::cos(-M_PI / 4) - 0.2 * std::cos(-M_PI / 12);
  const double dy = 0.12 * std::sin(-M_PI / 4) - 0.2 * std::sin(-M_PI / 12);
  const double L = std::sqrt(dx * dx + dy * dy + 0.09);
  const LegState s = InverseKinematics(Deltalab(), Deltalab().T_base_effector_home());
  for (double l : s.length_m) EXPECT_NEAR(l, L, 1e-15);  // all six legs alike by symmetry
}

TEST(KinematicsTest, JacobianMatchesCentralDifferences) {
  const Platform p = Deltalab();
  Rng rng(2, 0);
  for (int i = 0; i < 20; ++i) {
    const Iso3 T = p.T_base_effector_home() * testing::RandomRigid(rng, 0.3, 0.03);
    const Mat6 J = KinematicJacobian(p, T);
    const double h = 1e-6;
    for (int c = 0; c < 6; ++c) {
      Vec6 d = Vec6::Zero();
      d[c] = h;
      auto lengths = [&](const Vec6& twist) {
        Iso3 Tp = T;
        Tp.translation() += twist.head<3>();
        Tp.linear() = ExpSO3(twist.tail<3>()) * T.linear();
        Vec6 L;
        const LegState s = InverseKinematics(p, Tp);
        for (int j = 0; j < 6; ++j) L[j] = s.length_m[static_cast<size_t>(j)];
        return L;
      };
      const Vec6 numeric = (lengths(d) - lengths(-d)) / (2 * h);
      // Central differences: truncation O(h^2 |L'''|) ~ 1e-12, rounding ~ 1e-16 / h = 1e-10.
      EXPECT_NEAR((J.col(c) - numeric).norm(), 0.0, 1e-9) << "column " << c;
    }
  }
}

// The property: 10,000 random poses in the workspace, inverse then
// forward kinematics from the home pose, give back the pose to 1e-10.
TEST(KinematicsTest, RoundTripTenThousandWorkspacePosesFromHome) {
  const Platform p = Deltalab();
  const PosePlan plan = WideWorkspace();
  const ForwardKinematicsOptions options;
  std::map<std::string, int> failures;
  int tested = 0, with_continuation = 0, max_iterations = 0;
  double worst_m = 0, worst_rad = 0, max_tilt_rad = 0;
  for (std::uint64_t index = 0; tested < 10000; ++index) {
    const auto T_true = SampleWorkspacePose(p, plan, 2026, index);
    if (!T_true) continue;
    ++tested;
    max_tilt_rad = std::max(max_tilt_rad, std::acos(std::clamp(T_true->linear()(2, 2), -1.0, 1.0)));
    const LegState legs = InverseKinematics(p, *T_true);
    Iso3 T;
    const ForwardKinematicsSummary s = ForwardKinematics(p, legs.encoder_m, p.T_base_effector_home(), options, &T);
    if (!s.ok()) {
      ++failures[ToString(s.status)];
      continue;
    }
    with_continuation += s.continuation_steps > 0;
    max_iterations = std::max(max_iterations, s.iterations);
    worst_m = std::max(worst_m, PositionError(T, *T_true));
    worst_rad = std::max(worst_rad, RotationError(T, *T_true));
  }
  std::printf("[ figures  ] %d poses (tilt up to %.1f deg): worst error %.3g m, %.3g rad; %d needed continuation; "
              "at most %d iterations\n",
              tested, max_tilt_rad * 180 / M_PI, worst_m, worst_rad, with_continuation, max_iterations);
  for (const auto& [why, n] : failures) std::printf("[ figures  ] %d failed: %s\n", n, why.c_str());
  EXPECT_TRUE(failures.empty());
  EXPECT_LT(worst_m, 1e-10);
  EXPECT_LT(worst_rad, 1e-10);
}

TEST(KinematicsTest, WarmStartConvergesInAFewIterations) {
  const Platform p = Deltalab();
  Rng rng(3, 0);
  for (int i = 0; i < 200; ++i) {
    const auto T_true = SampleWorkspacePose(p, WideWorkspace(), 7, static_cast<std::uint64_t>(i));
    if (!T_true) continue;
    const Iso3 start = *T_true * testing::RandomRigid(rng, 1e-3, 1e-3);
    Iso3 T;
    const auto s = ForwardKinematics(p, InverseKinematics(p, *T_true).encoder_m, start, {}, &T);
    ASSERT_TRUE(s.ok()) << s.BriefReport();
    EXPECT_LE(s.iterations, 5);
    EXPECT_EQ(s.continuation_steps, 0);
    EXPECT_LT(PositionError(T, *T_true), 1e-12);
  }
}

TEST(KinematicsTest, OutsideStrokeIsRefusedAndLeavesThePose) {
  const Platform p = Deltalab();
  PerLeg<double> q = InverseKinematics(p, p.T_base_effector_home()).encoder_m;
  q[3] = p.q_max_m() + 1e-4;
  Iso3 T = Iso3::Identity();
  const auto s = ForwardKinematics(p, q, p.T_base_effector_home(), {}, &T);
  EXPECT_EQ(s.status, ForwardKinematicsStatus::kOutsideStroke);
  EXPECT_NE(s.message.find("leg 4"), std::string::npos) << s.message;
  EXPECT_TRUE(T.isApprox(Iso3::Identity()));
}

TEST(KinematicsTest, NonFiniteInputIsRefused) {
  const Platform p = Deltalab();
  PerLeg<double> q = InverseKinematics(p, p.T_base_effector_home()).encoder_m;
  q[0] = std::nan("");
  Iso3 T;
  EXPECT_EQ(ForwardKinematics(p, q, p.T_base_effector_home(), {}, &T).status, ForwardKinematicsStatus::kInvalidInput);
}

TEST(KinematicsTest, IterationCapGivesNoConvergence) {
  const Platform p = Deltalab();
  std::optional<Iso3> T_sampled;
  for (std::uint64_t i = 0; !T_sampled || testing::PositionError(*T_sampled, p.T_base_effector_home()) < 0.03; ++i)
    T_sampled = SampleWorkspacePose(p, WideWorkspace(), 1, i);
  const Iso3 T_true = *T_sampled;
  ForwardKinematicsOptions o;
  o.max_iterations = 1;
  o.continuation_steps = 0;
  Iso3 T;
  const auto s = ForwardKinematics(p, InverseKinematics(p, T_true).encoder_m, p.T_base_effector_home(), o, &T);
  EXPECT_EQ(s.status, ForwardKinematicsStatus::kNoConvergence) << s.BriefReport();
}

TEST(KinematicsTest, SingularStartIsReportedNotSolved) {
  // A true singularity of the default platform: rotating the effector about z
  // at the home height makes det J change sign; bisect to it.
  const Platform p = Deltalab();
  auto det_at = [&](double angle) {
    return KinematicJacobian(p, MakeIso3(RotationFromRpy(Vec3(0, 0, angle)), p.T_base_effector_home().translation()))
        .determinant();
  };
  double lo = 0.0, hi = 0.0;
  for (double a = 0.05; a < M_PI; a += 0.05) {
    if (det_at(a) * det_at(0.0) < 0) {
      hi = a;
      lo = a - 0.05;
      break;
    }
  }
  ASSERT_GT(hi, 0.0) << "no torsion singularity found";
  for (int i = 0; i < 200; ++i) {
    const double mid = 0.5 * (lo + hi);
    (det_at(mid) * det_at(lo) > 0 ? lo : hi) = mid;
  }
  const Iso3 singular = MakeIso3(RotationFromRpy(Vec3(0, 0, lo)), p.T_base_effector_home().translation());
  EXPECT_LT(JacobianRcond(p, singular), 1e-10);
  ForwardKinematicsOptions o;
  o.check_stroke = false;
  Iso3 T;
  const auto s = ForwardKinematics(p, InverseKinematics(p, p.T_base_effector_home()).encoder_m, singular, o, &T);
  EXPECT_EQ(s.status, ForwardKinematicsStatus::kSingularJacobian) << s.BriefReport();
}

TEST(KinematicsTest, PoseBeyondTheJointLimitsIsReported) {
  PlatformSpec spec = DeltalabPlatformSpec();
  spec.joint_limits = JointLimits{.base_max_rad = 0.40, .effector_max_rad = 0.40};  // home: 0.36 rad
  const Platform tight = Platform::Create(spec);
  const Platform p = Deltalab();
  const Iso3 tilted = MakeIso3(RotationFromRpy(Vec3(0.25, 0, 0)), Vec3(0, 0, 0.30));
  ASSERT_TRUE(CheckPose(p, tilted).ok());
  ASSERT_FALSE(CheckPose(tight, tilted).within_joint_limits);
  Iso3 T;
  const auto s = ForwardKinematics(tight, InverseKinematics(tight, tilted).encoder_m, tight.T_base_effector_home(),
                                   {}, &T);
  EXPECT_EQ(s.status, ForwardKinematicsStatus::kOutsideJointLimits) << s.BriefReport();
}

TEST(KinematicsTest, OptionsValidateSaysWhatIsWrong) {
  ForwardKinematicsOptions o;
  EXPECT_EQ(o.Validate(), "");
  o.max_iterations = 0;
  EXPECT_EQ(o.Validate(), "max_iterations: expected >= 1, got 0");
  o = {};
  o.tolerance_m = -1;
  EXPECT_NE(o.Validate().find("tolerance_m"), std::string::npos);
}

TEST(KinematicsTest, SummaryReportsNameTheStatus) {
  const Platform p = Deltalab();
  Iso3 T;
  const auto s = ForwardKinematics(p, InverseKinematics(p, p.T_base_effector_home()).encoder_m,
                                   p.T_base_effector_home(), {}, &T);
  EXPECT_TRUE(s.ok());
  EXPECT_NE(s.BriefReport().find("converged"), std::string::npos);
  EXPECT_NE(s.FullReport().find("Jacobian rcond"), std::string::npos);
}

}  // namespace
}  // namespace sgcal
