// The camera sensor model (parameters and equations in scenes/sensor.h):
// defocus PSF and vignetting on the radiance, then per exposure photon shot
// noise, dark noise, fixed-pattern PRNU/DSNU, full-well clipping, gain,
// response curve and quantisation; N exposures averaged.
//
// Random numbers come from CounterHash keyed on (seed, frame key, exposure,
// pixel), one 64-bit word per normal (the ziggurat NormalFromBits), so an
// image is the same bytes on every machine and for any number of threads.
#pragma once

#include <cstdint>
#include <vector>

#include "scenes/sensor.h"

namespace sgcal {

struct SensorImage {
  int width = 0, height = 0;
  int bits = 8;                      // bit depth of `dn`'s values
  std::vector<std::uint16_t> dn;     // row-major, v down
};

// `luminance` is the renderer's output (row-major, width x height).
// `threads` only splits the work; the result does not depend on it.
SensorImage ApplySensor(const std::vector<float>& luminance, int width, int height, const SensorOptions& options,
                        std::uint64_t seed, std::uint64_t frame_key, int threads = 1);

// The mean digital signal (DN, float, not quantised, no noise): defocus,
// vignetting, exposure, QE, gain and black level as ApplySensor, with full-well
// clipping and without the fixed patterns. For detector evaluations.
std::vector<float> MeanSignalDn(const std::vector<float>& luminance, int width, int height, const SensorOptions& options);

// Bit depth of the stored image: the sensor's, or 16 when several exposures
// are averaged (the mean is kept to 1/2^(16-bits) DN instead of rounding it away).
int StoredBits(const SensorOptions& options);

// Poisson sample with mean `mean` from one 64-bit word (inversion of the CDF
// for small means; above 64, the nearest integer of a normal with the exact
// mean and variance, drawn by NormalFromBits).
double PoissonFromBits(double mean, std::uint64_t bits);

}  // namespace sgcal
