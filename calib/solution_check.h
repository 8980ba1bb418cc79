// Is an identified model plausible? Checks that need no ground truth, for any
// method's result, so that a nonsense solution says so instead of looking fine.
//
// 1. Encoder offsets inside the stroke. The a priori model is known to a few
//    millimetres, so an identified offset q0_j farther from the a priori one
//    than a quarter of the stroke (q_max - q_min; the same margin the encoder
//    readings get, scenes/platform.h) is implausible, and so is a leg that
//    would be shorter than its own observed body at an observed reading
//    (q_j + q0_j <= section_end).
// 2. Forward kinematics at every observed pose. The observations were taken
//    at real poses, so the identified model must reach each one: FK with the
//    identified parameters (identification frames, stroke and joint limits
//    not enforced: only the kinematics are judged) at each pose's mean encoder
//    readings, started from the a priori model's solution of the same
//    readings (calib/consistency.h's WithoutLimits). A pose where the a priori
//    FK itself fails is not counted.
// 3. Residuals against the noise model: the likelihood-ratio test of
//    calib/consistency.h (when the observations carry outline normals).
//
// Verdict: implausible when (1) or (2) fails (`sgcal calibrate` exits 1),
// inconsistent when only (3) fails (a flag: the data rule the model out at
// 99.9 %), plausible otherwise.
#pragma once

#include <optional>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "calib/bundle_adjustment.h"
#include "calib/consistency.h"
#include "calib/measurements.h"
#include "scenes/identification.h"

namespace sgcal {

enum class SolutionVerdict { kPlausible, kInconsistent, kImplausible };
const char* ToString(SolutionVerdict v);  // "plausible", "inconsistent", "implausible"

struct SolutionCheckOptions {
  double offset_margin_of_stroke = 0.25;  // |q0_id - q0_a_priori| allowed, as a fraction of the stroke
  bool check_consistency = true;          // run the likelihood-ratio test (an ml fit when none is given)
  BundleAdjustmentOptions ml;             // weights of the likelihood-ratio test
  std::string Validate() const;           // empty when usable
};

struct SolutionCheck {
  SolutionVerdict verdict = SolutionVerdict::kPlausible;
  std::vector<std::string> problems;      // each names the parameter or pose, expected vs. got
  int poses_checked = 0;                  // observed poses where the a priori FK converged
  int poses_fk_failed = 0;                // ... and the identified model's did not
  std::optional<ConsistencyCheck> consistency;
  std::string consistency_note;           // why the likelihood-ratio test was not made, if it was not
  std::string Verdict() const;            // one line: the verdict and its reasons
  nlohmann::json Json() const;
};

// `free_fit`: ml's fit of the same measurements, reused by the likelihood-ratio
// test (computed when needed and not given).
SolutionCheck CheckSolution(const std::vector<PlacementMeasurements>& measurements, const Platform& a_priori,
                            const IdentificationParameters& identified,
                            const std::optional<BundleAdjustmentSummary>& free_fit = std::nullopt,
                            const SolutionCheckOptions& options = {});

}  // namespace sgcal
