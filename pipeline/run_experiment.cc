#include "pipeline/run_experiment.h"

#include <algorithm>
#include <chrono>
#include <filesystem>

#include <fmt/format.h>
#include <fmt/ranges.h>

#include "calib/calibration_report.h"
#include "calib/evaluation.h"
#include "calib/measurements.h"
#include "io/dataset_file.h"
#include "io/json_file.h"
#include "pipeline/background_detection.h"
#include "pipeline/detection_truth.h"
#include "pipeline/log.h"
#include "render/contrast_check.h"
#include "scenes/kinematics.h"
#include "scenes/errors.h"
#include "scenes/perturbation.h"
#include "scenes/random.h"
#include "scenes/scene_yaml.h"

namespace sgcal {
namespace {

namespace fs = std::filesystem;
using nlohmann::json;

constexpr std::uint64_t kAprioriStream = 0x52554e01;
constexpr std::uint64_t kAccuracyStream = 0x52554e02;

double Seconds(std::chrono::steady_clock::time_point t0) {
  return std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
}

std::string File(const std::string& dir, const std::string& name) { return (fs::path(dir) / name).string(); }

// One method's part of the report: parameters, accuracy and the calibration file's content.
json MethodJson(const IdentificationParameters& gt, const RunMethodResult& m) {
  json j = {{"method", ToString(m.calibration.method)},
            {"parameters", ParametersReportJson(gt, m.calibration.initial, m.calibration.identified)},
            {"accuracy", AccuracyJson(m.before, m.after)},
            {"calibration", CalibrationResultJson(m.calibration)}};
  return j;
}

}  // namespace

// The a priori model: the truth's 30 parameters + uniform noise (seeded by the scene).
Scene DrawAPriori(const Scene& scene, const RunExperimentOptions& o) {
  PerturbationOptions perturbation;
  perturbation.size_m = o.perturbation_m;
  Scene a_priori = scene;
  try {
    a_priori.platform = PerturbPlatform(scene.platform, CounterHash(scene.seed, kAprioriStream, 0), perturbation);
  } catch (const InputError& e) {
    throw InputError(fmt::format("--perturbation-mm {}: the a priori model drawn with it is not a usable platform ({})",
                                 o.perturbation_m * 1e3, e.what()));
  }
  a_priori.name = scene.name + "-a-priori";
  return a_priori;
}

std::string APrioriForwardKinematicsProblem(const Scene& truth, const Platform& a_priori) {
  const std::vector<Iso3> poses = ResolvePosePlan(truth.platform, truth.pose_plan, truth.seed);
  ForwardKinematicsOptions fk;
  fk.check_joint_limits = false;  // as vision/prediction.cc
  for (size_t k = 0; k < poses.size(); ++k) {
    const PerLeg<double> q = InverseKinematics(truth.platform, poses[k]).encoder_m;
    Iso3 T;
    const ForwardKinematicsSummary s = ForwardKinematics(a_priori, q, a_priori.T_base_effector_home(), fk, &T);
    if (!s.ok())
      return fmt::format("the a priori model has no forward kinematics solution at planned pose {} of {} "
                         "(readings [{:.6f}] m): {}",
                         k, poses.size(), fmt::join(q, ", "), s.BriefReport());
  }
  return "";
}

std::string RunExperimentOptions::Validate() const {
  if (methods.empty()) return "methods: expected at least one";
  if (shots < 1 || shots > 100) return fmt::format("shots: expected 1..100, got {}", shots);
  if (samples_per_pixel < 1 || samples_per_pixel > 4096)
    return fmt::format("samples per pixel: expected 1..4096, got {}", samples_per_pixel);
  RenderOptions render;  // the renderer's own rules for the edge passes
  render.samples_per_pixel = samples_per_pixel;
  render.edge_samples = edge_samples;
  if (std::string e = render.Validate(); !e.empty()) return "render: " + e;
  if (threads < 1 || threads > 64) return fmt::format("threads: expected 1..64, got {}", threads);
  DetectorOptions detector_rules;  // the detector's own rules for the options a run sets
  detector_rules.edge_candidates = edge_candidates;
  detector_rules.step.inside_half_width_px = inside_reach_px;
  detector_rules.pair_width_px = pair_width_px;
  if (std::string e = detector_rules.Validate(); !e.empty()) return "detector: " + e;
  if (accuracy_poses < 1 || accuracy_poses > 100000)
    return fmt::format("accuracy poses: expected 1..100000, got {}", accuracy_poses);
  PerturbationOptions perturbation;
  perturbation.size_m = perturbation_m;
  if (std::string e = perturbation.Validate(); !e.empty()) return "perturbation: " + e;
  if (!(encoder_noise_m >= 0.0 && encoder_noise_m < 0.01))
    return fmt::format("encoder noise: expected in [0, 0.01) m, got {}", encoder_noise_m);
  if (!(joint_clearance_m >= 0.0 && joint_clearance_m < 0.01))
    return fmt::format("joint clearance: expected in [0, 0.01) m, got {}", joint_clearance_m);
  return "";
}

const RunMethodResult& RunExperimentResult::First() const {
  for (const RunMethodResult& m : methods)
    if (m.ok) return m;
  return methods.front();
}

std::string RunExperimentResult::BriefReport() const {
  std::string s;
  for (const RunMethodResult& m : methods) {
    if (!m.ok) {
      s += fmt::format("{:<6} FAILED: {}\n", ToString(m.method), m.error);
      continue;
    }
    s += fmt::format("{:<6} dX (eq. 13, mean over {} random poses) {:.4f} -> {} mm, dE (eq. 14) {:.5f} -> {} rad\n",
                     ToString(m.calibration.method), m.after.poses, m.before.mean_position_error_m * 1e3,
                     m.after.poses ? fmt::format("{:.4f}", m.after.mean_position_error_m * 1e3) : "(FK failed)",
                     m.before.mean_orientation_error_rad,
                     m.after.poses ? fmt::format("{:.5f}", m.after.mean_orientation_error_rad) : "(FK failed)");
  }
  for (const RunMethodResult& m : methods)
    if (m.ok)
      s += fmt::format("{:<6} verdict (no truth needed): {}\n", ToString(m.method), m.check.Verdict());
  // The joint-clearance test, per method; methods with the same verdicts share a line (both run eq. 6's fits on
  // the same observations).
  std::vector<std::pair<std::string, std::string>> clearance_lines;  // methods, verdicts
  for (const RunMethodResult& m : methods) {
    if (!m.ok || m.calibration.clearance.empty()) continue;
    int flagged = 0;
    std::string which;
    for (const JointClearanceTest& t : m.calibration.clearance)
      if (t.clearance) which += fmt::format("{}A{} (p = {:.2g})", flagged++ ? ", " : ": ", t.leg, t.p_value);
    std::string verdict = fmt::format("joint-clearance test (eq. 6 distances, chi^2): {} of {} base joints flagged{}",
                                      flagged, m.calibration.clearance.size(), which);
    if (!clearance_lines.empty() && clearance_lines.back().second == verdict)
      clearance_lines.back().first += fmt::format(", {}", ToString(m.method));
    else
      clearance_lines.emplace_back(ToString(m.method), std::move(verdict));
  }
  for (const auto& [names, verdict] : clearance_lines) s += fmt::format("{:<6} {}\n", names, verdict);
  s += "(paper, section 4.3.3: dX 1 -> 0.08 mm, dE 0.12 -> 0.018 rad)\n";
  s += fmt::format("legs measured {}/{}; render {:.1f} s, detect {:.1f} s after it, calibrate {:.2f} s, total {:.1f} s\n",
                   detected.legs_ok, detected.legs, render_s, detect_s, calibrate_s, total_s);
  return s;
}

RunExperimentResult RunExperiment(const Scene& scene, const RunExperimentOptions& o, const std::string& out_dir,
                                  const std::string& out_dir_in_messages) {
  if (std::string e = o.Validate(); !e.empty()) throw InputError("run: " + e);
  const auto t_start = std::chrono::steady_clock::now();
  RunExperimentResult r;
  const Scene a_priori = DrawAPriori(scene, o);

  // 0. Fail fast on what would doom the run, before minutes of rendering.
  if (std::string why = APrioriForwardKinematicsProblem(scene, a_priori.platform); !why.empty())
    throw RunError(fmt::format("run: before rendering: {}; the detector could not predict the legs there (a "
                               "smaller --perturbation-mm, or a plan that stays farther from the workspace's edge)",
                               why));
  if (o.shading == Shading::kPhotoreal) {
    ContrastCheckOptions check;
    check.scene_file = o.scene_file;
    check.reflections = o.reflections;
    for (const std::string& w : CheckOutlineContrast(scene, check).warnings) LogInfo("warning: {}", w);
  }

  // 1. Render the truth, 2. detect with the a priori model: each frame as
  // soon as it is written, on the CPU time the renderer leaves idle
  // (pipeline/background_detection.h); the observations are the bytes
  // `sgcal detect` would write for the finished dataset.
  DetectDatasetOptions det;
  det.detector.kind = o.detector;
  det.detector.width_rescue = o.width_rescue;
  det.detector.edge_candidates = o.edge_candidates;
  det.detector.step.inside_half_width_px = o.inside_reach_px;
  det.detector.pair_width_px = o.pair_width_px;
  det.threads = o.threads;
  if (o.overlays) det.overlay_dir = File(out_dir, "overlays");
  BackgroundDetection detection(a_priori, det, /*score_against_truth=*/true);
  DatasetOptions d;
  d.render.shading = o.shading;
  d.render.samples_per_pixel = o.samples_per_pixel;
  d.render.edge_samples = o.edge_samples;
  d.render.reflections = o.reflections;
  d.shots = o.shots;
  d.threads = o.threads;
  d.encoder_noise_m = o.encoder_noise_m;
  d.joint_clearance_m = o.joint_clearance_m;
  d.output = OutputOptions{"--out", "render", false, {}};  // inside the run's own (staged) folder
  auto t0 = std::chrono::steady_clock::now();
  std::chrono::steady_clock::time_point t_rendered;
  d.frame_written = [&detection](size_t index, const std::string& root, const DatasetEntry& entry,
                                 GrayImage&& pixels) { detection.FrameWritten(index, root, entry, std::move(pixels)); };
  d.before_commit = [&] {
    t_rendered = std::chrono::steady_clock::now();
    detection.Finish();  // the staged files are read before they move
  };
  r.rendered = WriteDataset(scene, d, File(out_dir, "dataset"), FrameProgress("rendered"));
  r.render_s = std::chrono::duration<double>(t_rendered - t0).count();
  LogInfo("run: {}", r.rendered.BriefReport());

  WriteTextFileAtomic(File(out_dir, "a_priori.yaml"), SceneToYaml(a_priori));
  const DatasetManifest dataset = ReadDatasetManifest(File(out_dir, "dataset"));
  BackgroundDetection::Results detected = detection.Take(dataset.frames.size());
  r.detected = SaveDatasetObservations(dataset, std::move(detected.observations), det,
                                       File(out_dir, "observations.json"));
  r.detect_s = Seconds(t_rendered);  // the part the render did not hide
  r.detected.seconds = r.detect_s;
  LogInfo("run: detected {} frames, {}/{} legs measured: {} of the frames while rendering, the rest in {:.1f} s after it",
          r.detected.frames, r.detected.legs_ok, r.detected.legs, detection.frames_in_background(), r.detect_s);
  const DetectionTruthSummary against_truth = SumDetectionTruth(detected.truth);
  LogInfo("run: detection {}", against_truth.BriefReport());

  // 3. Calibrate with each method (the first one is the report's), 4. evaluate against the truth.
  r.ground_truth = ParametersFromPlatform(scene.platform);
  const auto readings = RandomAccuracyReadings(scene.platform, CounterHash(scene.seed, kAccuracyStream, 0), o.accuracy_poses);
  r.report = {{"format", "sgcal-report"},
              {"version", 1},
              {"scene", scene.name},
              {"seed", scene.seed},
              {"detector", ToString(o.detector)},
              {"width_rescue", o.width_rescue},
              {"edge_candidates", o.edge_candidates},
              {"inside_reach_px", o.inside_reach_px},
              {"pair_width_px", o.pair_width_px},
              {"axis_point", ToString(o.axis_point)},
              {"shots", o.shots},
              {"samples_per_pixel", o.samples_per_pixel},
              {"edge_samples", o.edge_samples},
              {"reflections", o.reflections},
              {"perturbation_m", o.perturbation_m},
              {"encoder_noise_m", o.encoder_noise_m},
              {"joint_clearance_m", o.joint_clearance_m},
              {"detection", {{"frames", r.detected.frames}, {"legs", r.detected.legs}, {"legs_ok", r.detected.legs_ok}}},
              {"detection_truth", against_truth.ToJson()}};
  t0 = std::chrono::steady_clock::now();
  const std::string observations = File(out_dir, "observations.json");
  const std::string observations_name =
      File(out_dir_in_messages.empty() ? out_dir : out_dir_in_messages, "observations.json");
  const std::vector<PlacementMeasurements> measurements =
      LoadMeasurements(observations, a_priori, o.axis_point, observations_name);
  json per_method = json::object();
  std::optional<BundleAdjustmentSummary> free_fit;  // ml's fit, shared by every method's consistency check
  bool first_ok = false;
  for (size_t mi = 0; mi < o.methods.size(); ++mi) {
    CalibrationOptions co;
    co.method = o.methods[mi];
    co.axis_point = o.axis_point;
    const std::string method = ToString(co.method);
    RunMethodResult m;
    m.method = co.method;
    try {
      m.calibration = Calibrate(measurements, a_priori.platform, co, observations_name);
      m.ok = true;
    } catch (const std::runtime_error& e) {
      // One method failing (the paper's identifiability conditions, say) does not fail the others.
      m.error = e.what();
      LogInfo("run: method {} failed: {}", method, m.error);
      per_method[method] = {{"method", method}, {"status", "failed"}, {"error", m.error}};
      r.methods.push_back(std::move(m));
      continue;
    }
    LogDebug("{}", m.calibration.FullReport());
    if (m.calibration.ml)
      for (const PlacementLeftOut& p : m.calibration.ml->placements_left_out)
        LogInfo("run: warning: method {}: {}", method, p.Describe());
    if (m.calibration.ml && !free_fit) free_fit = *m.calibration.ml;
    if (!free_fit) {
      try {
        free_fit = CalibrateBundleAdjustment(measurements, a_priori.platform, co.ml);
      } catch (const std::runtime_error&) {
        // CheckSolution says why the self-check could not be made.
      }
    }
    SolutionCheckOptions check_options;
    check_options.ml = co.ml;
    m.check = CheckSolution(measurements, a_priori.platform, m.calibration.identified, free_fit, check_options);
    if (m.check.verdict != SolutionVerdict::kPlausible) LogInfo("run: method {}: {}", method, m.check.Verdict());
    m.before = EvaluateAccuracy(r.ground_truth, m.calibration.initial, scene.platform, readings);
    m.after = EvaluateAccuracy(r.ground_truth, m.calibration.identified, scene.platform, readings);
    if (m.after.poses == 0)
      LogInfo("run: method {}: forward kinematics of the identified model failed on every accuracy pose", method);
    json mj = MethodJson(r.ground_truth, m);
    mj["status"] = "ok";
    const json check = m.check.Json();
    mj["self_check"] = check["self_check"];
    mj["solution_check"] = check;
    mj["verdict"] = m.check.Verdict();
    WriteTextFileAtomic(File(out_dir, !first_ok ? "calibration.json" : "calibration_" + method + ".json"),
                        mj["calibration"].dump(2) + "\n");
    if (!first_ok)
      for (auto it = mj.begin(); it != mj.end(); ++it) r.report[it.key()] = it.value();
    first_ok = true;
    per_method[method] = mj;
    r.methods.push_back(std::move(m));
  }
  if (!first_ok) {
    if (r.methods.size() == 1) throw RunError(r.methods.front().error);  // its own message, as it was
    std::string why;
    for (const RunMethodResult& m : r.methods) why += fmt::format("{}method {}: {}", why.empty() ? "" : "; ", ToString(m.method), m.error);
    throw RunError("run: every calibration method failed: " + why);
  }
  r.calibrate_s = Seconds(t0);
  r.report["methods"] = per_method;
  // No timings in the file: the same scene and seed give the same bytes.
  WriteTextFileAtomic(File(out_dir, "report.json"), r.report.dump(2) + "\n");
  r.total_s = Seconds(t_start);
  return r;
}

}  // namespace sgcal
