#include "scenes/pose_plan.h"

#include <cmath>

#include <fmt/format.h>

#include "scenes/errors.h"
#include "scenes/random.h"

namespace sgcal {
namespace {
constexpr std::uint64_t kExtremeStream = 0x45585452454d4500ULL;  // "EXTREME"
constexpr std::uint64_t kRandomStream = 0x52414e444f4d0000ULL;   // "RANDOM"

// Fails fast, with the acceptance rate, when a sampled plan would need more
// draws in all than MaxTotalPoseAttempts(count): checked after every pose
// once kMinAttemptsForRate draws give a rate worth projecting from.
class AttemptBudget {
 public:
  AttemptBudget(const char* plan_name, int count, const char* advice)
      : plan_name_(plan_name), count_(count), budget_(MaxTotalPoseAttempts(count)), advice_(advice) {}

  void Count() { ++attempts_; }

  void AfterPose(int found) const {
    if (found >= count_) return;
    const bool over = attempts_ > budget_;
    const double projected = found > 0 ? static_cast<double>(attempts_) / found * count_ : 0.0;
    if (!over && !(attempts_ >= kMinAttemptsForRate && projected > budget_)) return;
    throw RunError(fmt::format(
        "pose plan {}: {} of {} poses found in {} draws (1 draw in {:.0f} accepted); the plan would need about "
        "{:.0f} draws, over the budget of {} for {} poses (docs/limits.md): {}",
        plan_name_, found, count_, attempts_, found > 0 ? static_cast<double>(attempts_) / found : 0.0,
        projected, budget_, count_, advice_));
  }

 private:
  static constexpr std::int64_t kMinAttemptsForRate = 10000;
  const char* plan_name_;
  int count_;
  std::int64_t budget_;
  const char* advice_;
  std::int64_t attempts_ = 0;
};
}  // namespace

std::int64_t MaxTotalPoseAttempts(int count) { return 200000 + 10 * static_cast<std::int64_t>(count); }

std::string WorkspaceViolation(const Platform& platform, const Iso3& T, const WorkspaceLimits& limits) {
  const PoseCheck check = CheckPose(platform, T, limits.stroke_margin_m);
  if (!check.ok()) return check.reason;
  const double rcond = JacobianRcond(platform, T);
  if (rcond < limits.min_rcond)
    return fmt::format("too close to a singularity (Jacobian rcond {:.3g} < {:.3g})", rcond, limits.min_rcond);
  return "";
}

const char* ToString(PosePlan::Kind kind) {
  switch (kind) {
    case PosePlan::Kind::kExtremeLegLengths: return "extreme_leg_lengths";
    case PosePlan::Kind::kRandomWorkspace: return "random_workspace";
    case PosePlan::Kind::kExplicit: return "explicit";
  }
  return "unknown";
}

std::string PosePlan::Validate() const {
  if (kind != Kind::kExplicit && (count < 1 || count > 100000)) return fmt::format("count: expected 1..100000, got {}", count);
  if (kind == Kind::kExplicit && poses.empty()) return "list: expected at least one pose, got none";
  if (!(band_fraction > 0.0 && band_fraction <= 0.5))
    return fmt::format("band_fraction: expected in (0, 0.5], got {}", band_fraction);
  if (!(translation_half_range_m.allFinite() && translation_half_range_m.minCoeff() >= 0.0))
    return "translation_half_range_m: expected three numbers >= 0";
  if (!(rotation_half_range_rad.allFinite() && rotation_half_range_rad.minCoeff() >= 0.0 &&
        rotation_half_range_rad.maxCoeff() < M_PI / 2))
    return "rotation_half_range_rad: expected three angles in [0, pi/2)";
  if (!(workspace.stroke_margin_m >= 0.0)) return fmt::format("stroke_margin_m: expected >= 0, got {}", workspace.stroke_margin_m);
  if (!(workspace.min_rcond >= 0.0 && workspace.min_rcond < 1.0))
    return fmt::format("min_rcond: expected in [0, 1), got {}", workspace.min_rcond);
  // Bounded, so that no scene can make pose planning run for hours (docs/limits.md).
  if (max_attempts_per_pose < 1 || max_attempts_per_pose > 100000)
    return fmt::format("max_attempts_per_pose: expected 1..100000, got {}", max_attempts_per_pose);
  return "";
}

std::optional<Iso3> SampleWorkspacePose(const Platform& platform, const PosePlan& plan, std::uint64_t seed,
                                        std::uint64_t index) {
  Rng rng(seed, kRandomStream ^ Mix64(index));
  Vec3 dp, rpy;
  for (int i = 0; i < 3; ++i) dp[i] = rng.Uniform(-1.0, 1.0) * plan.translation_half_range_m[i];
  for (int i = 0; i < 3; ++i) rpy[i] = rng.Uniform(-1.0, 1.0) * plan.rotation_half_range_rad[i];
  const Iso3& home = platform.T_base_effector_home();
  const Iso3 T = MakeIso3(RotationFromRpy(rpy) * home.linear(), home.translation() + dp);
  if (!WorkspaceViolation(platform, T, plan.workspace).empty()) return std::nullopt;
  return T;
}

std::vector<Iso3> ResolvePosePlan(const Platform& platform, const PosePlan& plan, std::uint64_t seed) {
  const std::string invalid = plan.Validate();
  if (!invalid.empty()) throw InputError("field 'poses." + invalid);
  std::vector<Iso3> poses;
  const ForwardKinematicsOptions fk;
  switch (plan.kind) {
    case PosePlan::Kind::kExtremeLegLengths: {
      const double stroke = platform.q_max_m() - platform.q_min_m();
      const double margin = plan.workspace.stroke_margin_m;
      const double band = plan.band_fraction * (stroke - 2.0 * margin);
      AttemptBudget budget("extreme_leg_lengths", plan.count,
                           "widen band_fraction or the joint limits, lower min_rcond, or ask for fewer poses");
      for (int k = 0; k < plan.count; ++k) {
        bool found = false;
        for (int attempt = 0; attempt < plan.max_attempts_per_pose && !found; ++attempt) {
          budget.Count();
          Rng rng(seed, kExtremeStream ^ Mix64(static_cast<std::uint64_t>(k) * 1000003ULL +
                                               static_cast<std::uint64_t>(attempt)));
          PerLeg<double> q{};
          for (auto& qj : q) {
            const bool high = rng.Uniform01() < 0.5;
            const double depth = rng.Uniform(0.0, band);
            qj = high ? platform.q_max_m() - margin - depth : platform.q_min_m() + margin + depth;
          }
          Iso3 T;
          if (!ForwardKinematics(platform, q, platform.T_base_effector_home(), fk, &T).ok()) continue;
          if (!WorkspaceViolation(platform, T, plan.workspace).empty()) continue;
          poses.push_back(T);
          found = true;
        }
        if (!found)
          throw RunError(fmt::format("pose plan extreme_leg_lengths: no reachable pose with extreme leg lengths "
                                     "found for pose {} in {} attempts (widen band_fraction or the joint limits)",
                                     k + 1, plan.max_attempts_per_pose));
        budget.AfterPose(k + 1);
      }
      break;
    }
    case PosePlan::Kind::kRandomWorkspace: {
      AttemptBudget budget("random_workspace", plan.count,
                           "shrink the ranges, lower min_rcond, or ask for fewer poses");
      for (int k = 0; k < plan.count; ++k) {
        std::optional<Iso3> T;
        for (int attempt = 0; attempt < plan.max_attempts_per_pose && !T; ++attempt) {
          budget.Count();
          T = SampleWorkspacePose(platform, plan, seed,
                                  static_cast<std::uint64_t>(k) * 1000003ULL + static_cast<std::uint64_t>(attempt));
        }
        if (!T)
          throw RunError(fmt::format("pose plan random_workspace: no pose inside the workspace found for pose {} "
                                     "in {} attempts (shrink the ranges)",
                                     k + 1, plan.max_attempts_per_pose));
        poses.push_back(*T);
        budget.AfterPose(k + 1);
      }
      break;
    }
    case PosePlan::Kind::kExplicit: {
      for (size_t i = 0; i < plan.poses.size(); ++i) {
        const ExplicitPose& p = plan.poses[i];
        Iso3 T;
        if (p.T_base_effector) {
          T = *p.T_base_effector;
        } else {
          SGCAL_CHECK(p.encoder_m.has_value(), "explicit pose without pose or readings");
          const ForwardKinematicsSummary s =
              ForwardKinematics(platform, *p.encoder_m, platform.T_base_effector_home(), fk, &T);
          if (!s.ok())
            throw InputError(fmt::format("field 'poses.list[{}]': expected encoder readings with a forward "
                                         "kinematics solution, got {}",
                                         i, s.BriefReport()));
        }
        const std::string why = WorkspaceViolation(platform, T, plan.workspace);
        if (!why.empty())
          throw InputError(
              fmt::format("field 'poses.list[{}]': expected a pose inside the workspace, got {}", i, why));
        poses.push_back(T);
      }
      break;
    }
  }
  return poses;
}

}  // namespace sgcal
