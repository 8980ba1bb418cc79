#include "calib/pose_selection.h"

#include <cmath>
#include <limits>
#include <optional>
#include <tuple>

#include <Eigen/Cholesky>
#include <fmt/format.h>

#include "calib/bundle_adjustment.h"
#include "scenes/errors.h"
#include "scenes/pose_plan.h"
#include "scenes/random.h"

namespace sgcal {
namespace {

constexpr std::uint64_t kCandidateStream = 0x9051'0001;

double GeometricMean(const std::array<double, kNumParameters>& v) {
  double s = 0.0;
  for (double x : v) s += std::log(x);
  return std::exp(s / kNumParameters);
}

// log det of the 30 x 30 Schur complement of F (cameras eliminated); -inf when not positive definite.
double LogDetIndex(const Eigen::MatrixXd& F) {
  const long n = F.rows();
  Eigen::LLT<Eigen::MatrixXd> all(F), cc(F.bottomRightCorner(n - 30, n - 30));
  if (all.info() != Eigen::Success || cc.info() != Eigen::Success) return -std::numeric_limits<double>::infinity();
  const Eigen::MatrixXd La = all.matrixL(), Lc = cc.matrixL();
  return 2.0 * (La.diagonal().array().log().sum() - Lc.diagonal().array().log().sum());
}

// Per pose information of `poses` under the options' noise model, in pose order; nothing for a pose that
// no placement sees or whose observations cannot be weighted (PoseInformation).
std::vector<std::optional<Eigen::MatrixXd>> Informations(const Scene& scene, const std::vector<Iso3>& poses,
                                                         const PoseSelectionOptions& o) {
  const ObservationSet obs = ExactObservations(scene, poses, o.noise);
  const double encoder_sigma_m = std::max(o.noise.encoder_noise_m / std::sqrt(3.0), 1e-8);
  const auto info = PoseInformation(GroupByPose(obs, o.noise.calibration.axis_point, "planned observations"),
                                    scene.platform, encoder_sigma_m);
  std::vector<std::optional<Eigen::MatrixXd>> out(poses.size());
  for (size_t k = 0; k < poses.size(); ++k)
    if (const auto it = info.find(static_cast<int>(k)); it != info.end()) out[k] = it->second;
  return out;
}

}  // namespace

std::string PoseSelectionOptions::Validate() const {
  if (candidates < 10 || candidates > 20000) return fmt::format("candidates: expected 10..20000, got {}", candidates);
  if (count < 1 || count > candidates) return fmt::format("count: expected 1..{} (the candidates), got {}", candidates, count);
  if (exchange_passes < 0 || exchange_passes > 100)
    return fmt::format("exchange passes: expected 0..100, got {}", exchange_passes);
  return noise.Validate();
}

double PoseSelectionResult::GeometricMeanStd() const { return GeometricMean(std_m); }
double PoseSelectionResult::ReferenceGeometricMeanStd() const { return GeometricMean(reference_std_m); }

PoseSelectionResult SelectPoses(const Scene& scene, std::uint64_t seed, const PoseSelectionOptions& o,
                                const std::function<void(int, int)>& progress) {
  if (std::string e = o.Validate(); !e.empty()) throw InputError("plan-poses: " + e);
  const Platform& platform = scene.platform;
  // Candidates: extreme leg lengths in bands of 10 % and 30 % of the stroke, and random poses around home.
  std::vector<Iso3> candidates;
  const int n_extreme = o.candidates / 2, n_wide = o.candidates / 4, n_random = o.candidates - n_extreme - n_wide;
  PosePlan plan;
  plan.workspace = scene.pose_plan.workspace;
  int stream = 0;
  for (auto [kind, band, n] : {std::tuple{PosePlan::Kind::kExtremeLegLengths, 0.1, n_extreme},
                               std::tuple{PosePlan::Kind::kExtremeLegLengths, 0.3, n_wide},
                               std::tuple{PosePlan::Kind::kRandomWorkspace, 0.1, n_random}}) {
    plan.kind = kind;
    plan.band_fraction = band;
    plan.count = n;
    if (kind == PosePlan::Kind::kRandomWorkspace && scene.pose_plan.kind == PosePlan::Kind::kRandomWorkspace) {
      plan.translation_half_range_m = scene.pose_plan.translation_half_range_m;
      plan.rotation_half_range_rad = scene.pose_plan.rotation_half_range_rad;
    }
    if (n > 0)
      for (const Iso3& T : ResolvePosePlan(platform, plan, CounterHash(seed, kCandidateStream, static_cast<std::uint64_t>(stream))))
        candidates.push_back(T);
    ++stream;
  }
  std::vector<Eigen::MatrixXd> info;
  {  // a candidate without information (no placement sees it, or a leg seen end-on) is not a candidate
    std::vector<Iso3> usable;
    auto all = Informations(scene, candidates, o);
    for (size_t c = 0; c < candidates.size(); ++c)
      if (all[c]) {
        usable.push_back(candidates[c]);
        info.push_back(std::move(*all[c]));
      }
    if (static_cast<int>(usable.size()) < o.count)
      throw RunError(fmt::format("plan-poses: {} of {} candidate poses are seen with usable covariances, fewer than "
                                 "the {} asked for",
                                 usable.size(), candidates.size(), o.count));
    candidates.swap(usable);
  }
  const long n = info.front().rows();
  double mean_diag = 0.0;
  for (const Eigen::MatrixXd& I : info) mean_diag += I.diagonal().mean() / static_cast<double>(info.size());
  const Eigen::MatrixXd ridge = 1e-9 * mean_diag * Eigen::MatrixXd::Identity(n, n);

  PoseSelectionResult r;
  r.candidates = static_cast<int>(candidates.size());
  std::vector<int> chosen;
  std::vector<bool> used(candidates.size(), false);
  Eigen::MatrixXd F = ridge;
  const int total_steps = o.count + o.exchange_passes;
  for (int step = 0; step < o.count; ++step) {  // greedy
    int best = -1;
    double best_score = -std::numeric_limits<double>::infinity();
    for (size_t c = 0; c < candidates.size(); ++c) {
      if (used[c]) continue;
      const double score = LogDetIndex(F + info[c]);
      if (score > best_score) best_score = score, best = static_cast<int>(c);
    }
    if (best < 0) throw RunError("plan-poses: no candidate raises the information");
    chosen.push_back(best);
    used[static_cast<size_t>(best)] = true;
    F += info[static_cast<size_t>(best)];
    if (progress) progress(step + 1, total_steps);
  }
  double current = LogDetIndex(F);
  for (int pass = 0; pass < o.exchange_passes; ++pass) {  // Fedorov exchange
    bool improved = false;
    for (size_t i = 0; i < chosen.size(); ++i) {
      const Eigen::MatrixXd without = F - info[static_cast<size_t>(chosen[i])];
      int best = -1;
      double best_score = current;
      for (size_t c = 0; c < candidates.size(); ++c) {
        if (used[c]) continue;
        const double score = LogDetIndex(without + info[c]);
        if (score > best_score + 1e-9 * std::abs(best_score)) best_score = score, best = static_cast<int>(c);
      }
      if (best < 0) continue;
      used[static_cast<size_t>(chosen[i])] = false;
      used[static_cast<size_t>(best)] = true;
      chosen[i] = best;
      F = without + info[static_cast<size_t>(best)];
      current = best_score;
      ++r.exchanges;
      improved = true;
    }
    if (progress && o.count + pass + 1 < total_steps) progress(o.count + pass + 1, total_steps);
    if (!improved) break;
  }
  if (progress) progress(total_steps, total_steps);  // the exchange passes left are not needed
  Eigen::MatrixXd sum = Eigen::MatrixXd::Zero(n, n);
  for (int c : chosen) {
    r.poses.push_back(candidates[static_cast<size_t>(c)]);
    sum += info[static_cast<size_t>(c)];
  }
  const auto std_m = BoundFromInformation(sum, &r.log_det);
  if (!std_m) throw RunError(fmt::format("plan-poses: the {} chosen poses do not determine the 30 parameters", o.count));
  r.std_m = *std_m;

  // The paper's plan of the same size, for comparison.
  PosePlan paper;
  paper.kind = PosePlan::Kind::kExtremeLegLengths;
  paper.count = o.count;
  paper.workspace = scene.pose_plan.workspace;
  Eigen::MatrixXd ref = Eigen::MatrixXd::Zero(n, n);
  const auto ref_info = Informations(scene, ResolvePosePlan(platform, paper, seed), o);
  for (size_t k = 0; k < ref_info.size(); ++k) {
    if (!ref_info[k])
      throw InputError(fmt::format("plan-poses: pose {} of the paper's plan has no usable observation (no placement "
                                   "sees it, or a leg is seen end-on)", k));
    ref += *ref_info[k];
  }
  const auto ref_std = BoundFromInformation(ref, &r.reference_log_det);
  if (ref_std) r.reference_std_m = *ref_std;
  return r;
}

}  // namespace sgcal
