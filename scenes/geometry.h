// Rigid-body helpers shared by every part of sgcal.
//
// Frames follow conventions.md: T_a_b maps coordinates in frame b to frame a,
// p_a = T_a_b * p_b. Rotations are updated multiplicatively on SO(3) through
// the exponential map exp([w]x) (Rodrigues), never by adding to angles.
#pragma once

#include <array>
#include <vector>

#include <Eigen/Core>
#include <Eigen/Geometry>

namespace sgcal {

using Vec3 = Eigen::Vector3d;
using Mat3 = Eigen::Matrix3d;
using Vec6 = Eigen::Matrix<double, 6, 1>;
using Mat6 = Eigen::Matrix<double, 6, 6>;
using Iso3 = Eigen::Isometry3d;

// Six of anything, indexed by leg (0-based in code, 1-based in files and names).
template <typename T>
using PerLeg = std::array<T, 6>;

// Skew-symmetric matrix [w]x, so that [w]x v = w x v.
Mat3 Skew(const Vec3& w);

// Rodrigues: rotation by angle |w| about w/|w|; exact near zero.
Mat3 ExpSO3(const Vec3& w);

// Inverse of ExpSO3 for angles in [0, pi]; accurate near 0 and pi.
Vec3 LogSO3(const Mat3& R);

// Rotation from roll-pitch-yaw (rad) about fixed x, then y, then z:
// R = Rz(yaw) * Ry(pitch) * Rx(roll).
Mat3 RotationFromRpy(const Vec3& rpy_rad);

// Inverse of RotationFromRpy, with pitch in [-pi/2, pi/2].
Vec3 RpyFromRotation(const Mat3& R);

// Rigid transform from a rotation and a translation.
Iso3 MakeIso3(const Mat3& R, const Vec3& t);

// Rotation angle of the relative rotation R_a^T R_b (rad, in [0, pi]).
double RotationAngleBetween(const Mat3& R_a, const Mat3& R_b);

// Projects a nearly-orthonormal matrix onto SO(3) (polar decomposition by SVD).
Mat3 NearestRotation(const Mat3& M);

// The proper rigid motion T (det R = +1) that best maps src onto dst in the
// least-squares sense, dst_i ~ R src_i + t (Kabsch: SVD of the centred
// cross-covariance, the sign of the last singular vector fixed). Needs
// src.size() == dst.size() >= 3.
Iso3 BestRigidMotion(const std::vector<Vec3>& src, const std::vector<Vec3>& dst);

// True when every entry is finite.
bool AllFinite(const Iso3& T);

}  // namespace sgcal
