#include "calib/solution_check.h"

#include <algorithm>
#include <cmath>
#include <limits>

#include <fmt/format.h>

#include "scenes/errors.h"
#include "scenes/kinematics.h"

namespace sgcal {
namespace {

void CheckOffsets(const std::vector<PlacementMeasurements>& measurements, const Platform& a_priori,
                  const IdentificationParameters& identified, const SolutionCheckOptions& o, SolutionCheck* c) {
  const double stroke_m = a_priori.q_max_m() - a_priori.q_min_m();
  const double margin_m = o.offset_margin_of_stroke * stroke_m;
  const PerLeg<double> q0 = identified.q0_m();
  for (int j = 0; j < 6; ++j) {
    const double q0_j = q0[static_cast<size_t>(j)], q0_ap = a_priori.q0_m(j);
    if (!std::isfinite(q0_j)) {
      c->problems.push_back(fmt::format("q0_{}: expected a finite offset, got {}", j + 1, q0_j));
      continue;
    }
    if (std::abs(q0_j - q0_ap) > margin_m)
      c->problems.push_back(fmt::format(
          "q0_{} = {:.2f} mm: {:.2f} mm from the a priori {:.2f} mm, expected within {:.2f} mm (a quarter of the "
          "{:.1f} mm stroke)",
          j + 1, q0_j * 1e3, std::abs(q0_j - q0_ap) * 1e3, q0_ap * 1e3, margin_m * 1e3, stroke_m * 1e3));
    double shortest_reading_m = std::numeric_limits<double>::infinity();
    for (const PlacementMeasurements& p : measurements)
      for (const PoseMeasurement& pose : p.poses)
        shortest_reading_m = std::min(shortest_reading_m, pose.encoder_m[static_cast<size_t>(j)]);
    const double body_m = a_priori.leg().section_end_m;
    if (std::isfinite(shortest_reading_m) && shortest_reading_m + q0_j <= body_m)
      c->problems.push_back(fmt::format(
          "q0_{} = {:.2f} mm: at the observed reading {:.2f} mm leg {} would be {:.2f} mm long, expected longer than "
          "its observed body ({:.2f} mm)",
          j + 1, q0_j * 1e3, shortest_reading_m * 1e3, j + 1, (shortest_reading_m + q0_j) * 1e3, body_m * 1e3));
  }
}

void CheckForwardKinematics(const std::vector<PlacementMeasurements>& measurements, const Platform& a_priori,
                            const IdentificationParameters& identified, SolutionCheck* c) {
  const IdentificationFrames identity;
  std::optional<Platform> reference, model;
  try {
    const Platform relaxed = WithoutLimits(a_priori, identified);
    reference.emplace(PlatformFromParameters(ParametersFromPlatform(a_priori), relaxed, identity));
    model.emplace(PlatformFromParameters(identified, relaxed, identity));
  } catch (const InputError& e) {
    c->problems.push_back(fmt::format("the identified model is not a platform: {}", e.what()));
    return;
  }
  ForwardKinematicsOptions fk;
  fk.check_stroke = false;
  fk.check_joint_limits = false;
  std::string first_failure;
  for (const PlacementMeasurements& p : measurements)
    for (const PoseMeasurement& pose : p.poses) {
      Iso3 T_reference, T_model;
      if (!ForwardKinematics(*reference, pose.encoder_m, reference->T_base_effector_home(), fk, &T_reference).ok())
        continue;
      ++c->poses_checked;
      const ForwardKinematicsSummary s = ForwardKinematics(*model, pose.encoder_m, T_reference, fk, &T_model);
      if (s.ok()) continue;
      if (c->poses_fk_failed++ == 0)
        first_failure = fmt::format("placement {} pose {}: {}", p.placement, pose.pose_index, ToString(s.status));
    }
  if (c->poses_fk_failed > 0)
    c->problems.push_back(fmt::format(
        "forward kinematics of the identified model fails at {} of the {} observed poses (first: {}), expected "
        "to reach every pose the platform was observed at",
        c->poses_fk_failed, c->poses_checked, first_failure));
}

}  // namespace

const char* ToString(SolutionVerdict v) {
  switch (v) {
    case SolutionVerdict::kPlausible: return "plausible";
    case SolutionVerdict::kInconsistent: return "inconsistent";
    case SolutionVerdict::kImplausible: return "implausible";
  }
  return "?";
}

std::string SolutionCheckOptions::Validate() const {
  if (!(offset_margin_of_stroke > 0.0 && offset_margin_of_stroke <= 10.0))
    return fmt::format("offset_margin_of_stroke: expected in (0, 10], got {}", offset_margin_of_stroke);
  return ml.Validate();
}

std::string SolutionCheck::Verdict() const {
  const std::string self =
      consistency ? "self-check " + consistency->Verdict() : "self-check not made: " + consistency_note;
  if (verdict != SolutionVerdict::kImplausible) return fmt::format("{} ({})", ToString(verdict), self);
  std::string s = "implausible: ";
  for (const std::string& p : problems) s += p + "; ";
  return s + self;
}

nlohmann::json SolutionCheck::Json() const {
  nlohmann::json j = {{"verdict", ToString(verdict)},
                      {"problems", problems},
                      {"poses_checked", poses_checked},
                      {"poses_fk_failed", poses_fk_failed}};
  if (consistency)
    j["self_check"] = consistency->Json();
  else
    j["self_check"] = {{"error", consistency_note}};
  return j;
}

SolutionCheck CheckSolution(const std::vector<PlacementMeasurements>& measurements, const Platform& a_priori,
                            const IdentificationParameters& identified,
                            const std::optional<BundleAdjustmentSummary>& free_fit, const SolutionCheckOptions& o) {
  if (std::string e = o.Validate(); !e.empty()) throw InputError("solution check: " + e);
  SolutionCheck c;
  CheckOffsets(measurements, a_priori, identified, o, &c);
  CheckForwardKinematics(measurements, a_priori, identified, &c);
  if (!o.check_consistency) {
    c.consistency_note = "switched off";
  } else {
    try {
      c.consistency = CheckConsistency(measurements, a_priori, identified, free_fit, o.ml);
    } catch (const std::runtime_error& e) {  // no outline normals, or the fits failed
      c.consistency_note = e.what();
    }
  }
  if (!c.problems.empty())
    c.verdict = SolutionVerdict::kImplausible;
  else if (c.consistency && !c.consistency->consistent)
    c.verdict = SolutionVerdict::kInconsistent;
  return c;
}

}  // namespace sgcal
