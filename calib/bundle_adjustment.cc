#include "calib/bundle_adjustment.h"

#include <chrono>
#include <cmath>
#include <limits>
#include <map>
#include <set>

#include <Eigen/Cholesky>
#include <Eigen/Eigenvalues>
#include <Eigen/SVD>
#include <ceres/rotation.h>
#include <fmt/format.h>

#include "scenes/errors.h"
#include "scenes/kinematics.h"

namespace sgcal {
namespace {

// Eq. 5 for the camera-frame point x = rotated + t: h.x - eps R, with the
// outline bias b = systematic[0] moving the plane b|x| towards the axis and the
// radius correction dR = systematic[1] moving it dR away from it.
template <typename T>
T PlaneResidual(const Vec3& h, const T* rotated, const T* t, double eps_R, const T* systematic) {
  T dot = T(0.0), d2 = T(0.0);
  for (int i = 0; i < 3; ++i) {
    const T x = rotated[i] + t[i];
    dot += h[i] * x;
    d2 += x * x;
  }
  const T eps = T(eps_R > 0 ? 1.0 : -1.0);
  return dot - eps_R - eps * systematic[1] + eps * systematic[0] * sqrt(d2);
}

}  // namespace

template <typename T>
bool PlaneOnBaseJointResidual::operator()(const T* plate, const T* camera, const T* systematic, T* r) const {
  T a[3], ac[3];
  PairDistanceResidual::Joint(plate, joint_, a);
  ceres::AngleAxisRotatePoint(camera, a, ac);
  r[0] = PlaneResidual(h_, ac, camera + 3, eps_R_, systematic) * w_;
  return true;
}

template <typename T>
bool PlaneOnEffectorJointResidual::operator()(const T* plate, const T* camera, const T* effector,
                                              const T* systematic, T* r) const {
  T b[3], bb[3], bc[3];
  PairDistanceResidual::Joint(plate, joint_, b);
  ceres::AngleAxisRotatePoint(effector, b, bb);
  for (int i = 0; i < 3; ++i) bb[i] += effector[3 + i];
  ceres::AngleAxisRotatePoint(camera, bb, bc);
  r[0] = PlaneResidual(h_, bc, camera + 3, eps_R_, systematic) * w_;
  return true;
}

template <typename T>
bool LegLengthResidual::operator()(const T* base_plate, const T* effector_plate, const T* q0, const T* effector,
                                   T* r) const {
  T a[3], b[3], bb[3];
  PairDistanceResidual::Joint(base_plate, joint_, a);
  PairDistanceResidual::Joint(effector_plate, joint_, b);
  ceres::AngleAxisRotatePoint(effector, b, bb);
  T d2 = T(0.0);
  for (int i = 0; i < 3; ++i) {
    const T d = bb[i] + effector[3 + i] - a[i];
    d2 += d * d;
  }
  r[0] = (sqrt(d2) - (T(q_) + q0[joint_ - 1])) * w_;
  return true;
}

template <typename T>
bool LegPlanesResidual::operator()(const T* base_plate, const T* effector_plate, const T* camera, const T* effector,
                                   const T* systematic, T* r) const {
  T a[3], ac[3], b[3], bb[3], bc[3];
  PairDistanceResidual::Joint(base_plate, joint_, a);
  ceres::AngleAxisRotatePoint(camera, a, ac);
  PairDistanceResidual::Joint(effector_plate, joint_, b);
  ceres::AngleAxisRotatePoint(effector, b, bb);
  for (int i = 0; i < 3; ++i) bb[i] += effector[3 + i];
  ceres::AngleAxisRotatePoint(camera, bb, bc);
  const T raw[4] = {PlaneResidual(h_[0], ac, camera + 3, R_, systematic), PlaneResidual(h_[0], bc, camera + 3, R_, systematic),
                    PlaneResidual(h_[1], ac, camera + 3, -R_, systematic), PlaneResidual(h_[1], bc, camera + 3, -R_, systematic)};
  for (int i = 0; i < 4; ++i) {
    r[i] = T(0.0);
    for (int k = 0; k < 4; ++k) r[i] += W_(i, k) * raw[k];
  }
  return true;
}

// The double forms, for residual evaluation outside Ceres (and the tests).
template bool PlaneOnBaseJointResidual::operator()<double>(const double*, const double*, const double*, double*) const;
template bool PlaneOnEffectorJointResidual::operator()<double>(const double*, const double*, const double*, const double*,
                                                               double*) const;

ceres::CostFunction* LegPlanesResidual::Create(int joint, const std::array<Vec3, 2>& h, double R, const Eigen::Matrix4d& W) {
  return new ceres::AutoDiffCostFunction<LegPlanesResidual, 4, 12, 12, 6, 6, 2>(new LegPlanesResidual(joint, h, R, W));
}

ceres::CostFunction* PlaneOnBaseJointResidual::Create(int joint, const Vec3& h, double eps_R, double inv_sigma) {
  return new ceres::AutoDiffCostFunction<PlaneOnBaseJointResidual, 1, 12, 6, 2>(
      new PlaneOnBaseJointResidual(joint, h, eps_R, inv_sigma));
}
ceres::CostFunction* PlaneOnEffectorJointResidual::Create(int joint, const Vec3& h, double eps_R, double inv_sigma) {
  return new ceres::AutoDiffCostFunction<PlaneOnEffectorJointResidual, 1, 12, 6, 6, 2>(
      new PlaneOnEffectorJointResidual(joint, h, eps_R, inv_sigma));
}
ceres::CostFunction* LegLengthResidual::Create(int joint, double q, double inv_sigma) {
  return new ceres::AutoDiffCostFunction<LegLengthResidual, 1, 12, 12, 6, 6>(new LegLengthResidual(joint, q, inv_sigma));
}

const char* ToString(PlaneWeighting w) {
  switch (w) {
    case PlaneWeighting::kAuto: return "auto";
    case PlaneWeighting::kCovariance: return "covariance";
    case PlaneWeighting::kIsotropic: return "isotropic";
  }
  return "?";
}

std::optional<PlaneWeighting> ParsePlaneWeighting(const std::string& name) {
  for (PlaneWeighting w : {PlaneWeighting::kAuto, PlaneWeighting::kCovariance, PlaneWeighting::kIsotropic})
    if (name == ToString(w)) return w;
  return std::nullopt;
}

std::string BundleAdjustmentOptions::Validate() const {
  if (!(encoder_sigma_m > 0.0)) return fmt::format("encoder sigma: expected > 0 m, got {}", encoder_sigma_m);
  if (max_iterations < 1) return fmt::format("max iterations: expected >= 1, got {}", max_iterations);
  if (!(loss_scale > 0.0)) return fmt::format("loss scale: expected > 0, got {}", loss_scale);
  return "";
}

std::string PlacementLeftOut::Describe() const {
  return fmt::format("placement {} ({}) left out: it sees {} legs over enough poses, at least 3 place its camera",
                     placement, camera, legs);
}

std::string BundleAdjustmentSummary::BriefReport() const {
  std::string left_out;
  for (const PlacementLeftOut& p : placements_left_out) left_out += " (" + p.Describe() + ")";
  return fmt::format("method ml: {} placements{}, {} poses, {} plane and {} length residuals; plane RMS {:.2f} um, length "
                     "RMS {:.2f} um; outline bias {:.3g} urad, radius correction {:.2f} um; cost {:.3e} -> {:.3e} in {} iterations ({}), rank {}/{}",
                     placements, left_out, poses, plane_residuals, length_residuals, plane_rms_m * 1e6, length_rms_m * 1e6,
                     outline_bias_rad * 1e6, radius_correction_m * 1e6, solve.initial_cost, solve.final_cost, solve.iterations, solve.termination,
                     solve.rank, solve.parameters);
}

namespace {

using Pose6 = std::array<double, 6>;  // angle-axis, translation

Pose6 ToPose6(const Iso3& T) {
  Pose6 p{};
  const Eigen::Matrix3d R = T.linear();
  ceres::RotationMatrixToAngleAxis(ceres::ColumnMajorAdapter3x3(R.data()), p.data());
  for (int i = 0; i < 3; ++i) p[static_cast<size_t>(3 + i)] = T.translation()[i];
  return p;
}

// The unknowns of the ml problem besides the 30 parameters' plates and
// offsets, and the mean readings per pose they explain.
struct MlState {
  double R = 0.0;                          // leg radius
  PlateParameters base{}, eff{};
  std::array<double, 6> q0{};
  std::vector<Pose6> cameras;              // T_camera_base per placement
  std::map<int, Pose6> effectors;          // T_base_effector per pose index
  std::map<int, PerLeg<double>> mean_q;    // mean encoder readings per pose index
  std::map<int, int> readings;             // how many readings each mean is of
  std::array<double, 2> systematic{};      // outline bias b (rad) and radius correction dR (m), held unless estimated
};

// One placement's plane-based joint centres (h1.A = +R, h2.A = -R over the
// poses, in the camera frame) beside the a priori A_j of the same legs: the
// pairs that register the camera onto the base.
struct JointCentrePairs {
  std::vector<Vec3> A_in_base, A_in_camera;
};

JointCentrePairs PlaneJointCentres(const PlacementMeasurements& pm, const PerLeg<Vec3>& A_id, double R) {
  JointCentrePairs out;
  for (int j = 1; j <= 6; ++j) {
    std::vector<Eigen::RowVector3d> rows;
    std::vector<double> rhs;
    for (const PoseMeasurement& p : pm.poses)
      if (const auto& m = p.legs[static_cast<size_t>(j - 1)]) {
        if (!m->has_h)
          throw InputError(fmt::format("method ml: placement {} pose {} leg {}: the observations carry no outline "
                                       "normals h_camera (needed on the outlines themselves)",
                                       pm.placement, p.pose_index, j));
        rows.push_back(m->h[0].transpose());
        rhs.push_back(R);
        rows.push_back(m->h[1].transpose());
        rhs.push_back(-R);
      }
    if (rows.size() < 4) continue;
    Eigen::MatrixXd H(static_cast<long>(rows.size()), 3);
    Eigen::VectorXd b(static_cast<long>(rows.size()));
    for (size_t i = 0; i < rows.size(); ++i) H.row(static_cast<long>(i)) = rows[i], b(static_cast<long>(i)) = rhs[i];
    Eigen::JacobiSVD<Eigen::MatrixXd> svd(H, Eigen::ComputeThinU | Eigen::ComputeThinV);
    if (!(svd.singularValues()(2) > 1e-9 * svd.singularValues()(0))) continue;
    out.A_in_base.push_back(A_id[static_cast<size_t>(j - 1)]);
    out.A_in_camera.push_back(svd.solve(b));
  }
  return out;
}

std::string TooFewLegsMessage(const PlacementMeasurements& pm, size_t legs) {
  return fmt::format("method ml: placement {} ({}) sees {} legs over enough poses; at least 3 are needed to place the "
                     "camera",
                     pm.placement, pm.camera, legs);
}

// A placement's camera pose from its plane-based joint centres registered onto the a priori base;
// nothing when fewer than 3 legs give a centre (how many do in *legs).
std::optional<Pose6> PlaceCamera(const PlacementMeasurements& pm, const PerLeg<Vec3>& A_id, double R, size_t* legs) {
  const JointCentrePairs pairs = PlaneJointCentres(pm, A_id, R);
  *legs = pairs.A_in_base.size();
  if (*legs < 3) return std::nullopt;
  return ToPose6(BestRigidMotion(pairs.A_in_base, pairs.A_in_camera));
}

// Effector poses, one per platform pose, from the mean readings by FK of the a priori model.
void InitialEffectorPoses(const std::vector<PlacementMeasurements>& measurements, const IdentificationParameters& initial,
                          const Platform& a_priori, MlState* st) {
  std::map<int, std::pair<PerLeg<double>, int>> readings;
  for (const PlacementMeasurements& pm : measurements)
    for (const PoseMeasurement& p : pm.poses) {
      auto& [q, n] = readings[p.pose_index];
      for (size_t j = 0; j < 6; ++j) q[j] += p.encoder_m[j];
      ++n;
    }
  const Platform model = PlatformFromParameters(initial, a_priori, IdentificationFrames{});
  ForwardKinematicsOptions fk;
  fk.check_stroke = false;
  fk.check_joint_limits = false;
  for (auto& [k, qn] : readings) {
    PerLeg<double> q = qn.first;
    for (double& v : q) v /= qn.second;
    st->mean_q[k] = q;
    st->readings[k] = qn.second;
    Iso3 T = model.T_base_effector_home();
    ForwardKinematics(model, q, model.T_base_effector_home(), fk, &T);
    st->effectors[k] = ToPose6(T);
  }
}

// Chi-square median with 4 degrees of freedom: the variance factor's robust reference.
constexpr double kChi2Median4 = 3.356694;

// W = L^-1 with L L^T = G Cov(h) G^T, the covariance of one leg observation's
// four plane residuals at the state's joints; nothing when it is not positive definite.
std::optional<Eigen::Matrix4d> WhiteningMatrix(const AxisMeasurement& m, int joint, const Pose6& camera,
                                               const Pose6& effector, const MlState& st) {
  double a[3], ac[3], b[3], bb[3], bc[3];
  PairDistanceResidual::Joint(st.base.data(), joint, a);
  ceres::AngleAxisRotatePoint(camera.data(), a, ac);
  PairDistanceResidual::Joint(st.eff.data(), joint, b);
  ceres::AngleAxisRotatePoint(effector.data(), b, bb);
  for (int i = 0; i < 3; ++i) bb[i] += effector[static_cast<size_t>(3 + i)];
  ceres::AngleAxisRotatePoint(camera.data(), bb, bc);
  Vec3 A, B;
  for (int i = 0; i < 3; ++i) A[i] = ac[i] + camera[static_cast<size_t>(3 + i)], B[i] = bc[i] + camera[static_cast<size_t>(3 + i)];
  Eigen::Matrix<double, 4, 6> G = Eigen::Matrix<double, 4, 6>::Zero();
  G.block<1, 3>(0, 0) = A.transpose();
  G.block<1, 3>(1, 0) = B.transpose();
  G.block<1, 3>(2, 3) = A.transpose();
  G.block<1, 3>(3, 3) = B.transpose();
  const Eigen::Matrix4d C = G * m.h_covariance * G.transpose();
  Eigen::LLT<Eigen::Matrix4d> llt(C);
  if (llt.info() != Eigen::Success) return std::nullopt;
  const Eigen::Matrix4d W = llt.matrixL().solve(Eigen::Matrix4d::Identity());
  if (!W.allFinite()) return std::nullopt;
  // Near-singular covariances (the four residuals carry only the line's 4 dof; C is rank 4 unless the
  // joints coincide) would give absurd weights: refuse a condition worse than 1e12.
  Eigen::SelfAdjointEigenSolver<Eigen::Matrix4d> eig(C);
  if (!(eig.eigenvalues()(0) > 1e-12 * eig.eigenvalues()(3))) return std::nullopt;
  return W;
}

// Both outline planes of every leg observation (each through the base and
// the effector joint centre, eq. 5), whitened per observation where it has a
// covariance (weights at the state on entry), and every pose's six leg lengths.
void AddResiduals(const std::vector<PlacementMeasurements>& measurements, const BundleAdjustmentOptions& o,
                  double sigma_plane, double s0, MlState& st, ceres::Problem& problem, BundleAdjustmentSummary* s,
                  std::vector<std::pair<ceres::CostFunction*, std::vector<double*>>>* whitened, int only_pose = -1) {
  s->plane_residuals = s->length_residuals = s->whitened_observations = 0;
  whitened->clear();
  for (size_t c = 0; c < measurements.size(); ++c)
    for (const PoseMeasurement& p : measurements[c].poses)
      for (int j = 1; j <= 6; ++j)
        if (const auto& m = p.legs[static_cast<size_t>(j - 1)]; m && (only_pose < 0 || p.pose_index == only_pose)) {
          Pose6& effector = st.effectors[p.pose_index];
          const bool whiten = o.weighting == PlaneWeighting::kCovariance ||
                              (o.weighting == PlaneWeighting::kAuto && !m->from_detector);
          if (whiten && m->has_h_covariance)
            if (const auto W = WhiteningMatrix(*m, j, st.cameras[c], effector, st)) {
              ceres::CostFunction* cost = LegPlanesResidual::Create(j, m->h, st.R, *W / s0);
              std::vector<double*> blocks = {st.base.data(), st.eff.data(), st.cameras[c].data(), effector.data(), st.systematic.data()};
              problem.AddResidualBlock(cost, MakeLoss(o.loss, 2.0 * o.loss_scale), blocks);
              whitened->push_back({cost, blocks});
              s->plane_residuals += 4;
              ++s->whitened_observations;
              continue;
            }
          for (int i = 0; i < 2; ++i) {
            const double eps_R = i == 0 ? st.R : -st.R;
            problem.AddResidualBlock(
                PlaneOnBaseJointResidual::Create(j, m->h[static_cast<size_t>(i)], eps_R, 1.0 / sigma_plane),
                MakeLoss(o.loss, o.loss_scale), st.base.data(), st.cameras[c].data(), st.systematic.data());
            problem.AddResidualBlock(
                PlaneOnEffectorJointResidual::Create(j, m->h[static_cast<size_t>(i)], eps_R, 1.0 / sigma_plane),
                MakeLoss(o.loss, o.loss_scale), st.eff.data(), st.cameras[c].data(), effector.data(), st.systematic.data());
            s->plane_residuals += 2;
          }
        }
  for (auto& [k, q] : st.mean_q)
    for (int j = 1; j <= 6 && (only_pose < 0 || k == only_pose); ++j) {
      const double sigma_q = o.encoder_sigma_m / std::sqrt(static_cast<double>(std::max(1, st.readings[k])));
      problem.AddResidualBlock(LegLengthResidual::Create(j, q[static_cast<size_t>(j - 1)], 1.0 / sigma_q),
                               MakeLoss(o.loss, o.loss_scale), st.base.data(), st.eff.data(), st.q0.data(),
                               st.effectors[k].data());
      ++s->length_residuals;
    }
  if (problem.HasParameterBlock(st.systematic.data())) {
    if (!o.estimate_outline_bias && !o.estimate_radius)
      problem.SetParameterBlockConstant(st.systematic.data());
    else if (!o.estimate_outline_bias || !o.estimate_radius)  // hold the one not estimated
      problem.SetManifold(st.systematic.data(), new ceres::SubsetManifold(2, {o.estimate_outline_bias ? 1 : 0}));
  }
}

// The variance factor s0 (relative to the `s0` the whitened blocks were built
// with): sqrt(median |r|^2 / median chi^2_4) over the whitened observations;
// `s0` itself when there are none.
double VarianceFactor(const std::vector<std::pair<ceres::CostFunction*, std::vector<double*>>>& whitened, double s0) {
  std::vector<double> norms;
  for (const auto& [cost, blocks] : whitened) {
    double r[4];
    if (!cost->Evaluate(blocks.data(), r, nullptr)) continue;
    norms.push_back(r[0] * r[0] + r[1] * r[1] + r[2] * r[2] + r[3] * r[3]);
  }
  if (norms.empty()) return s0;
  std::nth_element(norms.begin(), norms.begin() + static_cast<long>(norms.size() / 2), norms.end());
  return s0 * std::sqrt(norms[norms.size() / 2] / kChi2Median4);
}

// Unweighted residual RMS per kind into s, and the robust (MAD) spread of the
// plane residuals, which sets the next pass's weights so that a few bad
// outlines do not.
double MeasureResiduals(const std::vector<PlacementMeasurements>& measurements, MlState& st, BundleAdjustmentSummary* s) {
  double ss_plane = 0.0, ss_len = 0.0;
  std::vector<double> abs_plane;
  for (size_t c = 0; c < measurements.size(); ++c)
    for (const PoseMeasurement& p : measurements[c].poses)
      for (int j = 1; j <= 6; ++j)
        if (const auto& m = p.legs[static_cast<size_t>(j - 1)])
          for (int i = 0; i < 2; ++i) {
            const double eps_R = i == 0 ? st.R : -st.R;
            double r1, r2;
            PlaneOnBaseJointResidual(j, m->h[static_cast<size_t>(i)], eps_R, 1.0)(st.base.data(), st.cameras[c].data(),
                                                                              st.systematic.data(), &r1);
            PlaneOnEffectorJointResidual(j, m->h[static_cast<size_t>(i)], eps_R, 1.0)(
                st.eff.data(), st.cameras[c].data(), st.effectors[p.pose_index].data(), st.systematic.data(), &r2);
            ss_plane += r1 * r1 + r2 * r2;
            abs_plane.push_back(std::abs(r1));
            abs_plane.push_back(std::abs(r2));
          }
  for (auto& [k, q] : st.mean_q)
    for (int j = 1; j <= 6; ++j) {
      double r;
      LegLengthResidual(j, q[static_cast<size_t>(j - 1)], 1.0)(st.base.data(), st.eff.data(), st.q0.data(),
                                                               st.effectors[k].data(), &r);
      ss_len += r * r;
    }
  s->plane_rms_m = std::sqrt(ss_plane / std::max(1, s->plane_residuals));
  s->length_rms_m = std::sqrt(ss_len / std::max(1, s->length_residuals));
  std::nth_element(abs_plane.begin(), abs_plane.begin() + static_cast<long>(abs_plane.size() / 2), abs_plane.end());
  const double mad_sigma = abs_plane.empty() ? s->plane_rms_m : 1.4826 * abs_plane[abs_plane.size() / 2];
  s->plane_mad_sigma_m = mad_sigma;
  return mad_sigma;
}

// Rank, condition and predicted standard deviations of the 30 parameters:
// (J^T J)^-1 of the normalised residuals, computed here with Eigen
// (ceres::Covariance's dense SVD mixes Eigen builds with ours under
// AddressSanitizer).
void FillPredictedStd(ceres::Problem& problem, MlState& st, const BundleAdjustmentOptions& o, BundleAdjustmentSummary* s) {
  StepSummary& step = s->solve;
  std::vector<double*> blocks = {st.base.data(), st.eff.data(), st.q0.data()};
  for (Pose6& c : st.cameras) blocks.push_back(c.data());
  for (auto& [k, e] : st.effectors) blocks.push_back(e.data());
  if (o.estimate_outline_bias || o.estimate_radius) blocks.push_back(st.systematic.data());
  ceres::Problem::EvaluateOptions eo;
  eo.parameter_blocks = blocks;
  eo.apply_loss_function = false;
  ceres::CRSMatrix crs;
  double cost = 0.0;
  if (!problem.Evaluate(eo, &cost, nullptr, nullptr, &crs)) return;
  Eigen::MatrixXd J = Eigen::MatrixXd::Zero(crs.num_rows, crs.num_cols);
  for (int row = 0; row < crs.num_rows; ++row)
    for (int k = crs.rows[static_cast<size_t>(row)]; k < crs.rows[static_cast<size_t>(row) + 1]; ++k)
      J(row, crs.cols[static_cast<size_t>(k)]) = crs.values[static_cast<size_t>(k)];
  // Rank and condition of the equilibrated problem (every column scaled to unit norm), so that they do not
  // depend on the units of the unknowns: a radius correction's column is much larger than a plate
  // coordinate's, and unscaled its legitimate 1e6 condition read as a rank deficiency.
  Eigen::VectorXd scale = J.colwise().norm();
  for (long c = 0; c < scale.size(); ++c) scale(c) = scale(c) > 0.0 ? 1.0 / scale(c) : 1.0;
  const Eigen::MatrixXd Js = J * scale.asDiagonal();
  const Eigen::MatrixXd H = Js.transpose() * Js;
  Eigen::SelfAdjointEigenSolver<Eigen::MatrixXd> eig(H);
  const Eigen::VectorXd ev = eig.eigenvalues();
  const double tol = ev.maxCoeff() * 1e-14;
  int rank = 0;
  for (int i = 0; i < ev.size(); ++i)
    if (ev(i) > tol) ++rank;
  step.rank = rank == ev.size() ? 30 : 30 - (static_cast<int>(ev.size()) - rank);
  step.condition = ev.minCoeff() > 0 ? std::sqrt(ev.maxCoeff() / ev.minCoeff()) : std::numeric_limits<double>::infinity();
  const Eigen::MatrixXd V = eig.eigenvectors();
  if (rank != ev.size()) {
    Eigen::MatrixXd null_vectors = scale.asDiagonal() * V.leftCols(ev.size() - rank);  // in the unknowns' units
    null_vectors.colwise().normalize();
    s->uncertainty = UncertaintyFromNullSpace(null_vectors, step.rank, step.condition);
    return;
  }
  const Eigen::MatrixXd Hinv = scale.asDiagonal() * (V * ev.cwiseInverse().asDiagonal() * V.transpose()) * scale.asDiagonal();
  for (int i = 0; i < 30; ++i) s->std_m[static_cast<size_t>(i)] = std::sqrt(std::max(0.0, Hinv(i, i)));
  s->uncertainty = UncertaintyFromCovariance(Hinv.topLeftCorner(30, 30), step.rank, step.condition);
  for (double v : s->std_m) step.std_m.push_back(v);
}

// The unknowns at `platform`'s plates and offsets, camera poses from the plane-based joint centres,
// effector poses by its forward kinematics: ml's start (the a priori model) and, on exact outlines
// with the truth, the truth itself (the bound's linearisation point).
MlState StartingState(const std::vector<PlacementMeasurements>& measurements, const Platform& platform,
                      std::vector<Pose6> cameras) {
  const IdentificationParameters p = ParametersFromPlatform(platform);
  MlState st;
  st.R = platform.leg().radius_m;
  st.base = PlateParametersFromJoints(p.A_in_base_id());
  st.eff = PlateParametersFromJoints(p.B_in_effector_id());
  for (size_t j = 0; j < 6; ++j) st.q0[j] = p.q0_m()[j];
  st.cameras = std::move(cameras);
  InitialEffectorPoses(measurements, p, platform, &st);
  return st;
}

// The same with every camera placed (InputError naming a placement that cannot be).
MlState StartingState(const std::vector<PlacementMeasurements>& measurements, const Platform& platform) {
  const PerLeg<Vec3> A_id = ParametersFromPlatform(platform).A_in_base_id();
  std::vector<Pose6> cameras;
  for (const PlacementMeasurements& pm : measurements) {
    size_t legs = 0;
    const std::optional<Pose6> camera = PlaceCamera(pm, A_id, platform.leg().radius_m, &legs);
    if (!camera) throw InputError(TooFewLegsMessage(pm, legs));
    cameras.push_back(*camera);
  }
  return StartingState(measurements, platform, std::move(cameras));
}

// The bound's problem: covariance weights as given (variance factor 1), no robust loss.
BundleAdjustmentOptions BoundOptions(double encoder_sigma_m) {
  BundleAdjustmentOptions o;
  o.weighting = PlaneWeighting::kCovariance;
  o.estimate_variance_factor = false;
  o.loss = RobustLoss::kNone;
  o.encoder_sigma_m = encoder_sigma_m;
  return o;
}

}  // namespace

BundleAdjustmentSummary CalibrateBundleAdjustment(const std::vector<PlacementMeasurements>& measurements,
                                                  const Platform& a_priori, const BundleAdjustmentOptions& o) {
  const auto t0 = std::chrono::steady_clock::now();
  if (std::string e = o.Validate(); !e.empty()) throw InputError("ml options: " + e);
  BundleAdjustmentSummary s;
  // A placement whose camera cannot be placed (fewer than 3 legs over enough poses) is left out, and said;
  // the others calibrate (the rank in the summary says whether every parameter is still determined).
  if (measurements.empty()) throw InputError("method ml: no placement has observations");
  const PerLeg<Vec3> A_id = ParametersFromPlatform(a_priori).A_in_base_id();
  std::vector<Pose6> cameras;
  std::vector<size_t> placed;
  for (size_t c = 0; c < measurements.size(); ++c) {
    size_t legs = 0;
    if (const std::optional<Pose6> camera = PlaceCamera(measurements[c], A_id, a_priori.leg().radius_m, &legs)) {
      cameras.push_back(*camera);
      placed.push_back(c);
    } else {
      s.placements_left_out.push_back({measurements[c].placement, measurements[c].camera, static_cast<int>(legs)});
    }
  }
  if (cameras.empty())
    throw InputError(TooFewLegsMessage(measurements.front(), static_cast<size_t>(s.placements_left_out.front().legs)) +
                     (measurements.size() > 1 ? " (and so does every other placement)" : ""));
  std::vector<PlacementMeasurements> subset;  // a copy only when some placement is left out
  if (!s.placements_left_out.empty())
    for (size_t c : placed) subset.push_back(measurements[c]);
  const std::vector<PlacementMeasurements>& kept = s.placements_left_out.empty() ? measurements : subset;
  MlState st = StartingState(kept, a_priori, std::move(cameras));
  s.placements = static_cast<int>(kept.size());
  s.poses = static_cast<int>(st.effectors.size());
  // Three passes: the plane sigma and variance factor of the first are guesses (whitening at the a priori
  // state), the next two use the robust spread of the previous pass's residuals at its solution.
  double sigma_plane = o.fixed_sigma_plane_m > 0.0 ? o.fixed_sigma_plane_m : 20e-6;
  double s0 = o.fixed_variance_factor > 0.0 ? o.fixed_variance_factor : 1.0;
  ceres::Solver::Summary cs;
  std::vector<std::pair<ceres::CostFunction*, std::vector<double*>>> whitened;
  for (int pass = 0; pass < 3; ++pass) {
    ceres::Problem problem;
    AddResiduals(kept, o, sigma_plane, s0, st, problem, &s, &whitened);
    if (o.hold_parameters)
      for (double* block : {st.base.data(), st.eff.data(), st.q0.data()})
        if (problem.HasParameterBlock(block)) problem.SetParameterBlockConstant(block);
    ceres::Solver::Options so;
    so.linear_solver_type = ceres::DENSE_SCHUR;
    so.max_num_iterations = o.max_iterations;
    so.function_tolerance = 1e-12;
    so.parameter_tolerance = 1e-12;
    so.gradient_tolerance = 1e-14;
    so.num_threads = 1;
    so.logging_type = ceres::SILENT;
    ceres::Solve(so, &problem, &cs);
    s.sigma_plane_m = sigma_plane;
    s.variance_factor = s0;
    const double mad_sigma = MeasureResiduals(kept, st, &s);
    s.final_cost = cs.final_cost;
    if (pass < 2) {
      if (!(o.fixed_sigma_plane_m > 0.0)) sigma_plane = std::max(mad_sigma, 1e-9);
      if (o.estimate_variance_factor && !(o.fixed_variance_factor > 0.0)) s0 = std::max(VarianceFactor(whitened, s0), 1e-6);
    }
    if (pass == 2) {
      StepSummary& step = s.solve;
      step.name = "ml (outline planes + leg lengths)";
      step.parameters = 30;
      step.residuals = s.plane_residuals + s.length_residuals;
      step.initial_cost = cs.initial_cost;
      step.final_cost = cs.final_cost;
      step.iterations = static_cast<int>(cs.iterations.size()) - 1;
      step.converged = cs.termination_type == ceres::CONVERGENCE;
      step.termination = ceres::TerminationTypeToString(cs.termination_type);
      step.rms_m = s.plane_rms_m;
      if (!o.hold_parameters) FillPredictedStd(problem, st, o, &s);
    }
    whitened.clear();  // its cost functions belong to this pass's problem
  }
  if (cs.termination_type == ceres::FAILURE || !std::isfinite(cs.final_cost))
    throw RunError(fmt::format("method ml: the solve failed: {}", cs.message));
  for (int i = 0; i < 12; ++i) {
    s.identified[i] = st.base[static_cast<size_t>(i)];
    s.identified[12 + i] = st.eff[static_cast<size_t>(i)];
  }
  for (int j = 0; j < 6; ++j) s.identified[24 + j] = st.q0[static_cast<size_t>(j)];
  s.outline_bias_rad = st.systematic[0];
  s.radius_correction_m = st.systematic[1];
  s.solve.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  return s;
}

BundleAdjustmentSummary CramerRaoBound(const std::vector<PlacementMeasurements>& measurements, const Platform& platform,
                                       double encoder_sigma_m) {
  return CalibrateBundleAdjustment(measurements, platform, BoundOptions(encoder_sigma_m));
}

std::map<int, Eigen::MatrixXd> PoseInformation(const std::vector<PlacementMeasurements>& measurements,
                                               const Platform& platform, double encoder_sigma_m) {
  const BundleAdjustmentOptions o = BoundOptions(encoder_sigma_m);
  MlState st = StartingState(measurements, platform);  // the truth, exactly, on exact outlines
  const int n_theta = 30 + 6 * static_cast<int>(st.cameras.size());
  std::map<int, Eigen::MatrixXd> out;
  for (auto& [k, effector] : st.effectors) {
    ceres::Problem problem;
    BundleAdjustmentSummary s;
    std::vector<std::pair<ceres::CostFunction*, std::vector<double*>>> whitened;
    AddResiduals(measurements, o, 20e-6, 1.0, st, problem, &s, &whitened, k);
    if (s.whitened_observations * 4 != s.plane_residuals) continue;  // an observation without a usable covariance
    // Columns: base 12, effector plate 12, q0 6, every camera 6 (zero where the pose has none), this effector 6.
    std::vector<double*> blocks = {st.base.data(), st.eff.data(), st.q0.data()};
    std::vector<int> offsets = {0, 12, 24};
    for (size_t c = 0; c < st.cameras.size(); ++c)
      if (problem.HasParameterBlock(st.cameras[c].data())) {
        blocks.push_back(st.cameras[c].data());
        offsets.push_back(30 + 6 * static_cast<int>(c));
      }
    blocks.push_back(effector.data());
    offsets.push_back(n_theta);
    ceres::Problem::EvaluateOptions eo;
    eo.parameter_blocks = blocks;
    eo.apply_loss_function = false;
    ceres::CRSMatrix crs;
    double cost = 0.0;
    if (!problem.Evaluate(eo, &cost, nullptr, nullptr, &crs)) throw RunError("pose information: evaluation failed");
    std::vector<int> column(static_cast<size_t>(crs.num_cols));
    for (size_t b = 0, col = 0; b < blocks.size(); ++b)
      for (int i = 0; i < problem.ParameterBlockSize(blocks[b]); ++i) column[col++] = offsets[b] + i;
    Eigen::MatrixXd J = Eigen::MatrixXd::Zero(crs.num_rows, n_theta + 6);
    for (int row = 0; row < crs.num_rows; ++row)
      for (int q = crs.rows[static_cast<size_t>(row)]; q < crs.rows[static_cast<size_t>(row) + 1]; ++q)
        J(row, column[static_cast<size_t>(crs.cols[static_cast<size_t>(q)])]) = crs.values[static_cast<size_t>(q)];
    const Eigen::MatrixXd H = J.transpose() * J;
    const Eigen::MatrixXd Hee = H.bottomRightCorner(6, 6);
    const Eigen::MatrixXd Hte = H.topRightCorner(n_theta, 6);
    Eigen::LDLT<Eigen::MatrixXd> ldlt(Hee);
    out[k] = H.topLeftCorner(n_theta, n_theta) - Hte * ldlt.solve(Hte.transpose());
  }
  return out;
}

std::optional<std::array<double, kNumParameters>> BoundFromInformation(const Eigen::MatrixXd& information,
                                                                       double* log_det) {
  const long n = information.rows();
  const Eigen::MatrixXd Fpp = information.topLeftCorner(30, 30), Fpc = information.topRightCorner(30, n - 30),
                        Fcc = information.bottomRightCorner(n - 30, n - 30);
  Eigen::LDLT<Eigen::MatrixXd> cc(Fcc);
  if (cc.info() != Eigen::Success || !(cc.vectorD().minCoeff() > 0.0)) return std::nullopt;
  const Eigen::MatrixXd F = Fpp - Fpc * cc.solve(Fpc.transpose());
  Eigen::SelfAdjointEigenSolver<Eigen::MatrixXd> eig(F);
  const Eigen::VectorXd ev = eig.eigenvalues();
  if (!(ev(0) > 1e-12 * ev(29))) return std::nullopt;
  if (log_det) *log_det = ev.array().log().sum();
  const Eigen::MatrixXd C = eig.eigenvectors() * ev.cwiseInverse().asDiagonal() * eig.eigenvectors().transpose();
  std::array<double, kNumParameters> std_m{};
  for (int i = 0; i < 30; ++i) std_m[static_cast<size_t>(i)] = std::sqrt(C(i, i));
  return std_m;
}

}  // namespace sgcal
