// What the covariance of the 30 parameters (Table 2, identification frames)
// says, in parameter terms: standard deviations, correlations, the most
// correlated pairs, and the least observable directions (the covariance's
// eigenvectors of largest eigenvalue, i.e. the combinations of parameters the
// data determine worst), each named by its largest components. For a
// rank-deficient problem the directions are the information's null space.
#pragma once

#include <array>
#include <string>
#include <vector>

#include <Eigen/Core>
#include <nlohmann/json.hpp>

#include "scenes/identification.h"

namespace sgcal {

struct ParameterDirection {
  double std_m = 0.0;                                       // the standard deviation along it (0 in a null space)
  std::vector<std::pair<std::string, double>> components;   // largest |weight| first, the 5 largest (unit vector)
};

struct CorrelatedPair {
  std::string a, b;
  double correlation = 0.0;
};

struct ParameterUncertainty {
  int rank = 0;                                   // of the information on all unknowns (30 when full)
  double condition = 0.0;
  Eigen::Matrix<double, kNumParameters, kNumParameters> covariance_m2 =
      Eigen::Matrix<double, kNumParameters, kNumParameters>::Zero();  // zero when rank deficient
  std::vector<CorrelatedPair> strongest_correlations;  // |rho| >= 0.5, largest first, at most 10
  std::vector<ParameterDirection> least_observable;    // 3, worst first
  std::array<double, kNumParameters> std_m() const;
  nlohmann::json Json() const;                    // as the result file's "uncertainty"
  std::string Report() const;                     // lines for the full report
};

// From the full-rank covariance of the 30 parameters.
ParameterUncertainty UncertaintyFromCovariance(const Eigen::MatrixXd& covariance_m2, int rank, double condition);
// From the null space of a rank-deficient information matrix (its first 30 rows/columns are the parameters).
ParameterUncertainty UncertaintyFromNullSpace(const Eigen::MatrixXd& null_vectors, int rank, double condition);

}  // namespace sgcal
