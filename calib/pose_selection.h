// Pose selection (`sgcal plan-poses`): choose T platform poses whose
// calibration is best determined, by the D-optimality index of method ml's
// Cramer-Rao bound (calib/bundle_adjustment.h).
//
// For a design of poses S the Fisher information of the 30 parameters is
//   F(S) = Schur_cameras( sum_{k in S} I_k ),
// I_k the information pose k's whitened outline planes and leg lengths give on
// the parameters and camera poses with its own effector pose eliminated
// (PoseInformation), under the paper protocol's noise (Table 1, the
// `SimulationOptions` noise model, every observed leg seen from every
// placement). The index is log det F(S) (D-optimal: the smallest volume of the
// parameters' confidence ellipsoid; every parameter is in metres). Candidates
// are poses of the scene's workspace: extreme leg lengths (the paper's plan,
// bands of 10 % and 30 % of the stroke) and random poses around home. Greedy:
// add the candidate that raises the index most (a 1e-9 ridge makes the first,
// singular steps comparable), then exchange passes (Fedorov): swap a chosen
// pose for a candidate while that raises the index.
#pragma once

#include <array>
#include <cstdint>
#include <functional>
#include <string>
#include <vector>

#include "calib/simulation.h"

namespace sgcal {

struct PoseSelectionOptions {
  int count = 15;            // T
  int candidates = 3000;     // workspace poses to choose from
  int exchange_passes = 4;   // Fedorov exchange passes after the greedy start
  SimulationOptions noise;   // noise model (reading, Table 1, shots, encoder noise, axis point)
  std::string Validate() const;
};

struct PoseSelectionResult {
  std::vector<Iso3> poses;                       // T_base_effector, in the order chosen
  std::array<double, kNumParameters> std_m{};    // the bound's standard deviations for them
  double log_det = 0.0;                          // D-optimality index
  // The paper's plan of the same size (extreme leg lengths, the given seed), for comparison.
  std::array<double, kNumParameters> reference_std_m{};
  double reference_log_det = 0.0;
  int candidates = 0, exchanges = 0;
  // Geometric means over the 30 parameters.
  double GeometricMeanStd() const;
  double ReferenceGeometricMeanStd() const;
};

// InputError for bad options or a scene whose cameras see too little;
// RunError when the workspace yields too few candidates.
PoseSelectionResult SelectPoses(const Scene& scene, std::uint64_t seed, const PoseSelectionOptions& options,
                                const std::function<void(int, int)>& progress = {});

}  // namespace sgcal
