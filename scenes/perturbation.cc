#include "scenes/perturbation.h"

#include <cmath>

#include <fmt/format.h>

#include "scenes/errors.h"
#include "scenes/random.h"

namespace sgcal {

std::string PerturbationOptions::Validate() const {
  if (!(std::isfinite(size_m) && size_m >= 0.0)) return fmt::format("size_m: expected >= 0, got {}", size_m);
  return "";
}

Platform PerturbPlatform(const Platform& nominal, std::uint64_t seed, const PerturbationOptions& options) {
  const std::string invalid = options.Validate();
  if (!invalid.empty()) throw InputError("perturbation options: " + invalid);
  IdentificationParameters p = ParametersFromPlatform(nominal);
  Rng rng(seed, /*stream=*/0x5045525455524255ULL);  // "PERTURBU"
  for (int i = 0; i < kNumParameters; ++i) {
    const double noise = options.distribution == PerturbationOptions::Distribution::kUniform
                             ? rng.Uniform(-options.size_m, options.size_m)
                             : options.size_m * rng.Normal();
    p[i] += noise;
  }
  return PlatformFromParameters(p, nominal, ComputeIdentificationFrames(nominal));
}

}  // namespace sgcal
