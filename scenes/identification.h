// The 30 identification parameters of the paper (section 2, Table 2) and the
// identification frames they are expressed in (section 4.3.2).
//
// The base identification frame has its origin at A1, its x axis through A3,
// and A5 in its xy-plane with y > 0 (z = x x (A5 - A1), normalised); the
// effector identification frame likewise with B1, B3, B5. In these frames
// A1 = 0, A3 = (x_A3, 0, 0), A5 = (x_A5, y_A5, 0), which removes 3 + 2 + 1
// coordinates per plate from the 36 joint coordinates, leaving
//   x_A2 y_A2 z_A2 x_A3 x_A4 y_A4 z_A4 x_A5 y_A5 x_A6 y_A6 z_A6   (12)
//   the same twelve with B                                         (12)
//   q0_1 ... q0_6                                                  (6)
#pragma once

#include <array>
#include <string>
#include <string_view>

#include "scenes/platform.h"

namespace sgcal {

inline constexpr int kNumParameters = 30;

// Names in the order of conventions.md and the paper's Table 2.
const std::array<std::string, kNumParameters>& ParameterNames();

// Index of a parameter name, or -1.
int ParameterIndex(std::string_view name);

struct IdentificationParameters {
  std::array<double, kNumParameters> values{};

  double& operator[](int i) { return values[static_cast<size_t>(i)]; }
  double operator[](int i) const { return values[static_cast<size_t>(i)]; }
  // Value by name; throws InputError for an unknown name.
  double at(std::string_view name) const;

  // Joint centres in the identification frames (A1, A3, A5 etc. filled with their fixed zeros).
  PerLeg<Vec3> A_in_base_id() const;
  PerLeg<Vec3> B_in_effector_id() const;
  PerLeg<double> q0_m() const;
};

// T_cad_id: the identification frame of three joints, as a transform from
// identification-frame coordinates to the CAD frame the joints are given in.
Iso3 IdentificationFrameFromJoints(const Vec3& P1, const Vec3& P3, const Vec3& P5);

// Where the identification frames sit in a platform's CAD frames.
struct IdentificationFrames {
  Iso3 T_base_base_id = Iso3::Identity();
  Iso3 T_effector_effector_id = Iso3::Identity();
};

IdentificationFrames ComputeIdentificationFrames(const Platform& platform);

// CAD description -> the 30 parameters (exact up to rounding).
IdentificationParameters ParametersFromPlatform(const Platform& platform);

// The 30 parameters -> a platform in CAD frames placed by `frames`, with stroke,
// shapes and limits taken from `like`. The home pose is `like`'s, expressed
// between the identification frames and carried over, so with `like`'s own
// frames the round trip is exact, and with identity frames the result is the
// platform written in its identification frames.
Platform PlatformFromParameters(const IdentificationParameters& parameters, const Platform& like,
                                const IdentificationFrames& frames);

}  // namespace sgcal
