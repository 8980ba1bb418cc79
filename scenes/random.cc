#include "scenes/random.h"

#include <cmath>

namespace sgcal {
namespace {

constexpr int kLayers = 256;
constexpr double kR = 3.6541528853610088;  // start of the tail
constexpr double kV = 4.92867323399e-3;    // area of each layer (Marsaglia & Tsang's 256-layer value)

}  // namespace

ZigguratTables::ZigguratTables() {
  double f = std::exp(-0.5 * kR * kR);
  x[0] = kV / f;
  x[1] = kR;
  x[kLayers] = 0.0;
  for (int i = 2; i < kLayers; ++i) {
    x[i] = std::sqrt(-2.0 * std::log(kV / x[i - 1] + f));
    f = std::exp(-0.5 * x[i] * x[i]);
  }
  for (int i = 0; i < kLayers; ++i) ratio[i] = x[i + 1] / x[i];
}

const ZigguratTables& Ziggurat() {
  static const ZigguratTables z;
  return z;
}

double NormalFromBitsSlow(std::uint64_t bits, const ZigguratTables& z) {
  std::uint64_t k = 0;
  auto next = [&] { return Mix64(bits + (++k) * 0x9e3779b97f4a7c15ULL); };
  for (std::uint64_t w = bits;; w = next()) {
    const double u = 2.0 * Unit53(w) - 1.0;
    const auto i = static_cast<int>(w & 0xff);
    if (std::fabs(u) < z.ratio[i]) return u * z.x[i];  // inside the layer's rectangle
    if (i == 0) {
      // The tail beyond R (Marsaglia 1964), on the side of u's sign.
      double t, y;
      do {
        t = std::log(1.0 - Unit53(next())) / kR;  // <= 0
        y = std::log(1.0 - Unit53(next()));
      } while (-2.0 * y < t * t);
      return u < 0.0 ? t - kR : kR - t;
    }
    // The wedge between the rectangle and the density.
    const double xi = u * z.x[i];
    const double f0 = std::exp(-0.5 * (z.x[i] * z.x[i] - xi * xi));
    const double f1 = std::exp(-0.5 * (z.x[i + 1] * z.x[i + 1] - xi * xi));
    if (f1 + Unit53(next()) * (f0 - f1) < 1.0) return xi;
  }
}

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
