#include "vision/step_fit.h"

#include <algorithm>
#include <array>
#include <cmath>
#include <memory>

#include <Eigen/Dense>
#include <fmt/format.h>

#include "scenes/errors.h"

namespace sgcal {
namespace {

double Bilinear(const cv::Mat& img, double u, double v) {
  const int u0 = static_cast<int>(std::floor(u)), v0 = static_cast<int>(std::floor(v));
  if (u0 < 0 || v0 < 0 || u0 + 1 >= img.cols || v0 + 1 >= img.rows) return std::nan("");
  const double fu = u - u0, fv = v - v0;
  const double a = img.at<float>(v0, u0), b = img.at<float>(v0, u0 + 1), c = img.at<float>(v0 + 1, u0),
               d = img.at<float>(v0 + 1, u0 + 1);
  return (1 - fv) * ((1 - fu) * a + fu * b) + fv * ((1 - fu) * c + fu * d);
}

// g(z) = E[sqrt(max(z - T, 0))], T ~ N(0, 1), and g'(z), tabulated on [kZ0, kZ1] (step 1/128, cubic Hermite
// between nodes), asymptotic beyond (g = sqrt(z) (1 - 1/(8 z^2) - 15/(128 z^4)) + O(z^-5.5)): the unit-blur square-root
// ramp, Q(x; s) = sqrt(s) g(x / s).
constexpr double kZ0 = -8.0, kZ1 = 16.0, kDz = 1.0 / 128.0;
struct SqrtRampTable {
  std::vector<double> g, dg;
  SqrtRampTable() {
    const int n = static_cast<int>((kZ1 - kZ0) / kDz) + 1;
    g.resize(static_cast<size_t>(n));
    dg.resize(static_cast<size_t>(n));
    for (int i = 0; i < n; ++i) {
      const double z = kZ0 + i * kDz;
      // u = w^2: g = int_0^inf 2 w^2 phi(z - w^2) dw, g' = int 2 w^2 phi'(z - w^2) dw (Simpson).
      const double w0 = std::sqrt(std::max(0.0, z - 9.0)), w1 = std::sqrt(std::max(0.0, z + 9.0));
      const int m = 2000;
      const double h = (w1 - w0) / m;
      double sg = 0.0, sdg = 0.0;
      for (int k = 0; k <= m; ++k) {
        const double w = w0 + k * h, y = z - w * w;
        const double ph = 0.3989422804014327 * std::exp(-0.5 * y * y);
        const double c = (k == 0 || k == m) ? 1.0 : (k % 2 ? 4.0 : 2.0);
        sg += c * 2.0 * w * w * ph;
        sdg += c * 2.0 * w * w * (-y * ph);
      }
      g[static_cast<size_t>(i)] = sg * h / 3.0;
      dg[static_cast<size_t>(i)] = sdg * h / 3.0;
    }
  }
};

void SqrtRamp(double z, double* g, double* dg) {
  static const SqrtRampTable table;
  if (z <= kZ0) {
    *g = 0.0, *dg = 0.0;
    return;
  }
  if (z >= kZ1) {
    const double r = std::sqrt(z), z2 = z * z, z4 = z2 * z2;
    *g = r * (1.0 - 1.0 / (8.0 * z2) - 15.0 / (128.0 * z4));
    *dg = 0.5 / r * (1.0 + 3.0 / (8.0 * z2) + 105.0 / (128.0 * z4));
    return;
  }
  // Cubic Hermite on (g, g') at the nodes, and its exact derivative: the Jacobian is that of the value.
  const double f = (z - kZ0) / kDz;
  const auto i = static_cast<size_t>(f);
  const double t = f - static_cast<double>(i), t2 = t * t, t3 = t2 * t;
  const double g0 = table.g[i], g1 = table.g[i + 1], m0 = kDz * table.dg[i], m1 = kDz * table.dg[i + 1];
  *g = (2 * t3 - 3 * t2 + 1) * g0 + (t3 - 2 * t2 + t) * m0 + (-2 * t3 + 3 * t2) * g1 + (t3 - t2) * m1;
  *dg = ((6 * t2 - 6 * t) * g0 + (3 * t2 - 4 * t + 1) * m0 + (-6 * t2 + 6 * t) * g1 + (3 * t2 - 2 * t) * m1) / kDz;
}

// erf(x) by cubic Hermite interpolation on (erf, erf' = 2/sqrt(pi) exp(-x^2)) at nodes 1/256 apart on
// [-6, 6], +-1 beyond (1 - erf(6) = 2e-17): within h^4/384 max|erf^(4)| = 3e-12 of std::erf, 1.4-1.8x
// faster (glibc 2.36); the step fit's model evaluates it at every sample of every profile in every iteration (the
// blurred step's Jacobian, 2 phi / s, stays analytic).
constexpr double kErfX0 = -6.0, kErfX1 = 6.0, kErfDx = 1.0 / 256.0;
struct ErfTable {
  std::vector<double> f, df;
  ErfTable() {
    const int n = static_cast<int>(std::lround((kErfX1 - kErfX0) / kErfDx)) + 1;
    for (int i = 0; i < n; ++i) {
      const double x = kErfX0 + i * kErfDx;
      f.push_back(std::erf(x));
      df.push_back(1.1283791670955126 * std::exp(-x * x));
    }
  }
};

double TabulatedErf(double x) {
  static const ErfTable table;
  if (!(x > kErfX0)) return x <= kErfX0 ? -1.0 : x;  // (NaN stays NaN)
  if (x >= kErfX1) return 1.0;
  const double u = (x - kErfX0) / kErfDx;
  const auto i = static_cast<size_t>(u);
  const double t = u - static_cast<double>(i), t2 = t * t, t3 = t2 * t;
  return (2 * t3 - 3 * t2 + 1) * table.f[i] + (t3 - 2 * t2 + t) * kErfDx * table.df[i] +
         (-2 * t3 + 3 * t2) * table.f[i + 1] + (t3 - t2) * kErfDx * table.df[i + 1];
}

// Levenberg-Marquardt on the three common unknowns (delta, phi, b), each profile's four linear
// unknowns eliminated per profile (a 4x4 Schur complement), the Huber loss on each profile's
// residual norm by reweighting: the problem ceres::Solve had, without its general sparse
// machinery (which was most of the detector's time). Returns the robust cost (not finite: failed).
double SolveJoint(const std::vector<const ProfileCost*>& costs, size_t N, double huber, double span, double* line,
                  double* blur, std::vector<std::array<double, 4>>* profiles_io, double tolerance_px) {
  const size_t K = costs.size();
  auto& profiles = *profiles_io;
  // One evaluation of every profile at a point: residuals and Jacobians (kept, so that an accepted
  // step's evaluation also gives the next normal equations), and the robust cost
  // 1/2 sum_k rho(|r_k|^2): Ceres's HuberLoss on each profile's residual block as a whole (the
  // objective this fit has always had), i.e. least squares within a profile, and a profile whose
  // residual norm exceeds the scale (clutter, a misfit) weighted down as a whole.
  struct Evaluation {
    std::vector<double> r, J0, J1, J2;  // per profile k: r[k N + j], J0[2 (k N + j) + i], ...
    std::vector<double> weight;         // rho'(|r_k|^2)
    double cost = 0.0;
  };
  auto evaluate = [&](const double* g_line, const double* g_blur, const std::vector<std::array<double, 4>>& p,
                      Evaluation* e) {
    e->r.resize(K * N), e->J0.resize(2 * K * N), e->J1.resize(K * N), e->J2.resize(4 * K * N), e->weight.resize(K);
    e->cost = 0.0;
    for (size_t k = 0; k < K; ++k) {
      const double* params[3] = {g_line, g_blur, p[k].data()};
      double* jac[3] = {e->J0.data() + 2 * k * N, e->J1.data() + k * N, e->J2.data() + 4 * k * N};
      double* r = e->r.data() + k * N;
      if (!costs[k]->Evaluate(params, r, jac)) {
        e->cost = HUGE_VAL;
        return;
      }
      double s2 = 0.0;
      for (size_t j = 0; j < N; ++j) s2 += r[j] * r[j];
      const bool inlier = s2 <= huber * huber;
      e->weight[k] = inlier ? 1.0 : huber / std::sqrt(s2);
      e->cost += 0.5 * (inlier ? s2 : 2.0 * huber * std::sqrt(s2) - huber * huber);
    }
  };
  Evaluation current, trial_eval;
  evaluate(line, blur, profiles, &current);
  double cost = current.cost;
  double lambda = 1e-4;
  bool converged = false;
  std::vector<Eigen::Matrix4d> A_inv(K);
  std::vector<Eigen::Matrix<double, 4, 3>> B(K);
  std::vector<Eigen::Vector4d> bp(K);
  std::vector<std::array<double, 4>> trial_profiles(K);
  std::vector<Eigen::Matrix4d> A(K);
  std::vector<Eigen::Matrix<double, 4, 3>> Bk(K);
  for (int iteration = 0; iteration < 30 && !converged && std::isfinite(cost); ++iteration) {
    // Weighted normal equations per profile, at the current point.
    Eigen::Matrix3d C = Eigen::Matrix3d::Zero();
    Eigen::Vector3d bg = Eigen::Vector3d::Zero();
    for (size_t k = 0; k < K; ++k) {
      const double* r = current.r.data() + k * N;
      const double* J0 = current.J0.data() + 2 * k * N;
      const double* J1 = current.J1.data() + k * N;
      const double* J2 = current.J2.data() + 4 * k * N;
      Eigen::Matrix4d a = Eigen::Matrix4d::Zero();
      Eigen::Matrix<double, 4, 3> b = Eigen::Matrix<double, 4, 3>::Zero();
      Eigen::Vector4d rp = Eigen::Vector4d::Zero();
      Eigen::Matrix3d c = Eigen::Matrix3d::Zero();
      Eigen::Vector3d rg = Eigen::Vector3d::Zero();
      for (size_t j = 0; j < N; ++j) {
        const Eigen::Vector4d jp(J2[4 * j], J2[4 * j + 1], J2[4 * j + 2], J2[4 * j + 3]);
        const Eigen::Vector3d jg(J0[2 * j], J0[2 * j + 1], J1[j]);
        a.noalias() += jp * jp.transpose();
        b.noalias() += jp * jg.transpose();
        c.noalias() += jg * jg.transpose();
        rp += r[j] * jp;
        rg += r[j] * jg;
      }
      const double w = current.weight[k];
      A[k] = w * a;
      Bk[k] = w * b;
      bp[k] = w * rp;
      C.noalias() += w * c;
      bg += w * rg;
    }
    // Damped steps until one lowers the cost.
    for (int attempt = 0; attempt < 10; ++attempt) {
      Eigen::Matrix3d S = C + lambda * Eigen::Matrix3d(C.diagonal().cwiseMax(1e-12).asDiagonal());
      Eigen::Vector3d v = bg;
      for (size_t k = 0; k < K; ++k) {
        const Eigen::Matrix4d Ad = A[k] + lambda * Eigen::Matrix4d(A[k].diagonal().cwiseMax(1e-12).asDiagonal());
        A_inv[k] = Ad.inverse();
        B[k] = A_inv[k] * Bk[k];
        S.noalias() -= Bk[k].transpose() * B[k];
        v.noalias() -= B[k].transpose() * bp[k];
      }
      const Eigen::Vector3d dg = -S.ldlt().solve(v);
      double trial_line[2] = {line[0] + dg[0], line[1] + dg[1]};
      double trial_blur[1] = {blur[0] + dg[2]};
      double step_norm = dg.squaredNorm();
      for (size_t k = 0; k < K; ++k) {
        const Eigen::Vector4d dp = -(A_inv[k] * bp[k] + B[k] * dg);
        step_norm += dp.squaredNorm();
        for (int i = 0; i < 4; ++i) trial_profiles[k][static_cast<size_t>(i)] = profiles[k][static_cast<size_t>(i)] + dp[i];
      }
      double trial = HUGE_VAL;
      if (dg.allFinite()) {
        evaluate(trial_line, trial_blur, trial_profiles, &trial_eval);
        trial = trial_eval.cost;
      }
      if (trial < cost) {
        // Ceres's default function tolerance; or a step below tolerance_px (1e-6 px by default) along the whole line.
        converged = cost - trial <= 1e-6 * cost || std::abs(dg[0]) + span * std::abs(dg[1]) < tolerance_px;
        line[0] = trial_line[0];
        line[1] = trial_line[1];
        blur[0] = trial_blur[0];
        profiles.swap(trial_profiles);
        std::swap(current, trial_eval);
        cost = trial;
        lambda = std::max(lambda / 3.0, 1e-9);
        break;
      }
      lambda *= 4.0;
      if (lambda > 1e8 || step_norm < 1e-24) {
        converged = true;  // no step lowers the cost: at the minimum to working precision
        break;
      }
    }
  }
  return cost;
}

// The element at index size / 2 once sorted (reorders `v`, which must not be empty).
double UpperMedian(std::vector<double>* v) {
  const auto mid = v->begin() + static_cast<std::ptrdiff_t>(v->size() / 2);
  std::nth_element(v->begin(), mid, v->end());
  return *mid;
}

// Each profile's own edge: its offset eps_k from the joint line (e_k = delta + tau_k tan(phi) + eps_k) and its
// four linear unknowns fitted to that profile alone (the joint angle and blur), by Levenberg-Marquardt from the
// joint solution; Var eps_k = sigma_k^2 [(J^T J)^-1]_00, sigma_k^2 the profile's residual variance (at least the
// median profile's). `e` is the edge's offset along n0 (delta + tau tan(phi) + eps), so that it can be taken
// about any later line; usable false: its fit failed or left the profile (then it is left out).
struct ProfileEdge {
  double e = 0.0, var = HUGE_VAL;
  bool usable = true;
};
std::vector<ProfileEdge> ProfileEdges(const std::vector<const ProfileCost*>& costs, size_t N,
                                      const std::vector<double>& taus, const double* line, const double* blur,
                                      const std::vector<std::array<double, 4>>& profiles, double half_width) {
  const size_t K = costs.size();
  std::vector<double> h00(K, HUGE_VAL), s2(K, HUGE_VAL);
  std::vector<ProfileEdge> edges(K);
  std::vector<double> r(N), J0(2 * N), J1(N), J2(4 * N);
  for (size_t k = 0; k < K; ++k) {
    const double on_line = line[0] + taus[k] * std::tan(line[1]);
    edges[k].e = on_line;
    double e = 0.0;
    std::array<double, 4> p = profiles[k];
    auto eval = [&](double e_try, const std::array<double, 4>& p_try, bool jac) {
      const double l[2] = {line[0] + e_try, line[1]};
      const double* params[3] = {l, blur, p_try.data()};
      double* jacs[3] = {J0.data(), J1.data(), J2.data()};
      if (!costs[k]->Evaluate(params, r.data(), jac ? jacs : nullptr)) return HUGE_VAL;
      double c = 0.0;
      for (double v : r) c += v * v;
      return c;
    };
    double c = eval(e, p, true), lambda = 1e-3;
    Eigen::Matrix<double, 5, 5> H;
    bool converged = false;
    for (int it = 0; it < 20 && !converged && std::isfinite(c); ++it) {
      H.setZero();
      Eigen::Matrix<double, 5, 1> g = Eigen::Matrix<double, 5, 1>::Zero();
      for (size_t j = 0; j < N; ++j) {
        const Eigen::Matrix<double, 5, 1> jj(J0[2 * j], J2[4 * j], J2[4 * j + 1], J2[4 * j + 2], J2[4 * j + 3]);
        H.noalias() += jj * jj.transpose();
        g += r[j] * jj;
      }
      bool stepped = false;
      for (int attempt = 0; attempt < 8 && !stepped; ++attempt) {
        Eigen::Matrix<double, 5, 5> Hd = H;
        Hd.diagonal() += lambda * H.diagonal().cwiseMax(1e-12);
        const Eigen::Matrix<double, 5, 1> dx = -Hd.ldlt().solve(g);
        if (!dx.allFinite()) break;
        std::array<double, 4> pt = p;
        for (int i = 0; i < 4; ++i) pt[static_cast<size_t>(i)] += dx[i + 1];
        // With the Jacobian: an accepted trial's is the next iteration's (H and g are already built).
        const double ct = eval(e + dx[0], pt, true);
        if (ct < c) {
          e += dx[0], p = pt, c = ct;
          lambda = std::max(lambda / 3.0, 1e-9);
          stepped = true;
          converged = std::abs(dx[0]) < 1e-5;
        } else {
          lambda *= 4.0;
        }
      }
      if (!stepped) break;
    }
    if (!std::isfinite(c) || std::abs(line[0] + e) > half_width || std::abs(e) > half_width) {
      edges[k].usable = false;
      continue;
    }
    const Eigen::Matrix<double, 5, 5> Hinv = H.inverse();
    if (!Hinv.allFinite() || !(Hinv(0, 0) > 0.0)) continue;  // no information on its edge: kept, weightless
    edges[k].e = on_line + e, h00[k] = Hinv(0, 0), s2[k] = c / static_cast<double>(N - 5);
  }
  std::vector<double> finite;
  for (size_t k = 0; k < K; ++k)
    if (std::isfinite(s2[k])) finite.push_back(s2[k]);
  if (finite.size() < 3) return edges;
  const double s2_floor = UpperMedian(&finite);
  for (size_t k = 0; k < K; ++k)
    if (std::isfinite(h00[k])) edges[k].var = std::max(s2[k], s2_floor) * h00[k];
  return edges;
}

// A robust line through the profiles' edges (Tukey IRLS on eps_k / sd_k, eps_k about the current joint line,
// from it) keeps the profiles within `threshold` sd of it: one whose step is another edge (a floor edge along
// the outline, a shadow) sits far off the others, though the joint fit explains its intensities about as well as
// any (its line moves to do so). Returns the profiles to keep.
std::vector<char> ConsistentProfiles(const std::vector<ProfileEdge>& edges, const std::vector<double>& taus,
                                     const double* line, double threshold) {
  const size_t K = edges.size();
  std::vector<char> keep(K, 1);
  std::vector<double> eps(K), var(K);
  for (size_t k = 0; k < K; ++k) {
    keep[k] = edges[k].usable;
    eps[k] = edges[k].e - line[0] - taus[k] * std::tan(line[1]);
    var[k] = edges[k].var;
  }
  // The profiles' edges scatter more than their own residuals say (neighbouring samples share pixels, the
  // shading varies from profile to profile): their sd scaled by the robust scatter (1.4826 MAD) of eps_k / sd_k
  // about the joint line, when above 1.
  {
    std::vector<double> z;
    for (size_t k = 0; k < K; ++k)
      if (keep[k] && std::isfinite(var[k])) z.push_back(std::abs(eps[k]) / std::sqrt(var[k]));
    if (z.size() < 3) return keep;
    const double scale = std::max(1.0, 1.4826 * UpperMedian(&z));
    for (double& x : var) x *= scale * scale;
  }
  // Tukey IRLS for eps = u + v tau, from the joint line (u = v = 0).
  double u = 0.0, v = 0.0;
  constexpr double kTukey = 4.685;
  for (int it = 0; it < 20; ++it) {
    Eigen::Matrix2d A = Eigen::Matrix2d::Zero();
    Eigen::Vector2d b = Eigen::Vector2d::Zero();
    for (size_t k = 0; k < K; ++k) {
      if (!keep[k] || !std::isfinite(var[k])) continue;
      const double z = (eps[k] - u - v * taus[k]) / std::sqrt(var[k]);
      if (std::abs(z) >= kTukey) continue;
      const double t = 1.0 - (z / kTukey) * (z / kTukey);
      const double w = t * t / var[k];
      const Eigen::Vector2d x(1.0, taus[k]);
      A.noalias() += w * x * x.transpose();
      b += w * eps[k] * x;
    }
    const Eigen::Vector2d sol = A.ldlt().solve(b);
    if (!sol.allFinite()) break;
    const bool done = std::abs(sol[0] - u) + std::abs(sol[1] - v) * 100.0 < 1e-6;
    u = sol[0], v = sol[1];
    if (done) break;
  }
  for (size_t k = 0; k < K; ++k)
    if (keep[k] && std::isfinite(var[k]) && std::abs(eps[k] - u - v * taus[k]) > threshold * std::sqrt(var[k]))
      keep[k] = 0;
  return keep;
}

}  // namespace

double StepFitErf(double x) { return TabulatedErf(x); }

ProfileCost::ProfileCost(std::vector<double> offsets_px, std::vector<double> intensities, double tau_px, int inside)
    : d_(std::move(offsets_px)), I_(std::move(intensities)), tau_(tau_px), inside_(inside) {
  SGCAL_CHECK(d_.size() == I_.size() && !d_.empty(), "profile: offsets and intensities differ in size");
  SGCAL_CHECK(inside >= -1 && inside <= 1, "profile: inside must be -1, 0 or +1");
  set_num_residuals(static_cast<int>(d_.size()));
  mutable_parameter_block_sizes()->assign({2, 1, 4});
  // Evenly spaced offsets (every profile of RefineLineByStepFit): the Gaussian by recurrence.
  if (d_.size() >= 2) {
    step_ = d_[1] - d_[0];
    for (size_t j = 2; j < d_.size() && step_ > 0.0; ++j)
      if (std::abs(d_[j] - d_[0] - static_cast<double>(j) * step_) > 1e-12 * (1.0 + std::abs(d_[j]))) step_ = 0.0;
    if (!(step_ > 0.0)) step_ = 0.0;
  }
}

bool ProfileCost::Evaluate(double const* const* parameters, double* residuals, double** jacobians) const {
  const double* line = parameters[0];
  const double* blur = parameters[1];
  const double* p = parameters[2];
  const double tan_phi = std::tan(line[1]);
  const double e = line[0] + tau_ * tan_phi;
  const double s = std::abs(blur[0]) + 1e-3;
  const double ds_db = blur[0] < 0.0 ? -1.0 : 1.0;
  // exp(-z_j^2 / 2) at z_j = z_0 + j h (evenly spaced offsets): E_{j+1} = E_j F_j, F_j = exp(-z_j h - h^2 / 2),
  // F_{j+1} = F_j exp(-h^2): three exp() per profile instead of one per sample, each product within a few
  // ulp (~1e-15 relative over a profile). Directly where the recurrence could under- or overflow.
  const double hz = step_ / s, z_first = (d_.front() - e) / s, z_last = (d_.back() - e) / s;
  const bool recurrence = step_ > 0.0 && hz <= 5.0 && std::abs(z_first) <= 30.0 && std::abs(z_last) <= 30.0;
  double gauss = 0.0, factor = 0.0, factor_ratio = 0.0;
  if (recurrence) {
    gauss = std::exp(-0.5 * z_first * z_first);
    factor = std::exp(-z_first * hz - 0.5 * hz * hz);
    factor_ratio = std::exp(-hz * hz);
  }
  for (size_t j = 0; j < d_.size(); ++j) {
    const double x = d_[j] - e, z = x / s;
    const double step = TabulatedErf(z / M_SQRT2);  // the blurred step; Phi = (1 + step) / 2
    const double Phi = 0.5 * (1.0 + step);
    double phi;
    if (recurrence) {
      phi = 0.3989422804014327 * gauss;
      gauss *= factor;
      factor *= factor_ratio;
    } else {
      phi = 0.3989422804014327 * std::exp(-0.5 * z * z);
    }
    const double ramp_pos = x * Phi + s * phi, ramp_neg = -x * (1.0 - Phi) + s * phi;
    double q = 0.0, dq_dx = 0.0, dq_ds = 0.0;
    if (inside_) {
      // The square-root ramp on the leg's side, Q(inside x; s) = sqrt(s) g(inside z).
      double g, dg;
      SqrtRamp(inside_ * z, &g, &dg);
      const double rs = std::sqrt(s);
      q = rs * g;
      dq_dx = inside_ * dg / rs;
      dq_ds = (0.5 * g - inside_ * z * dg) / rs;
    }
    // The leg's side: the square-root ramp instead of the linear one.
    double b2 = ramp_pos, b3 = ramp_neg, d2x = Phi, d3x = Phi - 1.0, d2s = phi, d3s = phi;
    if (inside_ > 0) b2 = q, d2x = dq_dx, d2s = dq_ds;
    if (inside_ < 0) b3 = q, d3x = dq_dx, d3s = dq_ds;
    residuals[j] = p[0] + p[1] * step + p[2] * b2 + p[3] * b3 - I_[j];
    if (!jacobians) continue;
    // d step/dx = 2 phi / s, d step/ds = -2 phi z / s; d R+/dx = Phi, d R-/dx = Phi - 1, d R+-/ds = phi.
    const double dr_dx = p[1] * 2.0 * phi / s + p[2] * d2x + p[3] * d3x;
    const double dr_ds = -p[1] * 2.0 * phi * z / s + p[2] * d2s + p[3] * d3s;
    if (jacobians[0]) {
      jacobians[0][2 * j] = -dr_dx;
      jacobians[0][2 * j + 1] = -dr_dx * tau_ * (1.0 + tan_phi * tan_phi);
    }
    if (jacobians[1]) jacobians[1][j] = dr_ds * ds_db;
    if (jacobians[2]) {
      jacobians[2][4 * j] = 1.0;
      jacobians[2][4 * j + 1] = step;
      jacobians[2][4 * j + 2] = b2;
      jacobians[2][4 * j + 3] = b3;
    }
  }
  return true;
}

std::string StepFitOptions::Validate() const {
  if (!(half_width_px > 0.0 && half_width_px <= 100.0)) return fmt::format("half_width_px: expected in (0, 100], got {}", half_width_px);
  if (!(inside_half_width_px == 0.0 || (inside_half_width_px >= 1.0 && inside_half_width_px <= half_width_px)))
    return fmt::format("inside_half_width_px: expected 0 or in [1, {}] (half_width_px), got {}", half_width_px,
                       inside_half_width_px);
  // Bounded below so that a profile holds at most a few hundred samples and a line a few thousand profiles per px.
  if (!(sample_step_px >= 0.01 && sample_step_px <= half_width_px))
    return fmt::format("sample_step_px: expected in [0.01, {}] (half_width_px), got {}", half_width_px, sample_step_px);
  if (!(profile_spacing_px >= 0.1 && profile_spacing_px <= 1000.0))
    return fmt::format("profile_spacing_px: expected in [0.1, 1000], got {}", profile_spacing_px);
  if (!(huber_scale > 0.0)) return fmt::format("huber_scale: expected > 0, got {}", huber_scale);
  if (!(initial_blur_px > 0.0 && std::isfinite(initial_blur_px)))
    return fmt::format("initial_blur_px: expected finite and > 0, got {}", initial_blur_px);
  if (!(profile_consistency_sd >= 0.0 && profile_consistency_sd <= 1000.0))
    return fmt::format("profile_consistency_sd: expected in [0, 1000], got {}", profile_consistency_sd);
  if (profile_consistency_rounds < 0 || profile_consistency_rounds > 100)
    return fmt::format("profile_consistency_rounds: expected in [0, 100], got {}", profile_consistency_rounds);
  if (!(tolerance_px > 0.0 && tolerance_px <= 0.1))
    return fmt::format("tolerance_px: expected in (0, 0.1], got {}", tolerance_px);
  return "";
}

std::optional<StepFit> RefineLineByStepFit(const cv::Mat& image, const Eigen::Vector3d& l0, const Vec2& from,
                                           const Vec2& to, const StepFitOptions& o,
                                           const std::function<bool(const Vec2&)>& usable, int leg_side,
                                           const StepFit* warm) {
  SGCAL_CHECK(leg_side >= -1 && leg_side <= 1, "step fit: leg_side must be -1, 0 or +1");
  const std::string invalid = o.Validate();
  SGCAL_CHECK(invalid.empty(), "step fit options: " + invalid);
  const int inside = o.square_root_ramp ? leg_side : 0;  // the side of the square-root ramp, 0: none
  const Vec2 n0(l0.x(), l0.y());
  const Vec2 t0(-n0.y(), n0.x());
  // Reference point: the middle of the stretch, on the initial line.
  Vec2 p0 = 0.5 * (from + to);
  p0 -= (n0.dot(p0) + l0.z()) * n0;
  const double half = 0.5 * t0.dot(to - from);
  const double span = std::abs(half);
  std::vector<double> offsets;
  // The sampled window [-lo, hi] along n0: shorter on the leg's side with inside_half_width_px.
  const double reach_in = o.inside_half_width_px > 0.0 && leg_side != 0
                              ? std::min(o.inside_half_width_px, o.half_width_px) : o.half_width_px;
  const double lo = leg_side < 0 ? reach_in : o.half_width_px, hi = leg_side > 0 ? reach_in : o.half_width_px;
  for (double d = -lo; d <= hi + 1e-9; d += o.sample_step_px) offsets.push_back(d);
  const auto outside_window = [&](double delta) { return !(delta >= -lo && delta <= hi); };
  double line[2] = {0.0, 0.0};
  double blur[1] = {o.initial_blur_px};
  std::vector<std::array<double, 4>> profiles;
  std::vector<double> taus;
  std::vector<std::vector<double>> samples;
  for (double tau = -span; tau <= span; tau += o.profile_spacing_px) {
    if (usable && !usable(p0 + tau * t0)) continue;
    std::vector<double> I;
    bool ok = true;
    for (double d : offsets) {
      const Vec2 q = p0 + tau * t0 + d * n0;
      const double v = Bilinear(image, q.x(), q.y());
      if (std::isnan(v)) { ok = false; break; }
      I.push_back(v);
    }
    if (!ok) continue;
    taus.push_back(tau);
    samples.push_back(std::move(I));
  }
  if (samples.size() < 10) return std::nullopt;
  const size_t N = offsets.size();
  std::vector<std::unique_ptr<ProfileCost>> owned;  // not movable (a ceres::CostFunction)
  std::vector<const ProfileCost*> costs;
  profiles.resize(samples.size());
  // A warm start inside this window: the other fit's unknowns, each profile's by its position along the line.
  const bool warm_inside = warm && std::isfinite(warm->delta_px) && !outside_window(warm->delta_px) &&
                           warm->profile_taus.size() == warm->profile_unknowns.size();
  if (warm_inside) line[0] = warm->delta_px, line[1] = warm->phi_rad, blur[0] = warm->blur_parameter;
  for (size_t k = 0; k < samples.size(); ++k) {
    const auto& I = samples[k];
    profiles[k] = {0.5 * (I.front() + I.back()), 0.5 * (I.back() - I.front()), 0.0, 0.0};
    if (warm_inside) {
      const auto at = std::lower_bound(warm->profile_taus.begin(), warm->profile_taus.end(), taus[k] - 1e-9);
      if (at != warm->profile_taus.end() && std::abs(*at - taus[k]) <= 1e-9)
        profiles[k] = warm->profile_unknowns[static_cast<size_t>(at - warm->profile_taus.begin())];
    }
    owned.push_back(std::make_unique<ProfileCost>(offsets, I, taus[k], inside));
    costs.push_back(owned.back().get());
  }
  double cost = SolveJoint(costs, N, o.huber_scale, span, line, blur, &profiles, o.tolerance_px);
  int rejected = 0;
  // Profiles inconsistent with the others left out and the line refitted, while some are (at most
  // `profile_consistency_rounds` times, keeping at least 10 and half of them); a refit that fails keeps the last.
  // The profiles' own edges are fitted once, at the first joint line (a refit moves the line by a fraction of a
  // pixel, which changes them by as much to first order: they are taken about each new line).
  std::vector<ProfileEdge> edges;
  if (o.profile_consistency_sd > 0.0 && o.profile_consistency_rounds > 0 && std::isfinite(cost))
    edges = ProfileEdges(costs, N, taus, line, blur, profiles, o.half_width_px);
  for (int round = 0; round < o.profile_consistency_rounds && !edges.empty() && std::isfinite(cost); ++round) {
    const std::vector<char> keep = ConsistentProfiles(edges, taus, line, o.profile_consistency_sd);
    std::vector<const ProfileCost*> kept_costs;
    std::vector<std::array<double, 4>> kept_profiles;
    std::vector<double> kept_taus;
    std::vector<ProfileEdge> kept_edges;
    for (size_t k = 0; k < keep.size(); ++k)
      if (keep[k])
        kept_costs.push_back(costs[k]), kept_profiles.push_back(profiles[k]), kept_taus.push_back(taus[k]),
            kept_edges.push_back(edges[k]);
    const size_t out = costs.size() - kept_costs.size();
    if (out == 0 || kept_costs.size() < 10 || 2 * kept_costs.size() < samples.size()) break;
    double kept_line[2] = {line[0], line[1]}, kept_blur[1] = {blur[0]};
    const double kept_cost =
        SolveJoint(kept_costs, N, o.huber_scale, span, kept_line, kept_blur, &kept_profiles, o.tolerance_px);
    if (!std::isfinite(kept_cost) || !std::isfinite(kept_line[0]) || outside_window(kept_line[0])) break;
    cost = kept_cost, line[0] = kept_line[0], line[1] = kept_line[1], blur[0] = kept_blur[0];
    costs.swap(kept_costs), profiles.swap(kept_profiles), taus.swap(kept_taus), edges.swap(kept_edges);
    rejected += static_cast<int>(out);
  }
  if (!std::isfinite(cost) || !std::isfinite(line[0]) || outside_window(line[0])) return std::nullopt;
  StepFit fit;
  // Back to (a, b, c): rotate the normal by phi, through p0 + delta n0.
  const double c = std::cos(line[1]), s = std::sin(line[1]);
  const Vec2 n = c * n0 - s * t0;  // the edge e = delta + tau tan(phi) along n0 has this normal
  const Vec2 p = p0 + line[0] * n0;
  fit.line = Eigen::Vector3d(n.x(), n.y(), -n.dot(p));
  fit.blur_px = std::abs(blur[0]);
  fit.profiles = static_cast<int>(profiles.size());
  fit.rejected_profiles = rejected;
  for (const auto& pk : profiles) fit.jump_grey += 2.0 * std::abs(pk[1]) / static_cast<double>(profiles.size());
  fit.rms_grey = std::sqrt(2.0 * cost / static_cast<double>(profiles.size() * offsets.size()));
  fit.delta_px = line[0], fit.phi_rad = line[1], fit.blur_parameter = blur[0];
  fit.profile_taus = taus;
  fit.profile_unknowns = profiles;
  return fit;
}

}  // namespace sgcal
