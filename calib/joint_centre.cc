#include "calib/joint_centre.h"

#include <algorithm>
#include <cmath>

#include <Eigen/SVD>
#include <boost/math/distributions/chi_squared.hpp>
#include <fmt/format.h>

#include "scenes/errors.h"

namespace sgcal {
namespace {

Eigen::Matrix3d Skew(const Vec3& v) {
  Eigen::Matrix3d m;
  m << 0, -v.z(), v.y(), v.z(), 0, -v.x(), -v.y(), v.x(), 0;
  return m;
}

struct Solve {
  Vec3 centre;
  double condition;
};

Solve SolveCentre(const std::vector<const AxisMeasurement*>& axes, int leg) {
  const int T = static_cast<int>(axes.size());
  Eigen::MatrixXd A(3 * T, 3);
  Eigen::VectorXd b(3 * T);
  for (int k = 0; k < T; ++k) {
    A.block<3, 3>(3 * k, 0) = Skew(axes[static_cast<size_t>(k)]->u);
    b.segment<3>(3 * k) = axes[static_cast<size_t>(k)]->u.cross(axes[static_cast<size_t>(k)]->M);
  }
  Eigen::JacobiSVD<Eigen::MatrixXd> svd(A, Eigen::ComputeThinU | Eigen::ComputeThinV);
  const Eigen::Vector3d s = svd.singularValues();
  if (!(s(2) > 1e-9 * s(0)))
    throw RunError(fmt::format("joint centre of leg {} (eq. 6): the axes of its {} poses are parallel, "
                               "so their common point is undetermined (singular values {:.3g} {:.3g} {:.3g})",
                               leg, T, s(0), s(1), s(2)));
  return {svd.solve(b), s(0) / s(2)};
}

}  // namespace

std::vector<JointClearanceTest> TestJointClearance(const std::vector<JointCentreFit>& fits, double alpha) {
  SGCAL_CHECK(alpha > 0.0 && alpha < 1.0, "clearance alpha in (0, 1)");
  std::vector<JointClearanceTest> out;
  for (int leg = 1; leg <= 6; ++leg) {
    JointClearanceTest t;
    t.leg = leg;
    for (const JointCentreFit& f : fits)
      if (f.leg == leg && f.dof > 0) {
        ++t.placements;
        t.chi2 += f.chi2;
        t.dof += f.dof;
      }
    if (t.placements == 0) continue;
    t.p_value = boost::math::cdf(boost::math::complement(boost::math::chi_squared(t.dof), t.chi2));
    t.clearance = t.p_value < alpha;
    out.push_back(t);
  }
  return out;
}

std::string JointCentreOptions::Validate() const {
  if (!(outlier_threshold >= 0.0)) return fmt::format("outlier_threshold: expected >= 0, got {}", outlier_threshold);
  if (!(clearance_warn_ratio > 0.0 && clearance_fail_ratio >= clearance_warn_ratio))
    return fmt::format("clearance ratios: expected 0 < warn <= fail, got {} and {}", clearance_warn_ratio,
                       clearance_fail_ratio);
  if (!(clearance_alpha > 0.0 && clearance_alpha < 1.0))
    return fmt::format("clearance_alpha: expected in (0, 1), got {}", clearance_alpha);
  return "";
}

const char* ToString(ClearanceVerdict v) {
  switch (v) {
    case ClearanceVerdict::kNoClearance: return "no clearance";
    case ClearanceVerdict::kPossibleClearance: return "possible clearance";
    case ClearanceVerdict::kClearance: return "clearance";
    case ClearanceVerdict::kNoiseUnknown: break;
  }
  return "noise unknown";
}

JointCentreFit FitJointCentre(int leg, const std::vector<AxisMeasurement>& axes, const std::vector<int>& pose_indices,
                              const JointCentreOptions& options) {
  SGCAL_CHECK(axes.size() == pose_indices.size(), "one pose index per axis");
  if (axes.size() < 2)
    throw RunError(fmt::format("joint centre of leg {} (eq. 6): expected the leg seen in at least 2 poses, got {}", leg,
                               axes.size()));
  std::vector<size_t> used(axes.size());
  for (size_t k = 0; k < axes.size(); ++k) used[k] = k;
  JointCentreFit fit;
  fit.leg = leg;
  auto residuals = [&](const Vec3& A, const std::vector<size_t>& which, std::vector<double>* d, std::vector<double>* var) {
    d->clear();
    var->clear();
    for (size_t k : which) {
      const AxisMeasurement& m = axes[k];
      d->push_back(m.u.cross(A - m.M).norm());
      const double t = m.u.dot(A - m.M);
      const Eigen::Matrix3d P = Eigen::Matrix3d::Identity() - m.u * m.u.transpose();
      var->push_back((P * (m.M_covariance + t * t * m.u_covariance) * P).trace());
    }
  };
  std::vector<const AxisMeasurement*> ptrs;
  for (size_t k : used) ptrs.push_back(&axes[k]);
  Solve s = SolveCentre(ptrs, leg);
  std::vector<double> d, var;
  residuals(s.centre, used, &d, &var);
  const bool have_noise = std::all_of(var.begin(), var.end(), [](double v) { return v > 0.0; });
  if (options.outlier_threshold > 0.0 && used.size() > 3) {
    // Normalised distances; a robust spread (median of a 2-D Rayleigh distance is 1.1774 sigma).
    std::vector<double> r(d.size());
    for (size_t i = 0; i < d.size(); ++i) r[i] = have_noise ? d[i] / std::sqrt(var[i] / 2.0) : d[i];
    std::vector<double> sorted = r;
    std::nth_element(sorted.begin(), sorted.begin() + static_cast<long>(sorted.size() / 2), sorted.end());
    const double robust = sorted[sorted.size() / 2] / 1.1774;
    const double scale = have_noise ? std::max(1.0, robust) : robust;
    std::vector<size_t> kept;
    for (size_t i = 0; i < used.size(); ++i) {
      if (scale > 0.0 && r[i] > options.outlier_threshold * scale)
        fit.outlier_poses.push_back(pose_indices[used[i]]);
      else
        kept.push_back(used[i]);
    }
    if (!fit.outlier_poses.empty() && kept.size() >= 2) {
      used = kept;
      ptrs.clear();
      for (size_t k : used) ptrs.push_back(&axes[k]);
      s = SolveCentre(ptrs, leg);
      residuals(s.centre, used, &d, &var);
    } else {
      fit.outlier_poses.clear();
    }
  }
  fit.centre = s.centre;
  fit.condition = s.condition;
  fit.poses_used = static_cast<int>(used.size());
  fit.distance_m = d;
  double sum_d2 = 0.0, sum_var = 0.0;
  for (size_t i = 0; i < d.size(); ++i) {
    sum_d2 += d[i] * d[i];
    sum_var += var[i];
  }
  const double T = static_cast<double>(d.size());
  fit.rms_m = std::sqrt(sum_d2 / T);
  if (have_noise && sum_var > 0.0) {
    fit.expected_rms_m = std::sqrt(sum_var / T);
    const double dof = std::max(1.0, 2.0 * T - 3.0);
    fit.noise_ratio = std::sqrt(sum_d2 / sum_var * 2.0 * T / dof);
    fit.verdict = fit.noise_ratio <= options.clearance_warn_ratio   ? ClearanceVerdict::kNoClearance
                  : fit.noise_ratio <= options.clearance_fail_ratio ? ClearanceVerdict::kPossibleClearance
                                                                     : ClearanceVerdict::kClearance;
    for (size_t i = 0; i < d.size(); ++i) fit.chi2 += d[i] * d[i] / (0.5 * var[i]);
    fit.dof = std::max(1, 2 * static_cast<int>(d.size()) - 3);
  } else {
    fit.verdict = ClearanceVerdict::kNoiseUnknown;
  }
  return fit;
}

}  // namespace sgcal
