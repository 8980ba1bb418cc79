#include "scenes/joint_clearance.h"

#include "scenes/errors.h"

namespace sgcal {
namespace {

constexpr std::uint64_t kDatasetClearanceStream = 0x434c'4541'5241'4e43ULL;  // "CLEARANC"

}  // namespace

JointOffsets DrawJointOffsets(Rng& rng, double clearance_m) {
  SGCAL_CHECK(clearance_m >= 0.0, "DrawJointOffsets: a negative clearance");
  JointOffsets offsets;
  for (Vec3& v : offsets) {
    do {  // uniform in the unit ball, by rejection
      const double x = rng.Uniform(-1.0, 1.0), y = rng.Uniform(-1.0, 1.0), z = rng.Uniform(-1.0, 1.0);
      v = Vec3(x, y, z);
    } while (v.squaredNorm() > 1.0);
    v *= clearance_m;
  }
  return offsets;
}

JointOffsets DatasetJointOffsets(std::uint64_t seed, int pose_index, double clearance_m) {
  Rng rng(CounterHash(seed, kDatasetClearanceStream, static_cast<std::uint64_t>(pose_index)), 0);
  return DrawJointOffsets(rng, clearance_m);
}

Platform DisplacedPlatform(const Platform& nominal, const Iso3& T_base_effector, const JointOffsets& offsets_in_base) {
  PlatformSpec spec = nominal.spec();
  for (size_t j = 0; j < 6; ++j) {
    spec.A_in_base[j] += offsets_in_base[j];
    spec.B_in_effector[j] += T_base_effector.linear().transpose() * offsets_in_base[6 + j];
  }
  return Platform::Create(spec);
}

}  // namespace sgcal
