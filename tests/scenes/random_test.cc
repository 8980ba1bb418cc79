#include "scenes/random.h"

#include <cmath>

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

TEST(RandomTest, UniformIntIsInRangeAndCoversIt) {
  Rng rng(3, 4);
  int counts[6] = {};
  for (int i = 0; i < 60000; ++i) ++counts[rng.UniformInt(6)];
  for (int c : counts) EXPECT_NEAR(c, 10000, 5 * std::sqrt(10000 * 5.0 / 6));
}

}  // namespace
}  // namespace sgcal
