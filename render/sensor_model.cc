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

double Uniform01(std::uint64_t bits) { return static_cast<double>(bits >> 11) * 0x1.0p-53; }

// Standard normal from two 64-bit words (Box-Muller, cosine branch).
double NormalFromBits(std::uint64_t a, std::uint64_t b) {
  const double u1 = 1.0 - Uniform01(a), u2 = Uniform01(b);
  return std::sqrt(-2.0 * std::log(u1)) * std::cos(2.0 * M_PI * u2);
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
  const int n = std::clamp(threads, 1, 64);
  ParallelForOrdered(static_cast<size_t>(n), n, [&](size_t t) {
    for (size_t i = pixels * t / static_cast<size_t>(n); i < pixels * (t + 1) / static_cast<size_t>(n); ++i) {
      const std::uint64_t pixel = i;
      p->prnu[i] = NormalFromBits(CounterHash(seed, kPrnuStream, 2 * pixel), CounterHash(seed, kPrnuStream, 2 * pixel + 1));
      p->dsnu[i] = NormalFromBits(CounterHash(seed, kDsnuStream, 2 * pixel), CounterHash(seed, kDsnuStream, 2 * pixel + 1));
    }
  });
  const std::lock_guard<std::mutex> lock(mutex);
  cache.insert(cache.begin(), p);
  if (cache.size() > 4) cache.pop_back();
  return p;
}

}  // namespace

double PoissonFromBits(double mean, std::uint64_t bits_a, std::uint64_t bits_b) {
  if (mean <= 0.0) return 0.0;
  if (mean > 64.0) return std::max(0.0, std::round(mean + std::sqrt(mean) * NormalFromBits(bits_a, bits_b)));
  // Inversion of the CDF.
  const double u = Uniform01(bits_a);
  double p = std::exp(-mean), cdf = p;
  int k = 0;
  while (u > cdf && k < 1000) {
    ++k;
    p *= mean / k;
    cdf += p;
  }
  return k;
}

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
  auto rows = [&](int r_begin, int r_end) {
    for (int r = r_begin; r < r_end; ++r) {
      const float* src = blurred.ptr<float>(r);
      for (int c = 0; c < width; ++c) {
        const std::uint64_t pixel = static_cast<std::uint64_t>(r) * static_cast<std::uint64_t>(width) + static_cast<std::uint64_t>(c);
        const double r2 = ((c - cx) * (c - cx) + (r - cy) * (r - cy)) / r2_corner;
        const double mu_p = o.exposure_photons * (1.0 - o.vignetting * r2) * static_cast<double>(std::max(0.0f, src[c]));
        const double prnu = o.noise ? o.prnu * pattern->prnu[pixel] : 0.0;
        const double dsnu = o.noise ? o.dsnu_e * pattern->dsnu[pixel] : 0.0;
        const double mu_e = o.quantum_efficiency * mu_p * (1.0 + prnu);
        double sum = 0.0;
        for (int x = 0; x < o.exposures_averaged; ++x) {
          // Collected charge (photo-electrons and dark signal) saturates at the full well; the
          // temporal dark (read) noise is added on readout, around the black level.
          double e = mu_e, read = 0.0;
          if (o.noise) {
            const std::uint64_t stream = Mix64(kShotStream ^ (frame_key * 1024 + static_cast<std::uint64_t>(x)));
            e = PoissonFromBits(mu_e, CounterHash(seed, stream, 4 * pixel), CounterHash(seed, stream, 4 * pixel + 1)) + dsnu;
            read = o.dark_noise_e * NormalFromBits(CounterHash(seed, stream, 4 * pixel + 2), CounterHash(seed, stream, 4 * pixel + 3));
          }
          e = std::clamp(e, 0.0, o.full_well_e);
          double y = o.gain_dn_per_e * (e + read) + o.black_level_dn;
          if (o.gamma != 1.0) y = y_max * std::pow(std::clamp(y / y_max, 0.0, 1.0), 1.0 / o.gamma);
          sum += std::clamp(std::round(y), 0.0, y_max);
        }
        const double mean = sum / o.exposures_averaged;
        out.dn[pixel] = static_cast<std::uint16_t>(std::lround(mean * out_scale));
      }
    }
  };
  const int n = std::clamp(threads, 1, 64);
  ParallelForOrdered(static_cast<size_t>(n), n, [&](size_t t) {
    rows(height * static_cast<int>(t) / n, height * static_cast<int>(t + 1) / n);
  });
  return out;
}

}  // namespace sgcal
