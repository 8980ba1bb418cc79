#include "scenes/random.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <vector>

#include <gtest/gtest.h>

namespace sgcal {
namespace {

TEST(RandomTest, SameKeySameBits) {
  Rng a(42, 7), b(42, 7), c(43, 7), d(42, 8);
  for (int i = 0; i < 100; ++i) {
    const auto x = a.NextBits();
    EXPECT_EQ(x, b.NextBits());
    EXPECT_NE(x, c.NextBits());
    EXPECT_NE(x, d.NextBits());
  }
  Rng e(42, 7);
  for (int i = 0; i < 5; ++i) e.NextBits();
  EXPECT_EQ(e.NextBits(), CounterHash(42, 7, 5));  // draw k is CounterHash(seed, stream, k)
}

// Golden value: the generator is part of the file formats' determinism, so it
// must never change silently.
TEST(RandomTest, GoldenValues) {
  EXPECT_EQ(Mix64(0), 0u);
  EXPECT_EQ(Mix64(1), 0x5692161d100b05e5ULL);
  // Values from an independent Python implementation of the same formulas.
  EXPECT_EQ(CounterHash(1, 0, 0), 0x85c61a300ec70fa1ULL);
  EXPECT_EQ(CounterHash(42, 7, 1000), 0xb4e95c3e9ad373caULL);
}

TEST(RandomTest, MomentsOfTheSamplers) {
  Rng rng(1, 2);
  const int n = 200000;
  double su = 0, suu = 0, sn = 0, snn = 0;
  for (int i = 0; i < n; ++i) {
    const double u = rng.Uniform01();
    ASSERT_GE(u, 0.0);
    ASSERT_LT(u, 1.0);
    su += u;
    suu += u * u;
    const double z = rng.Normal();
    sn += z;
    snn += z * z;
  }
  // 5-sigma bounds on the sample moments.
  EXPECT_NEAR(su / n, 0.5, 5 * std::sqrt(1.0 / 12 / n));
  EXPECT_NEAR(suu / n - (su / n) * (su / n), 1.0 / 12, 5 * 0.0745 / std::sqrt(n));
  EXPECT_NEAR(sn / n, 0.0, 5 / std::sqrt(n));
  EXPECT_NEAR(snn / n, 1.0, 5 * std::sqrt(2.0 / n));
}

// The ziggurat normal against the exact CDF: Kolmogorov-Smirnov over 10^6
// words, the moments up to the fourth, and the tails (beyond R = 3.654 the
// sampler leaves its tables, so P(|z| > 4) tests the tail branch).
TEST(RandomTest, ZigguratNormalMatchesTheNormalCdf) {
  const int n = 1000000;
  std::vector<double> z(n);
  for (int i = 0; i < n; ++i) z[static_cast<size_t>(i)] = NormalFromBits(CounterHash(9, 11, static_cast<std::uint64_t>(i)));
  double m1 = 0, m2 = 0, m3 = 0, m4 = 0;
  int beyond3 = 0, beyond4 = 0;
  for (const double v : z) {
    ASSERT_TRUE(std::isfinite(v));
    m1 += v;
    m2 += v * v;
    m3 += v * v * v;
    m4 += v * v * v * v;
    beyond3 += std::fabs(v) > 3.0;
    beyond4 += std::fabs(v) > 4.0;
  }
  m1 /= n, m2 /= n, m3 /= n, m4 /= n;
  // 5-sigma bounds: var(z^k) is 1, 2, 15, 96 for k = 1..4.
  EXPECT_NEAR(m1, 0.0, 5 * std::sqrt(1.0 / n));
  EXPECT_NEAR(m2, 1.0, 5 * std::sqrt(2.0 / n));
  EXPECT_NEAR(m3, 0.0, 5 * std::sqrt(15.0 / n));
  EXPECT_NEAR(m4, 3.0, 5 * std::sqrt(96.0 / n));
  const double p3 = std::erfc(3.0 / std::sqrt(2.0)), p4 = std::erfc(4.0 / std::sqrt(2.0));
  EXPECT_NEAR(beyond3, n * p3, 5 * std::sqrt(n * p3));
  EXPECT_NEAR(beyond4, n * p4, 5 * std::sqrt(n * p4) + 1);
  std::sort(z.begin(), z.end());
  double d = 0.0;
  for (int i = 0; i < n; ++i) {
    const double cdf = 0.5 * std::erfc(-z[static_cast<size_t>(i)] / std::sqrt(2.0));
    d = std::max({d, std::fabs(cdf - static_cast<double>(i) / n), std::fabs(cdf - static_cast<double>(i + 1) / n)});
  }
  std::printf("[ figures  ] ziggurat normal, 1e6 words: KS D = %.2e (1 %% critical value %.2e), P(|z|>3) %.5f (exact %.5f), "
              "P(|z|>4) %.2e (exact %.2e)\n", d, 1.63 / std::sqrt(n), static_cast<double>(beyond3) / n, p3,
              static_cast<double>(beyond4) / n, p4);
  EXPECT_LT(d, 1.63 / std::sqrt(n));
}

// A pure function of its word, and part of the file formats' determinism.
TEST(RandomTest, ZigguratNormalIsAFunctionOfItsWord) {
  for (std::uint64_t i = 0; i < 1000; ++i) EXPECT_EQ(NormalFromBits(CounterHash(1, 2, i)), NormalFromBits(CounterHash(1, 2, i)));
  EXPECT_EQ(KeyedHash(StreamKey(42, 7), 1000), CounterHash(42, 7, 1000));
}

TEST(RandomTest, UniformIntIsInRangeAndCoversIt) {
  Rng rng(3, 4);
  int counts[6] = {};
  for (int i = 0; i < 60000; ++i) ++counts[rng.UniformInt(6)];
  for (int c : counts) EXPECT_NEAR(c, 10000, 5 * std::sqrt(10000 * 5.0 / 6));
}

}  // namespace
}  // namespace sgcal
