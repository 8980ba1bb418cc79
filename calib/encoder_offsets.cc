#include "calib/encoder_offsets.h"

#include <chrono>
#include <cmath>
#include <set>

#include <fmt/format.h>

#include "scenes/errors.h"

namespace sgcal {

ceres::CostFunction* DistanceChangeResidual::Create(int j, int g, const Leg& lj, const Leg& lg) {
  return new ceres::AutoDiffCostFunction<DistanceChangeResidual, 1, 6>(new DistanceChangeResidual(j, g, lj, lg));
}

OffsetsResult SolveEncoderOffsets(const std::vector<OffsetPlacementData>& placements, const PerLeg<double>& q0_initial,
                                  const SolverOptions& options) {
  const auto t0 = std::chrono::steady_clock::now();
  if (const std::string e = options.Validate(); !e.empty()) throw InputError("solver options: " + e);
  OffsetsResult out;
  std::array<double, 6> q0{};
  for (size_t j = 0; j < 6; ++j) q0[j] = q0_initial[j];
  ceres::Problem problem;
  std::set<int> constrained;
  int residuals = 0;
  // Every (placement, pair of legs of Q_alpha) with the poses at which both were measured.
  struct PairSeries {
    const OffsetPlacementData* pl;
    int j, g;
    std::vector<const PoseMeasurement*> poses;
  };
  std::vector<PairSeries> series;
  for (const OffsetPlacementData& pl : placements)
    for (int j = 1; j <= 6; ++j)
      for (int g = j + 1; g <= 6; ++g) {
        if (!pl.A_camera[static_cast<size_t>(j - 1)] || !pl.A_camera[static_cast<size_t>(g - 1)]) continue;
        PairSeries ps{&pl, j, g, {}};
        for (const PoseMeasurement& pm : pl.poses)
          if (pm.legs[static_cast<size_t>(j - 1)] && pm.legs[static_cast<size_t>(g - 1)]) ps.poses.push_back(&pm);
        series.push_back(std::move(ps));
      }
  for (const PairSeries& ps : series) {
    const size_t j = static_cast<size_t>(ps.j - 1), g = static_cast<size_t>(ps.g - 1);
    for (size_t k = 1; k < ps.poses.size(); ++k) {
      const PoseMeasurement &prev = *ps.poses[k - 1], &pm = *ps.poses[k];
      const DistanceChangeResidual::Leg lj{*ps.pl->A_camera[j], prev.legs[j]->u, pm.legs[j]->u, prev.encoder_m[j],
                                           pm.encoder_m[j]};
      const DistanceChangeResidual::Leg lg{*ps.pl->A_camera[g], prev.legs[g]->u, pm.legs[g]->u, prev.encoder_m[g],
                                           pm.encoder_m[g]};
      ceres::LossFunction* loss = MakeLoss(options.loss, options.loss_scale_m);
      problem.AddResidualBlock(DistanceChangeResidual::Create(ps.j, ps.g, lj, lg), loss, q0.data());
      ++residuals;
      constrained.insert(ps.j);
      constrained.insert(ps.g);
    }
  }
  std::string missing;
  for (int j = 1; j <= 6; ++j)
    if (!constrained.count(j)) missing += (missing.empty() ? "" : ", ") + std::to_string(j);
  if (!missing.empty())
    throw InputError(fmt::format("encoder offsets (eq. 11): leg(s) {} never seen together with another leg at two "
                                 "poses from one placement, so their offset is not constrained",
                                 missing));
  if (residuals < 6)
    throw InputError(fmt::format("encoder offsets (eq. 11): expected at least 6 distance-change equations for the 6 "
                                 "offsets, got {}",
                                 residuals));
  const ceres::Solver::Options so = LeastSquaresSolverOptions(options.max_iterations);
  ceres::Solver::Summary cs;
  ceres::Solve(so, &problem, &cs);
  StepSummary& s = out.summary;
  s.name = "encoder offsets (eq. 11)";
  s.parameters = 6;
  s.residuals = residuals;
  s.initial_cost = cs.initial_cost;
  s.final_cost = cs.final_cost;
  s.iterations = static_cast<int>(cs.iterations.size()) - 1;
  s.converged = cs.termination_type == ceres::CONVERGENCE;
  s.termination = ceres::TerminationTypeToString(cs.termination_type);
  FillRankAndCovariance(problem, q0.data(), 6, residuals, &s);
  if (!s.converged)
    throw RunError(fmt::format("encoder offsets (eq. 11) did not converge: {} (cost {:.3e})", cs.message, cs.final_cost));
  if (s.rank < 6)
    throw RunError(fmt::format("encoder offsets (eq. 11): the problem has rank {} < 6 (condition {:.3g}); the poses "
                               "do not move the legs enough to separate the offsets",
                               s.rank, s.condition));
  for (size_t j = 0; j < 6; ++j) out.q0_m[j] = q0[j];
  // Eq. 10 with the offsets found: B_jk in the camera frame of its placement.
  auto B = [&](const OffsetPlacementData& pl, const PoseMeasurement& pm, size_t j) {
    return Vec3(*pl.A_camera[j] + (pm.encoder_m[j] + q0[j]) * pm.legs[j]->u);
  };
  // Mean |B_j - B_g| per placement and pair, for the effector plate (eq. 7-9).
  for (const PairSeries& ps : series) {
    if (ps.poses.empty()) continue;
    double sum = 0.0;
    for (const PoseMeasurement* pm : ps.poses)
      sum += (B(*ps.pl, *pm, static_cast<size_t>(ps.j - 1)) - B(*ps.pl, *pm, static_cast<size_t>(ps.g - 1))).norm();
    out.effector_distances.push_back({ps.j, ps.g, ps.pl->placement, sum / static_cast<double>(ps.poses.size())});
  }
  for (const OffsetPlacementData& pl : placements)
    for (const PoseMeasurement& pm : pl.poses) {
      JointView view;
      for (size_t j = 0; j < 6; ++j)
        if (pl.A_camera[j] && pm.legs[j]) view.push_back({static_cast<int>(j) + 1, B(pl, pm, j)});
      if (view.size() >= 3) out.effector_views.push_back(std::move(view));
    }
  s.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  return out;
}

}  // namespace sgcal
