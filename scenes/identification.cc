#include "scenes/identification.h"

#include "scenes/errors.h"

namespace sgcal {
namespace {

// (joint index 0..5, coordinate 0..2) of the twelve free coordinates of a plate.
constexpr std::array<std::array<int, 2>, 12> kFreeCoordinates = {{
    {1, 0}, {1, 1}, {1, 2},  // x2 y2 z2
    {2, 0},                  // x3
    {3, 0}, {3, 1}, {3, 2},  // x4 y4 z4
    {4, 0}, {4, 1},          // x5 y5
    {5, 0}, {5, 1}, {5, 2},  // x6 y6 z6
}};

std::array<std::string, kNumParameters> MakeNames() {
  std::array<std::string, kNumParameters> names;
  const char axis[3] = {'x', 'y', 'z'};
  for (int plate = 0; plate < 2; ++plate) {
    for (size_t i = 0; i < 12; ++i) {
      const auto [joint, coord] = kFreeCoordinates[i];
      names[static_cast<size_t>(plate * 12) + i] =
          std::string(1, axis[coord]) + "_" + (plate == 0 ? "A" : "B") + std::to_string(joint + 1);
    }
  }
  for (size_t j = 0; j < 6; ++j) names[24 + j] = "q0_" + std::to_string(j + 1);
  return names;
}

PerLeg<Vec3> Unpack(const IdentificationParameters& p, int offset) {
  PerLeg<Vec3> joints{};
  for (auto& v : joints) v.setZero();
  for (size_t i = 0; i < 12; ++i) {
    const auto [joint, coord] = kFreeCoordinates[i];
    joints[static_cast<size_t>(joint)][coord] = p[offset + static_cast<int>(i)];
  }
  return joints;
}

void Pack(const PerLeg<Vec3>& joints, int offset, IdentificationParameters* p) {
  for (size_t i = 0; i < 12; ++i) {
    const auto [joint, coord] = kFreeCoordinates[i];
    (*p)[offset + static_cast<int>(i)] = joints[static_cast<size_t>(joint)][coord];
  }
}

}  // namespace

const std::array<std::string, kNumParameters>& ParameterNames() {
  static const std::array<std::string, kNumParameters> names = MakeNames();
  return names;
}

int ParameterIndex(std::string_view name) {
  const auto& names = ParameterNames();
  for (size_t i = 0; i < names.size(); ++i)
    if (names[i] == name) return static_cast<int>(i);
  return -1;
}

double IdentificationParameters::at(std::string_view name) const {
  const int i = ParameterIndex(name);
  if (i < 0) throw InputError("unknown identification parameter '" + std::string(name) + "'");
  return (*this)[i];
}

PerLeg<Vec3> IdentificationParameters::A_in_base_id() const { return Unpack(*this, 0); }
PerLeg<Vec3> IdentificationParameters::B_in_effector_id() const { return Unpack(*this, 12); }
PerLeg<double> IdentificationParameters::q0_m() const {
  PerLeg<double> q0{};
  for (size_t j = 0; j < 6; ++j) q0[j] = values[24 + j];
  return q0;
}

Iso3 IdentificationFrameFromJoints(const Vec3& P1, const Vec3& P3, const Vec3& P5) {
  const Vec3 x = (P3 - P1).normalized();
  const Vec3 z = x.cross(P5 - P1).normalized();
  const Vec3 y = z.cross(x);
  Mat3 R;
  R.col(0) = x;
  R.col(1) = y;
  R.col(2) = z;
  return MakeIso3(R, P1);
}

IdentificationFrames ComputeIdentificationFrames(const Platform& platform) {
  IdentificationFrames f;
  f.T_base_base_id =
      IdentificationFrameFromJoints(platform.A_in_base(0), platform.A_in_base(2), platform.A_in_base(4));
  f.T_effector_effector_id = IdentificationFrameFromJoints(
      platform.B_in_effector(0), platform.B_in_effector(2), platform.B_in_effector(4));
  return f;
}

IdentificationParameters ParametersFromPlatform(const Platform& platform) {
  const IdentificationFrames f = ComputeIdentificationFrames(platform);
  const Iso3 T_base_id_base = f.T_base_base_id.inverse();
  const Iso3 T_effector_id_effector = f.T_effector_effector_id.inverse();
  PerLeg<Vec3> A{}, B{};
  for (int j = 0; j < 6; ++j) {
    A[static_cast<size_t>(j)] = T_base_id_base * platform.A_in_base(j);
    B[static_cast<size_t>(j)] = T_effector_id_effector * platform.B_in_effector(j);
  }
  IdentificationParameters p;
  Pack(A, 0, &p);
  Pack(B, 12, &p);
  for (int j = 0; j < 6; ++j) p[24 + j] = platform.q0_m(j);
  return p;
}

Platform PlatformFromParameters(const IdentificationParameters& parameters, const Platform& like,
                                const IdentificationFrames& frames) {
  PlatformSpec spec = like.spec();
  const PerLeg<Vec3> A = parameters.A_in_base_id();
  const PerLeg<Vec3> B = parameters.B_in_effector_id();
  for (size_t j = 0; j < 6; ++j) {
    spec.A_in_base[j] = frames.T_base_base_id * A[j];
    spec.B_in_effector[j] = frames.T_effector_effector_id * B[j];
  }
  spec.q0_m = parameters.q0_m();
  // Keep the physical home pose: express it between `like`'s identification
  // frames, then place those frames where `frames` says.
  const IdentificationFrames like_frames = ComputeIdentificationFrames(like);
  const Iso3 T_base_id_effector_id = like_frames.T_base_base_id.inverse() * like.T_base_effector_home() *
                                     like_frames.T_effector_effector_id;
  spec.T_base_effector_home =
      frames.T_base_base_id * T_base_id_effector_id * frames.T_effector_effector_id.inverse();
  return Platform::Create(spec);
}

}  // namespace sgcal
