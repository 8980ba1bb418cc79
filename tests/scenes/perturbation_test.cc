#include "scenes/perturbation.h"

#include <gtest/gtest.h>

#include "scenes/errors.h"
#include "tests/test_util.h"

namespace sgcal {
namespace {

TEST(PerturbationTest, EveryParameterMovesWithinTheBoundAndTheSeedDecides) {
  const Platform nominal = Platform::Create(DeltalabPlatformSpec());
  const IdentificationParameters p0 = ParametersFromPlatform(nominal);
  double max_abs = 0.0, sum_sq = 0.0;
  int n = 0;
  for (std::uint64_t seed = 1; seed <= 200; ++seed) {
    const IdentificationParameters p = ParametersFromPlatform(PerturbPlatform(nominal, seed));
    for (int i = 0; i < kNumParameters; ++i) {
      const double d = p[i] - p0[i];
      max_abs = std::max(max_abs, std::abs(d));
      sum_sq += d * d;
      ++n;
      EXPECT_LE(std::abs(d), 0.002 + 1e-12) << ParameterNames()[static_cast<size_t>(i)];
    }
  }
  // Uniform on [-2, 2] mm: standard deviation 2 / sqrt(3) mm; 6000 draws give it to about 1 %.
  EXPECT_NEAR(std::sqrt(sum_sq / n), 0.002 / std::sqrt(3.0), 0.05 * 0.002 / std::sqrt(3.0));
  EXPECT_GT(max_abs, 0.0019);
  // Same seed, same platform, to the bit; another seed, another platform.
  const auto a = ParametersFromPlatform(PerturbPlatform(nominal, 5));
  const auto b = ParametersFromPlatform(PerturbPlatform(nominal, 5));
  const auto c = ParametersFromPlatform(PerturbPlatform(nominal, 6));
  EXPECT_EQ(a.values, b.values);
  EXPECT_NE(a.values, c.values);
}

TEST(PerturbationTest, TruthKeepsTheNominalIdentificationFrames) {
  const Platform nominal = Platform::Create(DeltalabPlatformSpec());
  const Platform truth = PerturbPlatform(nominal, 9);
  const auto fn = ComputeIdentificationFrames(nominal), ft = ComputeIdentificationFrames(truth);
  EXPECT_TRUE(fn.T_base_base_id.isApprox(ft.T_base_base_id, 1e-12));
  EXPECT_TRUE(fn.T_effector_effector_id.isApprox(ft.T_effector_effector_id, 1e-12));
}

TEST(PerturbationTest, GaussianOptionAndValidation) {
  const Platform nominal = Platform::Create(DeltalabPlatformSpec());
  PerturbationOptions o;
  o.distribution = PerturbationOptions::Distribution::kGaussian;
  o.size_m = 0.001;
  const auto p = ParametersFromPlatform(PerturbPlatform(nominal, 1, o));
  const auto p0 = ParametersFromPlatform(nominal);
  double sum_sq = 0;
  for (int i = 0; i < kNumParameters; ++i) sum_sq += (p[i] - p0[i]) * (p[i] - p0[i]);
  EXPECT_GT(std::sqrt(sum_sq / kNumParameters), 0.0003);  // 30 draws of sigma 1 mm
  EXPECT_LT(std::sqrt(sum_sq / kNumParameters), 0.003);
  o.size_m = -1;
  EXPECT_THROW(PerturbPlatform(nominal, 1, o), InputError);
}

}  // namespace
}  // namespace sgcal
