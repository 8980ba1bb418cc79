// The sensor model against the EMVA 1288 linear model: a photon-transfer
// test on flat patches, plus determinism and the optics.
#include "render/sensor_model.h"

#include <cmath>
#include <cstdio>

#include <gtest/gtest.h>

#include "scenes/random.h"

namespace sgcal {
namespace {

std::uint64_t CounterHashForTest(int i) { return CounterHash(5, 6, static_cast<std::uint64_t>(i)); }

SensorOptions PtcSensor() {
  SensorOptions s;
  s.vignetting = 0.0;
  s.defocus_sigma_px = 0.0;
  s.bits = 12;
  s.gain_dn_per_e = 4000.0 / 10000.0;  // 12-bit, the full well just below full scale
  s.black_level_dn = 64;                // read noise (3.2 DN rms) never clips at 0
  return s;
}

// Mean, and temporal variance from the difference of two frames (EMVA 1288:
// the fixed patterns cancel), over a flat W x H patch.
void Moments(const SensorOptions& s, float luminance, double* mean, double* variance) {
  const int W = 200, H = 200;
  const std::vector<float> flat(static_cast<size_t>(W * H), luminance);
  const SensorImage a = ApplySensor(flat, W, H, s, 7, 1), b = ApplySensor(flat, W, H, s, 7, 2);
  double sum = 0.0, diff2 = 0.0, diff = 0.0;
  for (size_t i = 0; i < a.dn.size(); ++i) {
    sum += a.dn[i] + b.dn[i];
    const double d = static_cast<double>(a.dn[i]) - static_cast<double>(b.dn[i]);
    diff += d;
    diff2 += d * d;
  }
  const double n = static_cast<double>(a.dn.size());
  *mean = sum / (2 * n);
  *variance = (diff2 / n - (diff / n) * (diff / n)) / 2.0;
}

TEST(SensorModelTest, PhotonTransferMatchesTheEmvaModel) {
  const SensorOptions s = PtcSensor();
  for (const double fraction : {0.02, 0.1, 0.3, 0.6, 0.85}) {
    // Luminance giving `fraction` of the full well in electrons.
    const double mu_e = fraction * s.full_well_e;
    const auto Y = static_cast<float>(mu_e / (s.quantum_efficiency * s.exposure_photons));
    double mean = 0, var = 0;
    Moments(s, Y, &mean, &var);
    const double mu_e_exact = s.quantum_efficiency * s.exposure_photons * static_cast<double>(Y);
    const double K = s.gain_dn_per_e;
    const double expected_mean = K * mu_e_exact + s.black_level_dn;
    const double expected_var = K * K * (s.dark_noise_e * s.dark_noise_e + mu_e_exact) + 1.0 / 12.0;
    std::printf("[ figures  ] %.0f%% of full well: mean %.2f DN (model %.2f), temporal variance %.3f DN^2 (model %.3f)\n",
                100 * fraction, mean, expected_mean, var, expected_var);
    EXPECT_NEAR(mean, expected_mean, 0.05 * expected_mean);
    EXPECT_NEAR(var, expected_var, 0.05 * expected_var);
  }
}

TEST(SensorModelTest, DarkFrameIsBlackLevelPlusDarkNoise) {
  SensorOptions s = PtcSensor();
  double mean = 0, var = 0;
  Moments(s, 0.0f, &mean, &var);
  // The DSNU (1.5 e-) is clipped at zero charge: its positive half lifts the mean by
  // K sigma_dsnu / sqrt(2 pi) = 0.24 DN.
  EXPECT_NEAR(mean, s.black_level_dn + s.gain_dn_per_e * s.dsnu_e / std::sqrt(2 * M_PI), 0.05);
  const double expected = s.gain_dn_per_e * s.gain_dn_per_e * s.dark_noise_e * s.dark_noise_e + 1.0 / 12.0;
  EXPECT_NEAR(var, expected, 0.05 * expected);
}

TEST(SensorModelTest, FullWellClipsAndBitsBound) {
  SensorOptions s;
  s.vignetting = 0;
  const std::vector<float> bright(100, 10.0f);
  const SensorImage img = ApplySensor(bright, 10, 10, s, 1, 1);
  const double full = std::round(s.gain_dn_per_e * s.full_well_e + s.black_level_dn);
  for (auto v : img.dn) EXPECT_EQ(v, std::min(full, 255.0));
}

TEST(SensorModelTest, SameKeySameBytesAnyThreads) {
  SensorOptions s;
  std::vector<float> ramp(640 * 480);
  for (size_t i = 0; i < ramp.size(); ++i) ramp[i] = static_cast<float>(i % 640) / 640.0f;
  const SensorImage a = ApplySensor(ramp, 640, 480, s, 3, 9, 1);
  const SensorImage b = ApplySensor(ramp, 640, 480, s, 3, 9, 2);
  const SensorImage c = ApplySensor(ramp, 640, 480, s, 3, 10, 1);
  EXPECT_EQ(a.dn, b.dn);
  EXPECT_NE(a.dn, c.dn);
}

TEST(SensorModelTest, AveragingExposuresDividesTheVariance) {
  SensorOptions s = PtcSensor();
  s.bits = 8;
  s.gain_dn_per_e = 255.0 / 10000.0;
  const float Y = 0.5f;
  double m1 = 0, v1 = 0, m10 = 0, v10 = 0;
  Moments(s, Y, &m1, &v1);
  s.exposures_averaged = 10;
  Moments(s, Y, &m10, &v10);
  const double scale = 65535.0 / 255.0;  // averaged images are stored on 16 bits
  EXPECT_NEAR(m10 / scale, m1, 0.01 * m1);
  // Ten exposures: a tenth of the temporal variance (quantisation of each exposure included).
  EXPECT_NEAR(v10 / (scale * scale), v1 / 10, 0.1 * v1 / 10);
}

TEST(SensorModelTest, PoissonSamplerHasTheRightMoments) {
  for (const double mean : {0.5, 3.0, 20.0, 60.0, 500.0}) {
    double s = 0, s2 = 0;
    const int n = 100000;
    for (int i = 0; i < n; ++i) {
      const double k = PoissonFromBits(mean, CounterHashForTest(i));
      s += k;
      s2 += k * k;
    }
    const double m = s / n, v = s2 / n - m * m;
    EXPECT_NEAR(m, mean, 5 * std::sqrt(mean / n));
    EXPECT_NEAR(v, mean, 0.03 * mean + 0.01);
  }
}

}  // namespace
}  // namespace sgcal
