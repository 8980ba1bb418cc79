#include "scenes/sensor.h"

#include <cmath>

#include <fmt/format.h>

namespace sgcal {

std::string SensorOptions::Validate() const {
  auto finite_ge = [](double v, double lo) { return std::isfinite(v) && v >= lo; };
  if (!finite_ge(exposure_photons, 0)) return fmt::format("exposure_photons: expected >= 0, got {}", exposure_photons);
  if (!(quantum_efficiency > 0 && quantum_efficiency <= 1))
    return fmt::format("quantum_efficiency: expected in (0, 1], got {}", quantum_efficiency);
  if (!(full_well_e > 0 && std::isfinite(full_well_e))) return fmt::format("full_well_e: expected > 0, got {}", full_well_e);
  if (!finite_ge(dark_noise_e, 0)) return fmt::format("dark_noise_e: expected >= 0, got {}", dark_noise_e);
  if (!finite_ge(dsnu_e, 0)) return fmt::format("dsnu_e: expected >= 0, got {}", dsnu_e);
  if (!(prnu >= 0 && prnu < 0.5)) return fmt::format("prnu: expected in [0, 0.5), got {}", prnu);
  if (!(gain_dn_per_e > 0 && std::isfinite(gain_dn_per_e))) return fmt::format("gain_dn_per_e: expected > 0, got {}", gain_dn_per_e);
  if (!finite_ge(black_level_dn, 0)) return fmt::format("black_level_dn: expected >= 0, got {}", black_level_dn);
  if (bits != 8 && bits != 10 && bits != 12 && bits != 16) return fmt::format("bits: expected 8, 10, 12 or 16, got {}", bits);
  if (!(gamma > 0 && std::isfinite(gamma))) return fmt::format("gamma: expected > 0, got {}", gamma);
  if (!(vignetting >= 0 && vignetting < 1)) return fmt::format("vignetting: expected in [0, 1), got {}", vignetting);
  if (!finite_ge(defocus_sigma_px, 0) || defocus_sigma_px > 20)
    return fmt::format("defocus_sigma_px: expected in [0, 20], got {}", defocus_sigma_px);
  if (exposures_averaged < 1 || exposures_averaged > 1000)
    return fmt::format("exposures_averaged: expected 1..1000, got {}", exposures_averaged);
  return "";
}

}  // namespace sgcal
