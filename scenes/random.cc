#include "scenes/random.h"

#include <cmath>

namespace sgcal {

double Rng::Normal() {
  // u1 in (0, 1] so the log is finite.
  const double u1 = 1.0 - Uniform01();
  const double u2 = Uniform01();
  return std::sqrt(-2.0 * std::log(u1)) * std::cos(2.0 * M_PI * u2);
}

std::uint64_t Rng::UniformInt(std::uint64_t n) {
  const std::uint64_t limit = UINT64_MAX - UINT64_MAX % n;
  std::uint64_t x;
  do {
    x = NextBits();
  } while (x >= limit);
  return x % n;
}

}  // namespace sgcal
