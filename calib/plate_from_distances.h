// Six joint centres of one plate in its identification frame from measured
// distances between pairs of them (paper eq. 7-9; reused for the effector,
// section 3.3).
//
// The frame puts P1 at the origin, P3 on its x axis and P5 in its xy-plane,
// which leaves 12 unknowns (x2 y2 z2 x3 x4 y4 z4 x5 y5 x6 y6 z6, Table 2).
// Each camera placement alpha that sees the leg set Q_alpha gives, for every
// pair (j, g) of Q_alpha, the distance d_jg measured in its camera frame; the
// plate minimises
//   C = sum_alpha sum_{(j,g) in Q_alpha, g>j} ( d_jg,alpha - |P_j - P_g| )^2    (eq. 9)
// with Ceres (Levenberg-Marquardt, optional robust loss), starting from the a
// priori plate. Identifiability (eq. 8 and section 3.2.2): at least 12
// equations and every joint in at least one pair.
// Distances do not see handedness: the mirror image of the plate through its
// xy-plane (z2, z4, z6 -> -z) fits them exactly, and for a nearly planar
// plate partial flips (one z negated) are local minima close to the truth.
// So the solve starts from the a priori plate with each sign pattern of
// (z2, z4, z6) and keeps the lowest cost; then, of the solution and its
// mirror, it keeps the one that a proper rotation (det +1, Kabsch) maps best
// onto the measured 3-D joint positions of each placement (the camera frames
// are right-handed), or, without such data, the one nearer the a priori plate.
#pragma once

#include <array>
#include <optional>
#include <string>
#include <vector>

#include <Eigen/Core>
#include <ceres/ceres.h>

#include "scenes/geometry.h"

namespace sgcal {

struct PairDistance {
  int j = 0, g = 0;          // joints 1..6, j < g
  int placement = 0;         // camera placement it was measured from
  double distance_m = 0.0;
};

// The 12 plate parameters <-> the six joint centres.
using PlateParameters = std::array<double, 12>;
PerLeg<Vec3> JointsFromPlateParameters(const PlateParameters& p);
PlateParameters PlateParametersFromJoints(const PerLeg<Vec3>& joints_in_id_frame);

// Templated residual of one distance equation (eq. 9), for autodiff.
struct PairDistanceResidual {
  PairDistanceResidual(int j, int g, double distance_m) : j_(j), g_(g), d_(distance_m) {}
  template <typename T>
  static void Joint(const T* p, int joint, T out[3]) {
    const T zero(0.0);
    switch (joint) {
      case 1: out[0] = zero; out[1] = zero; out[2] = zero; break;
      case 2: out[0] = p[0]; out[1] = p[1]; out[2] = p[2]; break;
      case 3: out[0] = p[3]; out[1] = zero; out[2] = zero; break;
      case 4: out[0] = p[4]; out[1] = p[5]; out[2] = p[6]; break;
      case 5: out[0] = p[7]; out[1] = p[8]; out[2] = zero; break;
      default: out[0] = p[9]; out[1] = p[10]; out[2] = p[11]; break;
    }
  }
  template <typename T>
  bool operator()(const T* p, T* residual) const {
    T a[3], b[3];
    Joint(p, j_, a);
    Joint(p, g_, b);
    const T dx = a[0] - b[0], dy = a[1] - b[1], dz = a[2] - b[2];
    residual[0] = T(d_) - sqrt(dx * dx + dy * dy + dz * dz);
    return true;
  }
  static ceres::CostFunction* Create(int j, int g, double distance_m);

 private:
  int j_, g_;
  double d_;
};

// Robust losses on the residuals (ceres::HuberLoss, ceres::CauchyLoss).
enum class RobustLoss { kNone, kHuber, kCauchy };
const char* ToString(RobustLoss loss);                       // "none", "huber", "cauchy"
std::optional<RobustLoss> ParseRobustLoss(const std::string& name);  // nothing for another word

struct SolverOptions {
  RobustLoss loss = RobustLoss::kNone;
  double loss_scale_m = 1e-4;    // where the robust loss starts to bend
  int max_iterations = 500;
  std::string Validate() const;
};

// What one least-squares step did (shared by eq. 9 and eq. 11).
struct StepSummary {
  std::string name;
  int parameters = 0;
  int residuals = 0;
  double initial_cost = 0.0;     // Ceres cost, 0.5 sum r^2
  double final_cost = 0.0;
  int iterations = 0;
  bool converged = false;
  std::string termination;
  double rms_m = 0.0;            // residual RMS at the solution
  int rank = 0;                  // numerical rank of the Jacobian at the solution
  double condition = 0.0;        // sigma_max / sigma_min of the Jacobian
  std::vector<double> std_m;     // per-parameter standard deviation (covariance from J and rms), empty if singular
  std::vector<std::string> outliers;  // residuals far beyond the rest, named
  std::string notes;             // how local minima and the mirror ambiguity were settled
  double seconds = 0.0;
  std::string BriefReport() const;
  std::string FullReport() const;
};

// Refuses (InputError) when eq. 8 or the every-joint condition fails, naming
// what is missing; RunError when the solve does not converge.
// One rigid view of some joints: joint index (1..6) -> position in that view's frame.
using JointView = std::vector<std::pair<int, Vec3>>;

PerLeg<Vec3> PlateFromDistances(const std::vector<PairDistance>& distances, const PerLeg<Vec3>& initial_in_id_frame,
                                const SolverOptions& options, const std::string& plate_name, StepSummary* summary,
                                const std::vector<JointView>& views = {});

// RMS distance after the best proper rigid motion (Kabsch, det +1) mapping
// `plate` (id frame) onto each view; mean over the views.
double ProperRigidFitRms(const PerLeg<Vec3>& plate, const std::vector<JointView>& views);

// The robust loss at `scale` (kNone -> nullptr; owned by the problem it is given to).
ceres::LossFunction* MakeLoss(RobustLoss loss, double scale);

// The Levenberg-Marquardt settings both paper steps use (dense QR, tight
// tolerances, one thread, silent).
ceres::Solver::Options LeastSquaresSolverOptions(int max_iterations);

// Numerical rank, condition and covariance-based standard deviations of a
// solved ceres::Problem (helper shared by the steps).
void FillRankAndCovariance(ceres::Problem& problem, double* parameters, int n, int residuals, StepSummary* s);

}  // namespace sgcal
