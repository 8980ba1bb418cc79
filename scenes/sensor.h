// Parameters of the camera sensor model (render/sensor_model.h implements it).
//
// Linear EMVA 1288 model for one pixel and one exposure:
//   photons      mu_p = exposure_photons * V(r) * Y   (Y: scene luminance, V: vignetting)
//   electrons    e    = min(Poisson(qe * mu_p * (1 + PRNU)) + DSNU, full_well_e)
//   digital      y    = clip(round(response(gain * (e + N(0, dark_noise_e)) + black_level)), 0, 2^bits - 1)
// so, away from clipping, mean y = gain (qe mu_p) + black_level and temporal
// variance = gain^2 (dark_noise_e^2 + qe mu_p) + 1/12 (quantisation).
// PRNU and DSNU are fixed patterns (the same in every frame of a dataset).
#pragma once

#include <string>

namespace sgcal {

struct SensorOptions {
  bool enabled = true;               // false: no sensor at all (flat shading always skips it)
  double exposure_photons = 12000;   // photons per pixel per unit luminance during the exposure
  double quantum_efficiency = 0.6;   // electrons per photon
  double full_well_e = 10000;
  double dark_noise_e = 8;           // temporal dark (read) noise, electrons rms
  double dsnu_e = 1.5;               // dark signal non-uniformity, electrons rms
  double prnu = 0.005;               // photo response non-uniformity, relative rms
  double gain_dn_per_e = 0.0255;     // K: DN per electron (8-bit full scale at 10 ke-)
  double black_level_dn = 4;
  int bits = 8;                      // 8, 10, 12 or 16
  double gamma = 1.0;                // response curve y = ymax (x / ymax)^(1/gamma); 1 = linear (EMVA)
  double vignetting = 0.15;          // relative loss at the image corner: V(r) = 1 - v (r / r_corner)^2
  double defocus_sigma_px = 0.6;     // Gaussian PSF applied to the radiance
  int exposures_averaged = 1;        // shots averaged into one image (the paper averages 10)
  bool noise = true;                 // false: the mean signal only (quantised)

  std::string Validate() const;  // empty when usable
};

}  // namespace sgcal
