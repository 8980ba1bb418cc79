#include "calib/plate_from_distances.h"

#include <chrono>
#include <cmath>
#include <map>
#include <limits>
#include <set>

#include <Eigen/SVD>
#include <fmt/format.h>

#include "scenes/errors.h"

namespace sgcal {

PerLeg<Vec3> JointsFromPlateParameters(const PlateParameters& p) {
  PerLeg<Vec3> out;
  for (int j = 1; j <= 6; ++j) {
    double v[3];
    PairDistanceResidual::Joint(p.data(), j, v);
    out[static_cast<size_t>(j - 1)] = Vec3(v[0], v[1], v[2]);
  }
  return out;
}

PlateParameters PlateParametersFromJoints(const PerLeg<Vec3>& P) {
  return {P[1].x(), P[1].y(), P[1].z(), P[2].x(), P[3].x(), P[3].y(),
          P[3].z(), P[4].x(), P[4].y(), P[5].x(), P[5].y(), P[5].z()};
}

ceres::CostFunction* PairDistanceResidual::Create(int j, int g, double distance_m) {
  return new ceres::AutoDiffCostFunction<PairDistanceResidual, 1, 12>(new PairDistanceResidual(j, g, distance_m));
}

const char* ToString(RobustLoss loss) {
  switch (loss) {
    case RobustLoss::kHuber: return "huber";
    case RobustLoss::kCauchy: return "cauchy";
    case RobustLoss::kNone: break;
  }
  return "none";
}

std::optional<RobustLoss> ParseRobustLoss(const std::string& name) {
  for (RobustLoss l : {RobustLoss::kNone, RobustLoss::kHuber, RobustLoss::kCauchy})
    if (name == ToString(l)) return l;
  return std::nullopt;
}

ceres::LossFunction* MakeLoss(RobustLoss loss, double scale) {
  if (loss == RobustLoss::kHuber) return new ceres::HuberLoss(scale);
  if (loss == RobustLoss::kCauchy) return new ceres::CauchyLoss(scale);
  return nullptr;
}

ceres::Solver::Options LeastSquaresSolverOptions(int max_iterations) {
  ceres::Solver::Options so;
  so.linear_solver_type = ceres::DENSE_QR;
  so.max_num_iterations = max_iterations;
  so.function_tolerance = 1e-10;
  so.gradient_tolerance = 1e-16;
  so.parameter_tolerance = 1e-10;
  so.num_threads = 1;
  so.logging_type = ceres::SILENT;
  return so;
}

std::string SolverOptions::Validate() const {
  if (!(loss_scale_m > 0.0)) return fmt::format("loss scale: expected > 0 m, got {}", loss_scale_m);
  if (max_iterations < 1) return fmt::format("max iterations: expected >= 1, got {}", max_iterations);
  return "";
}

std::string StepSummary::BriefReport() const {
  return fmt::format("{}: {} residuals, {} parameters, cost {:.3e} -> {:.3e} in {} iterations ({}), RMS {:.2f} um, "
                     "rank {}/{}, condition {:.3g}",
                     name, residuals, parameters, initial_cost, final_cost, iterations, termination, rms_m * 1e6, rank,
                     parameters, condition);
}

std::string StepSummary::FullReport() const {
  std::string s = BriefReport() + "\n";
  if (!std_m.empty()) {
    s += "  standard deviations (um):";
    for (double v : std_m) s += fmt::format(" {:.2f}", v * 1e6);
    s += "\n";
  }
  if (!notes.empty()) s += "  " + notes + "\n";
  for (const std::string& o : outliers) s += "  outlier: " + o + "\n";
  s += fmt::format("  time {:.3f} s\n", seconds);
  return s;
}

void FillRankAndCovariance(ceres::Problem& problem, double* parameters, int n, int residuals, StepSummary* s) {
  ceres::CRSMatrix crs;
  ceres::Problem::EvaluateOptions eo;
  eo.parameter_blocks = {parameters};
  double cost = 0.0;
  std::vector<double> r;
  problem.Evaluate(eo, &cost, &r, nullptr, &crs);
  Eigen::MatrixXd J = Eigen::MatrixXd::Zero(crs.num_rows, crs.num_cols);
  for (int row = 0; row < crs.num_rows; ++row)
    for (int k = crs.rows[static_cast<size_t>(row)]; k < crs.rows[static_cast<size_t>(row) + 1]; ++k)
      J(row, crs.cols[static_cast<size_t>(k)]) = crs.values[static_cast<size_t>(k)];
  double ss = 0.0;
  for (double v : r) ss += v * v;
  s->rms_m = r.empty() ? 0.0 : std::sqrt(ss / static_cast<double>(r.size()));
  Eigen::JacobiSVD<Eigen::MatrixXd> svd(J, Eigen::ComputeThinV);
  const Eigen::VectorXd sv = svd.singularValues();
  const double tol = sv.size() ? sv(0) * 1e-10 * std::max(J.rows(), J.cols()) : 0.0;
  s->rank = 0;
  for (int i = 0; i < sv.size(); ++i)
    if (sv(i) > tol) ++s->rank;
  s->condition = (sv.size() && sv(sv.size() - 1) > 0.0) ? sv(0) / sv(sv.size() - 1)
                                                        : std::numeric_limits<double>::infinity();
  s->std_m.clear();
  if (s->rank == n && residuals > n) {
    // Covariance sigma^2 (J^T J)^-1 with sigma^2 from the residuals (dof = m - n).
    const double sigma2 = ss / static_cast<double>(residuals - n);
    const Eigen::MatrixXd V = svd.matrixV();
    Eigen::MatrixXd cov = V * sv.cwiseInverse().cwiseAbs2().asDiagonal() * V.transpose() * sigma2;
    for (int i = 0; i < n; ++i) s->std_m.push_back(std::sqrt(cov(i, i)));
  }
}

PerLeg<Vec3> PlateFromDistances(const std::vector<PairDistance>& distances, const PerLeg<Vec3>& initial,
                                const SolverOptions& options, const std::string& plate_name, StepSummary* summary,
                                const std::vector<JointView>& views) {
  const auto t0 = std::chrono::steady_clock::now();
  if (const std::string e = options.Validate(); !e.empty()) throw InputError("solver options: " + e);
  // Identifiability (eq. 8, and every joint seen at least once).
  std::set<int> joints;
  for (const PairDistance& d : distances) {
    SGCAL_CHECK(d.j >= 1 && d.j < d.g && d.g <= 6, "pair (j, g) with 1 <= j < g <= 6");
    if (!std::isfinite(d.distance_m) || d.distance_m <= 0.0)
      throw InputError(fmt::format("{} (eq. 9): distance between joints {} and {} from placement {}: expected a "
                                   "positive finite value, got {}",
                                   plate_name, d.j, d.g, d.placement, d.distance_m));
    joints.insert(d.j);
    joints.insert(d.g);
  }
  if (distances.size() < 12)
    throw InputError(fmt::format("{} (eq. 8): expected at least 12 distance equations for the 12 parameters, got {} "
                                 "(sum over placements of m(m-1)/2 with m the legs each one sees)",
                                 plate_name, distances.size()));
  std::string missing;
  for (int j = 1; j <= 6; ++j)
    if (!joints.count(j)) missing += (missing.empty() ? "" : ", ") + std::to_string(j);
  if (!missing.empty())
    throw InputError(fmt::format("{} (section 3.2.2): every joint must be observed at least once; "
                                 "no distance involves joint(s) {}",
                                 plate_name, missing));
  std::set<std::pair<int, int>> pairs;
  for (const PairDistance& d : distances) pairs.insert({d.j, d.g});
  if (pairs.size() < 12)
    throw InputError(fmt::format("{} (eq. 8): the equations cover {} distinct pairs of joints; at least 12 are needed "
                                 "to fix the 12 parameters",
                                 plate_name, pairs.size()));

  const ceres::Solver::Options so = LeastSquaresSolverOptions(options.max_iterations);
  auto build = [&](ceres::Problem& problem, double* p) {
    for (const PairDistance& d : distances) {
      ceres::LossFunction* loss = MakeLoss(options.loss, options.loss_scale_m);
      problem.AddResidualBlock(PairDistanceResidual::Create(d.j, d.g, d.distance_m), loss, p);
    }
  };
  // Multi-start over the sign patterns of (z2, z4, z6).
  const PlateParameters p_initial = PlateParametersFromJoints(initial);
  PlateParameters p = p_initial;
  ceres::Solver::Summary cs;
  double best_cost = std::numeric_limits<double>::infinity();
  int best_pattern = 0;
  for (int pattern = 0; pattern < 8; ++pattern) {
    PlateParameters q = p_initial;
    if (pattern & 1) q[2] = -q[2];
    if (pattern & 2) q[6] = -q[6];
    if (pattern & 4) q[11] = -q[11];
    ceres::Problem problem;
    build(problem, q.data());
    ceres::Solver::Summary qs;
    ceres::Solve(so, &problem, &qs);
    // Prefer the unflipped start on (near) ties.
    if (qs.final_cost < best_cost * (1.0 - 1e-9) - 1e-30) {
      best_cost = qs.final_cost;
      best_pattern = pattern;
      p = q;
      cs = qs;
    }
  }
  // The mirror ambiguity.
  PlateParameters mirror = p;
  mirror[2] = -mirror[2];
  mirror[6] = -mirror[6];
  mirror[11] = -mirror[11];
  std::string notes = fmt::format("8 starts (sign patterns of z2, z4, z6), best from pattern {}", best_pattern);
  if (!views.empty()) {
    const double rms = ProperRigidFitRms(JointsFromPlateParameters(p), views);
    const double rms_mirror = ProperRigidFitRms(JointsFromPlateParameters(mirror), views);
    if (rms_mirror < rms) std::swap(p, mirror);
    notes += fmt::format("; handedness from {} rigid views: proper-rotation fit RMS {:.2f} um, mirror {:.2f} um",
                         views.size(), std::min(rms, rms_mirror) * 1e6, std::max(rms, rms_mirror) * 1e6);
  } else {
    double d = 0.0, dm = 0.0;
    for (size_t i = 0; i < 12; ++i) {
      d += (p[i] - p_initial[i]) * (p[i] - p_initial[i]);
      dm += (mirror[i] - p_initial[i]) * (mirror[i] - p_initial[i]);
    }
    if (dm < d) std::swap(p, mirror);
    notes += "; handedness: the side nearer the a priori plate";
  }
  ceres::Problem problem;
  build(problem, p.data());
  StepSummary s;
  s.name = plate_name;
  s.parameters = 12;
  s.residuals = static_cast<int>(distances.size());
  s.initial_cost = cs.initial_cost;
  s.final_cost = cs.final_cost;
  s.iterations = static_cast<int>(cs.iterations.size()) - 1;
  s.converged = cs.termination_type == ceres::CONVERGENCE;
  s.termination = ceres::TerminationTypeToString(cs.termination_type);
  s.notes = notes;
  FillRankAndCovariance(problem, p.data(), 12, s.residuals, &s);
  // Report equations far beyond the others (robust spread of the residuals).
  std::vector<double> res;
  const PerLeg<Vec3> P = JointsFromPlateParameters(p);
  for (const PairDistance& d : distances) {
    res.push_back(d.distance_m - (P[static_cast<size_t>(d.j - 1)] - P[static_cast<size_t>(d.g - 1)]).norm());
  }
  std::vector<double> absr;
  for (double v : res) absr.push_back(std::abs(v));
  std::vector<double> sorted = absr;
  std::nth_element(sorted.begin(), sorted.begin() + static_cast<long>(sorted.size() / 2), sorted.end());
  const double mad = sorted[sorted.size() / 2] * 1.4826;
  for (size_t i = 0; i < res.size(); ++i)
    if (mad > 0.0 && absr[i] > 8.0 * mad && absr[i] > 1e-9)
      s.outliers.push_back(fmt::format("distance of joints {} and {} from placement {}: residual {:.1f} um ({:.0f} x the robust spread)",
                                       distances[i].j, distances[i].g, distances[i].placement, res[i] * 1e6,
                                       absr[i] / mad));
  s.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  if (cs.termination_type == ceres::NO_CONVERGENCE) {
    // A nearly planar plate whose measured distances are best met by the
    // planar configuration: the cost is quartic in z there and
    // Levenberg-Marquardt creeps. Accept when the last 20 % of the iterations
    // no longer changed the cost, and say so.
    const auto& it = cs.iterations;
    const size_t back = std::max<size_t>(1, it.size() / 5);
    const double c_old = it.size() > back ? it[it.size() - 1 - back].cost : cs.initial_cost;
    if (c_old - cs.final_cost <= 5e-2 * c_old + 1e-30) {
      s.converged = true;
      s.notes += "; stalled in a flat valley (cost change < 5 % over the last 20 % of the iterations): the plate is nearly "
                 "planar and z2, z4, z6 are fixed by the distances only to second order";
    }
  }
  if (summary) *summary = s;
  if (!s.converged)
    throw RunError(fmt::format("{} (eq. 9) did not converge in {} iterations ({}; cost {:.3e}); check the observations",
                               plate_name, options.max_iterations, cs.message, cs.final_cost));
  return JointsFromPlateParameters(p);
}

double ProperRigidFitRms(const PerLeg<Vec3>& plate, const std::vector<JointView>& views) {
  double total = 0.0;
  int n_views = 0;
  for (const JointView& view : views) {
    if (view.size() < 3) continue;
    std::vector<Vec3> src, dst;
    for (const auto& [j, P] : view) {
      src.push_back(plate[static_cast<size_t>(j - 1)]);
      dst.push_back(P);
    }
    const Iso3 T = BestRigidMotion(src, dst);
    double ss = 0.0;
    for (size_t i = 0; i < src.size(); ++i) ss += (T * src[i] - dst[i]).squaredNorm();
    total += std::sqrt(ss / static_cast<double>(view.size()));
    ++n_views;
  }
  return n_views ? total / n_views : 0.0;
}

}  // namespace sgcal
