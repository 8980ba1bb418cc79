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

// Random bits for (seed, stream, counter).
constexpr std::uint64_t CounterHash(std::uint64_t seed, std::uint64_t stream,
                                    std::uint64_t counter) {
  const std::uint64_t key = Mix64(seed ^ Mix64(stream + 0x9e3779b97f4a7c15ULL));
  return Mix64(key + (counter + 1) * 0x9e3779b97f4a7c15ULL);
}

// A sequential view of one (seed, stream): draw k returns CounterHash(seed, stream, k).
class Rng {
 public:
  Rng(std::uint64_t seed, std::uint64_t stream) : seed_(seed), stream_(stream) {}

  std::uint64_t NextBits() { return CounterHash(seed_, stream_, counter_++); }
  // Uniform on [0, 1) with 53 random bits.
  double Uniform01() { return static_cast<double>(NextBits() >> 11) * 0x1.0p-53; }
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
