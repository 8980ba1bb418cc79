#include "calib/consistency.h"

#include <algorithm>

#include <fmt/format.h>

namespace sgcal {

std::string ConsistencyCheck::Verdict() const {
  if (consistent)
    return fmt::format("consistent with the data (likelihood ratio {:.1f} on {} dof, threshold {:.1f})", likelihood_ratio,
                       dof, threshold);
  return fmt::format("INCONSISTENT with the data: likelihood ratio {:.3g} on {} dof (threshold {:.1f}); with its "
                     "parameters the outline planes fit to {:.1f} um RMS and the leg lengths to {:.2f} um, against {:.1f} "
                     "and {:.2f} um for the best fit",
                     likelihood_ratio, dof, threshold, plane_rms_m * 1e6, length_rms_m * 1e6, free_plane_rms_m * 1e6,
                     free_length_rms_m * 1e6);
}

nlohmann::json ConsistencyCheck::Json() const {
  return {{"likelihood_ratio", likelihood_ratio},
          {"dof", dof},
          {"threshold", threshold},
          {"consistent", consistent},
          {"plane_rms_m", plane_rms_m},
          {"length_rms_m", length_rms_m},
          {"free_plane_rms_m", free_plane_rms_m},
          {"free_length_rms_m", free_length_rms_m}};
}

Platform WithoutLimits(const Platform& like, const IdentificationParameters& identified) {
  PlatformSpec spec = like.spec();
  const double stroke_m = spec.q_max_m - spec.q_min_m;
  // (q_min no lower than the observed section allows: it must end on the leg's fixed part, both with
  // `like`'s offsets and `identified`'s.)
  const PerLeg<double> q0 = identified.q0_m();
  const double shortest_q0 = std::min(*std::min_element(q0.begin(), q0.end()),
                                      *std::min_element(spec.q0_m.begin(), spec.q0_m.end()));
  spec.q_min_m = std::max(spec.q_min_m - 100.0 * stroke_m, spec.leg.section_end_m - shortest_q0 + 1e-6);
  spec.q_max_m += 100.0 * stroke_m;
  spec.joint_limits.reset();
  return Platform::Create(spec);
}

ConsistencyCheck CheckConsistency(const std::vector<PlacementMeasurements>& measurements, const Platform& a_priori,
                                  const IdentificationParameters& identified,
                                  const std::optional<BundleAdjustmentSummary>& free_fit,
                                  const BundleAdjustmentOptions& options) {
  const BundleAdjustmentSummary free = free_fit ? *free_fit : CalibrateBundleAdjustment(measurements, a_priori, options);
  BundleAdjustmentOptions held_options = options;
  held_options.hold_parameters = true;
  held_options.fixed_sigma_plane_m = free.sigma_plane_m;
  held_options.fixed_variance_factor = free.variance_factor;
  // The held fit needs the method's geometry only: its stroke and joint limits are not part of the
  // test, and a poor method's model (its home pose outside the stroke) must still be judged, not refused.
  const Platform model = PlatformFromParameters(identified, WithoutLimits(a_priori, identified), IdentificationFrames{});
  const BundleAdjustmentSummary held = CalibrateBundleAdjustment(measurements, model, held_options);
  ConsistencyCheck c;
  c.likelihood_ratio = std::max(0.0, 2.0 * (held.final_cost - free.final_cost));
  c.consistent = c.likelihood_ratio <= c.threshold;
  c.plane_rms_m = held.plane_rms_m;
  c.length_rms_m = held.length_rms_m;
  c.free_plane_rms_m = free.plane_rms_m;
  c.free_length_rms_m = free.length_rms_m;
  return c;
}

}  // namespace sgcal
