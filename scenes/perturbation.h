// A "true" platform drawn from a nominal one (paper section 4.3.2: the a
// priori values are the model's plus uniform noise of 2 mm on every
// parameter). The noise is added to the 30 identification parameters; the
// result is placed back in the nominal's CAD frames, so its identification
// frames coincide with the nominal's.
#pragma once

#include <cstdint>
#include <string>

#include "scenes/identification.h"

namespace sgcal {

struct PerturbationOptions {
  enum class Distribution { kUniform, kGaussian };
  // Uniform on [-size_m, +size_m], or Gaussian with standard deviation size_m.
  Distribution distribution = Distribution::kUniform;
  double size_m = 0.002;
  std::string Validate() const;  // empty when usable
};

// Deterministic in (nominal, seed, options). Throws InputError when the drawn
// platform is not valid (e.g. a perturbation so large the home pose leaves the stroke).
Platform PerturbPlatform(const Platform& nominal, std::uint64_t seed, const PerturbationOptions& options = {});

}  // namespace sgcal
