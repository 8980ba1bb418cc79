#include "pipeline/calibrate_command.h"

#include <cstdio>
#include <memory>
#include <string>

#include <fmt/format.h>

#include "calib/calibration_report.h"
#include "calib/measurements.h"
#include "calib/paper_calibration.h"
#include "calib/solution_check.h"
#include "io/json_file.h"
#include "io/output_dir.h"
#include "pipeline/log.h"
#include "scenes/default_scene.h"
#include "scenes/errors.h"
#include "scenes/scene_yaml.h"

namespace sgcal {
namespace {

struct CalibrateArgs {
  std::string observations, scene_file, out, axis_point = "ls", loss = "none", method = "paper",
              ml_weighting = "auto";
  double loss_scale_um = 100.0;
  int max_iterations = 500;
  double outlier_threshold = 5.0;
  bool full_report = false, ml_outline_bias = false, ml_radius = false, strict = false, no_self_check = false;
};

void RunCalibrate(const CalibrateArgs& a) {
  PrepareOutputFile(a.out, "--out", {a.observations, a.scene_file});
  const Scene scene = a.scene_file.empty() ? DefaultScene() : LoadSceneFile(a.scene_file);
  CalibrationOptions o;
  o.method = *ParseCalibrationMethod(a.method);  // the option checks the word
  o.axis_point = ParseAxisPoint(a.axis_point);
  o.solver.loss = *ParseRobustLoss(a.loss);
  o.solver.loss_scale_m = a.loss_scale_um * 1e-6;
  o.solver.max_iterations = a.max_iterations;
  o.joint_centre.outlier_threshold = a.outlier_threshold;
  o.ml.weighting = *ParsePlaneWeighting(a.ml_weighting);
  o.ml.estimate_outline_bias = a.ml_outline_bias;
  o.ml.estimate_radius = a.ml_radius;
  if (std::string e = o.Validate(); !e.empty()) throw InputError("calibrate: " + e);
  LogInfo("calibrating from {} with the a priori model of scene '{}' (method {}, axis point M_{})", a.observations,
          scene.name, a.method, a.axis_point);
  const std::vector<PlacementMeasurements> measurements = LoadMeasurements(a.observations, scene, o.axis_point);
  const CalibrationSummary s = Calibrate(measurements, scene.platform, o, a.observations);
  if (a.full_report)
    std::fprintf(stderr, "%s", s.FullReport().c_str());
  else
    LogDebug("{}", s.FullReport());
  // Does the result make sense? No truth needed (calib/solution_check.h).
  SolutionCheckOptions check_options;
  check_options.ml = o.ml;
  check_options.check_consistency = !a.no_self_check;
  if (!a.no_self_check) LogInfo("calibrate: checking the result against the data (likelihood-ratio self-check)");
  const SolutionCheck check = CheckSolution(measurements, scene.platform, s.identified, s.ml, check_options);
  nlohmann::json result = CalibrationResultJson(s);
  result["verdict"] = ToString(check.verdict);
  result["check"] = check.Json();
  WriteTextFileAtomic(a.out, result.dump(2) + "\n");
  std::printf("%s: %s\n", a.out.c_str(), s.BriefReport().c_str());
  std::printf("verdict: %s\n", check.Verdict().c_str());
  for (const PlacementReport& p : s.placements)
    for (const JointCentreFit& f : p.joints)
      if (f.verdict == ClearanceVerdict::kClearance || f.verdict == ClearanceVerdict::kPossibleClearance || !f.outlier_poses.empty())
        std::printf("  placement %d, joint A%d: %s (distance RMS %.1f um, noise predicts %.1f um)%s\n", p.placement, f.leg,
                    ToString(f.verdict), f.rms_m * 1e6, f.expected_rms_m * 1e6,
                    f.outlier_poses.empty() ? "" : fmt::format(", {} outlier poses left out", f.outlier_poses.size()).c_str());
  for (const JointClearanceTest& t : s.clearance)
    if (t.clearance)
      std::printf("  joint A%d: clearance (eq. 6 distances: chi2 %.1f on %d dof over %d placements, p = %.2g)\n", t.leg,
                  t.chi2, t.dof, t.placements, t.p_value);
  std::fflush(stdout);
  if (check.verdict == SolutionVerdict::kImplausible)
    throw RunError(fmt::format("calibrate: the result is implausible (written to {} for inspection, \"verdict\": "
                               "\"implausible\"): {}",
                               a.out, check.Verdict()));
  if (a.strict && check.verdict == SolutionVerdict::kInconsistent)
    throw RunError(fmt::format("calibrate --strict: the result is inconsistent with the data (written to {} for "
                               "inspection): {}",
                               a.out, check.Verdict()));
}

}  // namespace

void AddCalibrateCommand(CLI::App& app) {
  auto a = std::make_shared<CalibrateArgs>();
  CLI::App* cmd = app.add_subcommand(
      "calibrate",
      "Identify the 30 kinematic parameters (Table 2, identification frames) from leg observations, with the paper's "
      "method (default: joint centres per camera (eq. 6) with a joint-clearance check, base joints from distances (eq. 7-9), "
      "encoder offsets (eq. 10-11), effector joints) or --method ml (outline planes and leg lengths). The a priori model "
      "comes from --scene.");
  cmd->add_option("--observations", a->observations, "Observations file (sgcal-observations JSON)")->required();
  cmd->add_option("--scene", a->scene_file, "Scene with the a priori model and camera placements (default: built-in 'deltalab')");
  cmd->add_option("--out", a->out, "Result file to write (sgcal-calibration JSON)")->required();
  cmd->add_option("--method", a->method,
                  "paper (default: sections 3.2-3.3, through the axes) or ml (maximum likelihood on the outline planes "
                  "and leg lengths, docs/calibration.md)")
      ->check(CLI::IsMember({"paper", "ml"}));
  cmd->add_option("--axis-point", a->axis_point, "Axis point fed to eq. 6: ls (default, M_LS) or svd (M_SVD)")
      ->check(CLI::IsMember({"ls", "svd"}));
  cmd->add_option("--loss", a->loss, "Robust loss for eq. 9 and 11: none (default), huber or cauchy")
      ->check(CLI::IsMember({"none", "huber", "cauchy"}));
  cmd->add_option("--loss-scale-um", a->loss_scale_um, "Where the robust loss bends, in micrometres (default 100)")
      ->check(CLI::Range(1e-3, 1e6));
  cmd->add_option("--max-iterations", a->max_iterations, "Solver iteration limit per start (default 500)")
      ->check(CLI::Range(1, 100000));
  cmd->add_option("--outlier-threshold", a->outlier_threshold,
                  "Eq. 6: axes farther than this many sigmas from the joint centre are reported and left out (default 5, 0 keeps all)")
      ->check(CLI::Range(0.0, 1e6));
  cmd->add_option("--ml-weighting", a->ml_weighting,
                  "Method ml: weight each leg observation's four plane residuals jointly by the covariance the "
                  "observations carry (covariance), all alike with one robust sigma (isotropic), or auto (the default: "
                  "covariance for simulated observations, isotropic for a detector's; docs/calibration.md)")
      ->check(CLI::IsMember({"auto", "covariance", "isotropic"}));
  cmd->add_flag("--ml-outline-bias", a->ml_outline_bias,
               "Method ml: also estimate one outline bias (the detected outlines sit b |X| inside the silhouette; "
               "reported in urad as outline_bias_rad)");
  cmd->add_flag("--ml-radius", a->ml_radius,
               "Method ml: also estimate one correction dR of the legs' radius (the outlines sit R + dR from the "
               "axis; reported as radius_correction_m)");
  cmd->add_flag("--strict", a->strict,
               "Exit 1 also when the result is only inconsistent with the data (the likelihood-ratio self-check "
               "fails); an implausible result (offsets outside the stroke, forward kinematics failing at observed "
               "poses) always exits 1");
  cmd->add_flag("--no-self-check", a->no_self_check,
               "Skip the likelihood-ratio self-check (one extra ml fit for --method paper); the stroke and "
               "forward-kinematics checks still run");
  cmd->add_flag("--full-report", a->full_report, "Print every step's full report on stderr");
  cmd->callback([a] { RunCalibrate(*a); });
}

}  // namespace sgcal
