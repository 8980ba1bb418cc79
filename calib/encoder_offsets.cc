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
  for (const OffsetPlacementData& pl : placements) {
    for (int j = 1; j <= 6; ++j) {
      for (int g = j + 1; g <= 6; ++g) {
        const auto& Aj = pl.A_camera[static_cast<size_t>(j - 1)];
        const auto& Ag = pl.A_camera[static_cast<size_t>(g - 1)];
        if (!Aj || !Ag) continue;
        const PoseMeasurement* prev = nullptr;
        for (const PoseMeasurement& pm : pl.poses) {
          const auto& mj = pm.legs[static_cast<size_t>(j - 1)];
          const auto& mg = pm.legs[static_cast<size_t>(g - 1)];
          if (!mj || !mg) continue;
          if (prev) {
            const AxisMeasurement& pj = *prev->legs[static_cast<size_t>(j - 1)];
            const AxisMeasurement& pg = *prev->legs[static_cast<size_t>(g - 1)];
            DistanceChangeResidual::Leg lj{*Aj, pj.u, mj->u, prev->encoder_m[static_cast<size_t>(j - 1)],
                                           pm.encoder_m[static_cast<size_t>(j - 1)]};
            DistanceChangeResidual::Leg lg{*Ag, pg.u, mg->u, prev->encoder_m[static_cast<size_t>(g - 1)],
                                           pm.encoder_m[static_cast<size_t>(g - 1)]};
            ceres::LossFunction* loss = nullptr;
            if (options.loss == "huber") loss = new ceres::HuberLoss(options.loss_scale_m);
            if (options.loss == "cauchy") loss = new ceres::CauchyLoss(options.loss_scale_m);
            problem.AddResidualBlock(DistanceChangeResidual::Create(j, g, lj, lg), loss, q0.data());
            ++residuals;
            constrained.insert(j);
            constrained.insert(g);
          }
          prev = &pm;
        }
      }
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
  // Mean effector distances per placement and pair (eq. 10 with the offsets found).
  for (const OffsetPlacementData& pl : placements) {
    for (int j = 1; j <= 6; ++j) {
      for (int g = j + 1; g <= 6; ++g) {
        const auto& Aj = pl.A_camera[static_cast<size_t>(j - 1)];
        const auto& Ag = pl.A_camera[static_cast<size_t>(g - 1)];
        if (!Aj || !Ag) continue;
        double sum = 0.0;
        int n = 0;
        for (const PoseMeasurement& pm : pl.poses) {
          const auto& mj = pm.legs[static_cast<size_t>(j - 1)];
          const auto& mg = pm.legs[static_cast<size_t>(g - 1)];
          if (!mj || !mg) continue;
          const Vec3 Bj = *Aj + (pm.encoder_m[static_cast<size_t>(j - 1)] + q0[static_cast<size_t>(j - 1)]) * mj->u;
          const Vec3 Bg = *Ag + (pm.encoder_m[static_cast<size_t>(g - 1)] + q0[static_cast<size_t>(g - 1)]) * mg->u;
          sum += (Bj - Bg).norm();
          ++n;
        }
        if (n > 0) out.effector_distances.push_back({j, g, pl.placement, sum / n});
      }
    }
  }
  for (const OffsetPlacementData& pl : placements)
    for (const PoseMeasurement& pm : pl.poses) {
      JointView view;
      for (size_t j = 0; j < 6; ++j)
        if (pl.A_camera[j] && pm.legs[j]) view.push_back({static_cast<int>(j) + 1, *pl.A_camera[j] + (pm.encoder_m[j] + q0[j]) * pm.legs[j]->u});
      if (view.size() >= 3) out.effector_views.push_back(std::move(view));
    }
  s.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  return out;
}

}  // namespace sgcal
