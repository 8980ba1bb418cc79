// Pose plans: which platform poses a scene visits.
//
//  - extreme_leg_lengths (paper section 4.3.2): each pose draws, for every leg,
//    an encoder reading in the outer band of the stroke at a randomly chosen
//    end ([q_min + margin, q_min + margin + band] or the mirror at q_max), then
//    solves forward kinematics from the home pose; poses that do not converge,
//    leave the workspace or come near a singularity are redrawn.
//  - random_workspace: translations and roll-pitch-yaw drawn uniformly in a box
//    around the home pose, kept when inside the workspace.
//  - explicit: a list of poses (T_base_effector) or of encoder readings.
//
// The workspace here is: every encoder reading in [q_min + margin, q_max -
// margin], every joint within its limits, and the Jacobian's scaled rcond at
// least min_rcond. Every resolved pose is checked against it.
#pragma once

#include <cstdint>
#include <optional>
#include <string>
#include <vector>

#include "scenes/kinematics.h"

namespace sgcal {

struct WorkspaceLimits {
  double stroke_margin_m = 0.0;  // distance kept from each end of the stroke
  double min_rcond = 1e-3;       // scaled Jacobian rcond (see JacobianRcond)
};

// Empty when the pose is in the workspace, else why not.
std::string WorkspaceViolation(const Platform& platform, const Iso3& T_base_effector,
                               const WorkspaceLimits& limits);

struct ExplicitPose {
  std::optional<Iso3> T_base_effector;         // either a pose ...
  std::optional<PerLeg<double>> encoder_m;     // ... or encoder readings (solved by FK)
};

struct PosePlan {
  enum class Kind { kExtremeLegLengths, kRandomWorkspace, kExplicit };
  Kind kind = Kind::kExtremeLegLengths;
  int count = 15;                      // extreme / random
  double band_fraction = 0.1;          // extreme: band width as a fraction of the stroke
  Vec3 translation_half_range_m{0.04, 0.04, 0.04};   // random: box around home
  Vec3 rotation_half_range_rad{0.15, 0.15, 0.25};    // random: roll, pitch, yaw
  std::vector<ExplicitPose> poses;     // explicit
  WorkspaceLimits workspace;
  int max_attempts_per_pose = 2000;

  std::string Validate() const;  // empty when usable
};

const char* ToString(PosePlan::Kind kind);

// The most draws a sampled plan of `count` poses may make in all (200,000 +
// 10 per pose, docs/limits.md): bounds planning to seconds whatever the scene.
std::int64_t MaxTotalPoseAttempts(int count);

// The plan's poses, deterministic in (platform, plan, seed). Throws InputError
// naming the pose ("poses.list[3]") when an explicit pose is outside the
// workspace or its readings have no solution, and RunError when sampling
// cannot find enough poses: a pose not found in max_attempts_per_pose draws,
// or a plan projected (from the acceptance rate so far) or found to need more
// than MaxTotalPoseAttempts(count) draws.
std::vector<Iso3> ResolvePosePlan(const Platform& platform, const PosePlan& plan, std::uint64_t seed);

// One random pose in the workspace box of `plan` (used by the sampler and tests).
std::optional<Iso3> SampleWorkspacePose(const Platform& platform, const PosePlan& plan, std::uint64_t seed,
                                        std::uint64_t index);

}  // namespace sgcal
