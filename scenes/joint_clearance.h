// Joint clearance: a real joint's centre is not fixed. Its ball sits in a
// socket with play, so from pose to pose the centre of rotation moves by up to
// the clearance c (renaud-2003, section 3.2: eq. 6's distances from A_j to
// the measured axes say whether a joint has clearance). Both `sgcal simulate`
// (calib/simulation.h) and the renderer (`sgcal render` / `sgcal run`
// `--joint-clearance-um`, render/dataset.h) model it the same way: at each
// pose k, every joint centre (A_j in the base frame, B_j on the effector) sits
// at its nominal place plus an offset drawn uniformly in the ball of radius c,
// independently per pose and joint; the legs' axes and lengths, so the
// encoder readings, follow the displaced centres, while the pose
// T_base_effector is the commanded one.
#pragma once

#include <array>
#include <cstdint>

#include "scenes/platform.h"
#include "scenes/random.h"

namespace sgcal {

// Offsets in the base frame: [0, 6) for A_1..A_6, [6, 12) for B_1..B_6.
using JointOffsets = std::array<Vec3, 12>;

// Twelve offsets uniform in the ball of radius clearance_m (by rejection, three
// Uniform(-1, 1) draws per try), A_1..A_6 then B_1..B_6. clearance_m >= 0.
JointOffsets DrawJointOffsets(Rng& rng, double clearance_m);

// The offsets of pose `pose_index` of a rendered dataset: deterministic in
// (seed, pose_index), the same for every camera placement and shot of the pose.
JointOffsets DatasetJointOffsets(std::uint64_t seed, int pose_index, double clearance_m);

// The platform as it stands at T_base_effector: A_j moved by offsets[j] and
// B_j by offsets[6 + j] (given in the base frame, turned into the effector
// frame by T_base_effector's rotation). Everything else is the nominal's.
Platform DisplacedPlatform(const Platform& nominal, const Iso3& T_base_effector, const JointOffsets& offsets_in_base);

}  // namespace sgcal
