// Does an identified model explain the data? A likelihood-ratio test that
// needs no ground truth, for any method's result.
//
// With the weights of method ml's free fit (plane sigma, variance factor), the
// outlines and leg lengths are fitted twice: with all unknowns free (ml), and
// with the 30 parameters held at the method's values (only the camera and
// effector poses move). If the model were the truth and the noise model
// right, LR = 2 (cost_held - cost_free) would follow chi^2 with 30 degrees of
// freedom; a value beyond its 99.9 % quantile (59.7) says the data rule the
// model out. ml's own result has LR = 0 by construction; the paper method's
// on photoreal images (dX 14 mm) has LR in the tens of thousands.
// Robust loss included on both sides, so a few bad outlines do not decide it.
#pragma once

#include <optional>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "calib/bundle_adjustment.h"
#include "calib/measurements.h"
#include "scenes/identification.h"

namespace sgcal {

struct ConsistencyCheck {
  double likelihood_ratio = 0.0;
  int dof = kNumParameters;
  double threshold = 59.703;              // chi^2_30 at 0.999
  bool consistent = false;
  double plane_rms_m = 0.0, length_rms_m = 0.0;            // held at the method's parameters
  double free_plane_rms_m = 0.0, free_length_rms_m = 0.0;  // the free (ml) fit
  std::string Verdict() const;            // "consistent with the data" or why not, with the figures
  nlohmann::json Json() const;
};

// `like` without the limits a far-off model could violate before it is judged: the stroke widened by
// 100 strokes each side (q_min kept where the observed section still ends on the leg's fixed part, with
// `like`'s offsets and `identified`'s) and no joint limits; shapes and the home pose stay. Throws
// InputError when even that is no platform.
Platform WithoutLimits(const Platform& like, const IdentificationParameters& identified);

// `free_fit`: ml's fit of the same measurements (computed when not given).
// InputError when the observations carry no outline normals.
ConsistencyCheck CheckConsistency(const std::vector<PlacementMeasurements>& measurements, const Platform& a_priori,
                                  const IdentificationParameters& identified,
                                  const std::optional<BundleAdjustmentSummary>& free_fit = std::nullopt,
                                  const BundleAdjustmentOptions& options = {});

}  // namespace sgcal
