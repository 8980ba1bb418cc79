// Counter-based random numbers: the same (seed, stream, counter) gives the
// same bits on every machine, compiler and thread count.
//
// The generator is SplitMix64's finaliser applied to a key built from the
// seed, a stream id and a counter, so any draw can be recomputed on its own
// (e.g. per pixel or per trial) without sequential state. Samplers are our
// own: the standard library's distributions are implementation-defined and
// would break "same seed, same bytes" across toolchains.
#pragma once

#include <cstdint>

namespace sgcal {

// Mixes 64 bits (SplitMix64 finaliser; a bijection with full avalanche).
constexpr std::uint64_t Mix64(std::uint64_t z) {
  z = (z ^ (z >> 30)) * 0xbf58476d1ce4e5b9ULL;
  z = (z ^ (z >> 27)) * 0x94d049bb133111ebULL;
  return z ^ (z >> 31);
}

// The key of one (seed, stream); KeyedHash(StreamKey(s, t), k) == CounterHash(s, t, k),
// for loops that draw many counters of one stream.
constexpr std::uint64_t StreamKey(std::uint64_t seed, std::uint64_t stream) {
  return Mix64(seed ^ Mix64(stream + 0x9e3779b97f4a7c15ULL));
}
constexpr std::uint64_t KeyedHash(std::uint64_t key, std::uint64_t counter) {
  return Mix64(key + (counter + 1) * 0x9e3779b97f4a7c15ULL);
}

// Uniform on [0, 1) from the top 53 bits of a word.
constexpr double Unit53(std::uint64_t bits) { return static_cast<double>(bits >> 11) * 0x1.0p-53; }

// Random bits for (seed, stream, counter).
constexpr std::uint64_t CounterHash(std::uint64_t seed, std::uint64_t stream,
                                    std::uint64_t counter) {
  return KeyedHash(StreamKey(seed, stream), counter);
}

// A standard normal from one 64-bit word, for per-pixel noise: the ziggurat of
// Marsaglia & Tsang (2000) with 256 layers, in Doornik's (2005) form (the layer
// index from bits 0-7, the abscissa from bits 11-63, so the two are
// independent). About 99 % of words return after one table look-up and one
// multiply; the rest (wedges, the tail beyond R = 3.654) draw further words
// Mix64(bits + k * 0x9e3779b97f4a7c15), k = 1, 2, ..., so the result is a
// pure function of `bits`. Exact in distribution (no approximation of the
// density); the tables are computed once from exp/log/sqrt.
struct ZigguratTables {
  double x[257];      // x[0] = V / f(R) (the base layer's width), x[1] = R, ..., x[256] = 0
  double ratio[256];  // x[i + 1] / x[i]: the part of layer i inside the density
  ZigguratTables();
};
const ZigguratTables& Ziggurat();
double NormalFromBitsSlow(std::uint64_t bits, const ZigguratTables& z);  // the wedges and the tail

// Pass `z` = Ziggurat() from outside a hot loop; the fast path is inline.
inline double NormalFromBits(std::uint64_t bits, const ZigguratTables& z) {
  const double u = 2.0 * Unit53(bits) - 1.0;
  const auto i = static_cast<unsigned>(bits & 0xff);
  if ((u < 0.0 ? -u : u) < z.ratio[i]) return u * z.x[i];  // inside the layer's rectangle
  return NormalFromBitsSlow(bits, z);
}
inline double NormalFromBits(std::uint64_t bits) { return NormalFromBits(bits, Ziggurat()); }

// A sequential view of one (seed, stream): draw k returns CounterHash(seed, stream, k).
class Rng {
 public:
  Rng(std::uint64_t seed, std::uint64_t stream) : seed_(seed), stream_(stream) {}

  std::uint64_t NextBits() { return CounterHash(seed_, stream_, counter_++); }
  // Uniform on [0, 1) with 53 random bits.
  double Uniform01() { return Unit53(NextBits()); }
  // Uniform on [lo, hi).
  double Uniform(double lo, double hi) { return lo + (hi - lo) * Uniform01(); }
  // Standard normal (Box-Muller; one of each pair is used, for simplicity of replay).
  double Normal();
  // Uniform integer in [0, n) (n > 0), by rejection so it is unbiased.
  std::uint64_t UniformInt(std::uint64_t n);

  std::uint64_t counter() const { return counter_; }

 private:
  std::uint64_t seed_;
  std::uint64_t stream_;
  std::uint64_t counter_ = 0;
};

}  // namespace sgcal
