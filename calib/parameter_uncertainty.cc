#include "calib/parameter_uncertainty.h"

#include <algorithm>
#include <cmath>
#include <numeric>

#include <Eigen/Eigenvalues>
#include <fmt/format.h>

namespace sgcal {
namespace {

ParameterDirection Named(const Eigen::VectorXd& v_in, double std_m) {
  const Eigen::VectorXd v = v_in.head(kNumParameters).normalized();
  std::vector<int> idx(kNumParameters);
  std::iota(idx.begin(), idx.end(), 0);
  std::stable_sort(idx.begin(), idx.end(), [&](int a, int b) { return std::abs(v(a)) > std::abs(v(b)); });
  // The sign is arbitrary: make the largest component positive.
  const double sign = v(idx[0]) < 0 ? -1.0 : 1.0;
  ParameterDirection d;
  d.std_m = std_m;
  for (int k = 0; k < 5; ++k) d.components.push_back({ParameterNames()[static_cast<size_t>(idx[static_cast<size_t>(k)])], sign * v(idx[static_cast<size_t>(k)])});
  return d;
}

}  // namespace

std::array<double, kNumParameters> ParameterUncertainty::std_m() const {
  std::array<double, kNumParameters> s{};
  for (int i = 0; i < kNumParameters; ++i) s[static_cast<size_t>(i)] = std::sqrt(std::max(0.0, covariance_m2(i, i)));
  return s;
}

ParameterUncertainty UncertaintyFromCovariance(const Eigen::MatrixXd& C, int rank, double condition) {
  ParameterUncertainty u;
  u.rank = rank;
  u.condition = condition;
  u.covariance_m2 = C.topLeftCorner(kNumParameters, kNumParameters);
  const auto s = u.std_m();
  for (int i = 0; i < kNumParameters; ++i)
    for (int j = i + 1; j < kNumParameters; ++j) {
      const double rho = u.covariance_m2(i, j) / (s[static_cast<size_t>(i)] * s[static_cast<size_t>(j)]);
      if (std::abs(rho) >= 0.5)
        u.strongest_correlations.push_back({ParameterNames()[static_cast<size_t>(i)], ParameterNames()[static_cast<size_t>(j)], rho});
    }
  std::stable_sort(u.strongest_correlations.begin(), u.strongest_correlations.end(),
                   [](const CorrelatedPair& a, const CorrelatedPair& b) { return std::abs(a.correlation) > std::abs(b.correlation); });
  if (u.strongest_correlations.size() > 10) u.strongest_correlations.resize(10);
  Eigen::SelfAdjointEigenSolver<Eigen::MatrixXd> eig(u.covariance_m2);
  for (int k = 0; k < 3; ++k) {
    const int col = kNumParameters - 1 - k;
    u.least_observable.push_back(Named(eig.eigenvectors().col(col), std::sqrt(std::max(0.0, eig.eigenvalues()(col)))));
  }
  return u;
}

ParameterUncertainty UncertaintyFromNullSpace(const Eigen::MatrixXd& null_vectors, int rank, double condition) {
  ParameterUncertainty u;
  u.rank = rank;
  u.condition = condition;
  for (long c = 0; c < null_vectors.cols() && u.least_observable.size() < 3; ++c)
    if (null_vectors.col(c).head(kNumParameters).norm() > 1e-6) u.least_observable.push_back(Named(null_vectors.col(c), 0.0));
  return u;
}

nlohmann::json ParameterUncertainty::Json() const {
  using nlohmann::json;
  json j = {{"rank", rank}, {"condition", std::isfinite(condition) ? json(condition) : json(nullptr)}};
  const bool full = rank == kNumParameters;
  if (full) {
    const auto s = std_m();
    json stds = json::object(), cov = json::array(), corr = json::array();
    for (int i = 0; i < kNumParameters; ++i) {
      stds[ParameterNames()[static_cast<size_t>(i)]] = s[static_cast<size_t>(i)];
      json crow = json::array(), rrow = json::array();
      for (int k = 0; k < kNumParameters; ++k) {
        crow.push_back(covariance_m2(i, k));
        rrow.push_back(covariance_m2(i, k) / (s[static_cast<size_t>(i)] * s[static_cast<size_t>(k)]));
      }
      cov.push_back(crow);
      corr.push_back(rrow);
    }
    j["parameters"] = ParameterNames();
    j["std_m"] = stds;
    j["covariance_m2"] = cov;
    j["correlation"] = corr;
    json pairs = json::array();
    for (const CorrelatedPair& p : strongest_correlations) pairs.push_back({{"a", p.a}, {"b", p.b}, {"correlation", p.correlation}});
    j["strongest_correlations"] = pairs;
  }
  json dirs = json::array();
  for (const ParameterDirection& d : least_observable) {
    json comp = json::array();
    for (const auto& [name, w] : d.components) comp.push_back({{"parameter", name}, {"weight", w}});
    dirs.push_back({{"std_m", d.std_m}, {"components", comp}});
  }
  j["least_observable"] = dirs;
  return j;
}

std::string ParameterUncertainty::Report() const {
  std::string s = fmt::format("  uncertainty: rank {}/{}, condition {:.3g}\n", rank, kNumParameters, condition);
  if (!strongest_correlations.empty()) {
    s += "  strongest correlations:";
    for (const CorrelatedPair& p : strongest_correlations) s += fmt::format(" {}-{} {:+.2f}", p.a, p.b, p.correlation);
    s += "\n";
  }
  for (const ParameterDirection& d : least_observable) {
    s += rank == kNumParameters ? fmt::format("  least observable, std {:.1f} um:", d.std_m * 1e6)
                                : std::string("  not observable (null space):");
    for (const auto& [name, w] : d.components) s += fmt::format(" {:+.2f} {}", w, name);
    s += "\n";
  }
  return s;
}

}  // namespace sgcal
