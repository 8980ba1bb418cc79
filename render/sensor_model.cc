#include "render/sensor_model.h"

#include <algorithm>
#include <cmath>
#include <memory>
#include <mutex>

#include <opencv2/imgproc.hpp>

#include "scenes/parallel.h"
#include "scenes/random.h"

namespace sgcal {
namespace {

constexpr std::uint64_t kPrnuStream = 0x50524e5500000000ULL;  // "PRNU"
constexpr std::uint64_t kDsnuStream = 0x44534e5500000000ULL;  // "DSNU"
constexpr std::uint64_t kShotStream = 0x53484f5400000000ULL;  // "SHOT"

// Nearest integer of x >= 0 (halves up), inline: std::round is a library call here.
double RoundNonNegative(double x) { return static_cast<double>(static_cast<std::int64_t>(x + 0.5)); }

// Poisson(mean) by inversion of the CDF, for small means.
double PoissonByInversion(double mean, std::uint64_t bits) {
  if (mean <= 0.0) return 0.0;
  const double u = Unit53(bits);
  double p = std::exp(-mean), cdf = p;
  int k = 0;
  while (u > cdf && k < 1000) {
    ++k;
    p *= mean / k;
    cdf += p;
  }
  return k;
}

// Poisson(mean) from one word: above a mean of 64, the nearest integer of a normal with the exact
// mean and variance (inline: the common case of the pixel loops); below, inversion of the CDF.
inline double ShotElectrons(double mean, std::uint64_t bits, const ZigguratTables& zig) {
  if (mean > 64.0) {
    const double k = mean + std::sqrt(mean) * NormalFromBits(bits, zig);
    return k > 0.0 ? RoundNonNegative(k) : 0.0;
  }
  return PoissonByInversion(mean, bits);
}

// The fixed patterns' unit normals (PRNU, DSNU) depend on the seed and the
// pixel only: drawn once per (seed, size) and kept for the next frames.
struct FixedPattern {
  std::uint64_t seed = 0;
  int width = 0, height = 0;
  std::vector<double> prnu, dsnu;  // unit normals
};

std::shared_ptr<const FixedPattern> GetFixedPattern(std::uint64_t seed, int width, int height, int threads) {
  static std::mutex mutex;
  static std::vector<std::shared_ptr<const FixedPattern>> cache;  // the most recent few
  {
    const std::lock_guard<std::mutex> lock(mutex);
    for (const auto& p : cache)
      if (p->seed == seed && p->width == width && p->height == height) return p;
  }
  auto p = std::make_shared<FixedPattern>();
  p->seed = seed;
  p->width = width;
  p->height = height;
  const size_t pixels = static_cast<size_t>(width) * static_cast<size_t>(height);
  p->prnu.resize(pixels);
  p->dsnu.resize(pixels);
  const std::uint64_t prnu_key = StreamKey(seed, kPrnuStream), dsnu_key = StreamKey(seed, kDsnuStream);
  const int n = std::clamp(threads, 1, 64);
  ParallelForOrdered(static_cast<size_t>(n), n, [&](size_t t) {
    for (size_t i = pixels * t / static_cast<size_t>(n); i < pixels * (t + 1) / static_cast<size_t>(n); ++i) {
      p->prnu[i] = NormalFromBits(KeyedHash(prnu_key, i));
      p->dsnu[i] = NormalFromBits(KeyedHash(dsnu_key, i));
    }
  });
  const std::lock_guard<std::mutex> lock(mutex);
  cache.insert(cache.begin(), p);
  if (cache.size() > 4) cache.pop_back();
  return p;
}

}  // namespace

double PoissonFromBits(double mean, std::uint64_t bits) { return ShotElectrons(mean, bits, Ziggurat()); }

int StoredBits(const SensorOptions& o) { return o.exposures_averaged > 1 ? 16 : o.bits; }

namespace {

// The defocus PSF applied to the luminance.
cv::Mat Defocus(const std::vector<float>& luminance, int width, int height, const SensorOptions& o) {
  cv::Mat Y(height, width, CV_32F, const_cast<float*>(luminance.data()));
  cv::Mat blurred;
  if (o.defocus_sigma_px > 0.0) {
    const int radius = static_cast<int>(std::ceil(4.0 * o.defocus_sigma_px));
    cv::GaussianBlur(Y, blurred, cv::Size(2 * radius + 1, 2 * radius + 1), o.defocus_sigma_px, o.defocus_sigma_px,
                     cv::BORDER_REPLICATE);
  } else {
    blurred = Y.clone();
  }
  return blurred;
}

}  // namespace

std::vector<float> MeanSignalDn(const std::vector<float>& luminance, int width, int height, const SensorOptions& o) {
  const cv::Mat blurred = Defocus(luminance, width, height, o);
  const double cx = 0.5 * (width - 1), cy = 0.5 * (height - 1), r2_corner = cx * cx + cy * cy;
  std::vector<float> out(static_cast<size_t>(width) * static_cast<size_t>(height));
  for (int r = 0; r < height; ++r)
    for (int c = 0; c < width; ++c) {
      const double r2 = ((c - cx) * (c - cx) + (r - cy) * (r - cy)) / r2_corner;
      const double e = o.quantum_efficiency * o.exposure_photons * (1.0 - o.vignetting * r2) *
                       static_cast<double>(std::max(0.0f, blurred.at<float>(r, c)));
      out[static_cast<size_t>(r) * static_cast<size_t>(width) + static_cast<size_t>(c)] =
          static_cast<float>(o.gain_dn_per_e * std::min(e, o.full_well_e) + o.black_level_dn);
    }
  return out;
}

SensorImage ApplySensor(const std::vector<float>& luminance, int width, int height, const SensorOptions& o,
                        std::uint64_t seed, std::uint64_t frame_key, int threads) {
  // Optics: defocus PSF, then vignetting.
  const cv::Mat blurred = Defocus(luminance, width, height, o);
  SensorImage out;
  out.width = width;
  out.height = height;
  out.bits = StoredBits(o);
  out.dn.resize(static_cast<size_t>(width) * static_cast<size_t>(height));
  const double y_max = std::pow(2.0, o.bits) - 1.0;
  const double out_scale = (std::pow(2.0, out.bits) - 1.0) / y_max;
  const double cx = 0.5 * (width - 1), cy = 0.5 * (height - 1), r2_corner = cx * cx + cy * cy;
  const std::shared_ptr<const FixedPattern> pattern = o.noise ? GetFixedPattern(seed, width, height, threads) : nullptr;
  // One random stream per exposure of this frame; pixel p draws words 2p (shot) and 2p + 1 (read).
  std::vector<std::uint64_t> exposure_keys;
  for (int x = 0; x < o.exposures_averaged; ++x)
    exposure_keys.push_back(StreamKey(seed, Mix64(kShotStream ^ (frame_key * 1024 + static_cast<std::uint64_t>(x)))));
  // Everything the pixel loop reads, as locals (the compiler cannot keep `o`'s fields in registers
  // across the stores to `out.dn`).
  const ZigguratTables& zig = Ziggurat();
  const bool noise = o.noise, linear = o.gamma == 1.0;
  const int exposures = o.exposures_averaged;
  const double photons = o.exposure_photons, vignetting = o.vignetting / r2_corner, qe = o.quantum_efficiency;
  const double prnu_rms = o.prnu, dsnu_rms = o.dsnu_e, read_rms = o.dark_noise_e, full_well = o.full_well_e;
  const double gain = o.gain_dn_per_e, black = o.black_level_dn, inv_gamma = 1.0 / o.gamma;
  const double inv_exposures = 1.0 / exposures;
  const double* prnu_map = noise ? pattern->prnu.data() : nullptr;
  const double* dsnu_map = noise ? pattern->dsnu.data() : nullptr;
  const std::uint64_t* keys = exposure_keys.data();
  std::uint16_t* dn = out.dn.data();
  // kOneLinearShot: one exposure, linear response, noise on (the default sensor): the same code with
  // the exposure loop, the noise test and the response curve resolved at compile time.
  auto rows = [&]<bool kOneLinearShot>(int r_begin, int r_end) {
    const int n_exposures = kOneLinearShot ? 1 : exposures;
    const bool with_noise = kOneLinearShot || noise;
    for (int r = r_begin; r < r_end; ++r) {
      const float* src = blurred.ptr<float>(r);
      const double dy2 = (r - cy) * (r - cy);
      const size_t row = static_cast<size_t>(r) * static_cast<size_t>(width);
      for (int c = 0; c < width; ++c) {
        const size_t pixel = row + static_cast<size_t>(c);
        const double r2 = (c - cx) * (c - cx) + dy2;
        const double mu_p = photons * (1.0 - vignetting * r2) * static_cast<double>(std::max(0.0f, src[c]));
        const double mu_e = with_noise ? qe * mu_p * (1.0 + prnu_rms * prnu_map[pixel]) : qe * mu_p;
        const double dsnu = with_noise ? dsnu_rms * dsnu_map[pixel] : 0.0;
        double sum = 0.0;
        for (int x = 0; x < n_exposures; ++x) {
          // Collected charge (photo-electrons and dark signal) saturates at the full well; the
          // temporal dark (read) noise is added on readout, around the black level.
          double e = mu_e, read = 0.0;
          if (with_noise) {
            const std::uint64_t shot_bits = KeyedHash(keys[x], 2 * pixel), read_bits = KeyedHash(keys[x], 2 * pixel + 1);
            e = ShotElectrons(mu_e, shot_bits, zig) + dsnu;
            read = read_rms * NormalFromBits(read_bits, zig);
          }
          e = std::clamp(e, 0.0, full_well);
          double y = gain * (e + read) + black;
          if (!kOneLinearShot && !linear) y = y_max * std::pow(std::clamp(y / y_max, 0.0, 1.0), inv_gamma);
          sum += RoundNonNegative(std::clamp(y, 0.0, y_max));
        }
        // (One exposure stored at its own bit depth: `sum` is already the value.)
        dn[pixel] = static_cast<std::uint16_t>(kOneLinearShot ? sum : RoundNonNegative(sum * inv_exposures * out_scale));
      }
    }
  };
  const int n = std::clamp(threads, 1, 64);
  const bool one_linear_shot = noise && linear && exposures == 1 && out_scale == 1.0;
  ParallelForOrdered(static_cast<size_t>(n), n, [&](size_t t) {
    const int begin = height * static_cast<int>(t) / n, end = height * static_cast<int>(t + 1) / n;
    if (one_linear_shot)
      rows.template operator()<true>(begin, end);
    else
      rows.template operator()<false>(begin, end);
  });
  return out;
}

}  // namespace sgcal
