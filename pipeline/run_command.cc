#include "pipeline/run_command.h"

#include <chrono>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <memory>
#include <optional>
#include <sstream>

#include <fmt/format.h>

#include "calib/evaluation.h"
#include "pipeline/calibrate_command.h"
#include "pipeline/calibration_report.h"
#include "pipeline/detect.h"
#include "pipeline/log.h"
#include "pipeline/output_dir.h"
#include "render/dataset.h"
#include "render/image_io.h"
#include "scenes/default_scene.h"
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

struct RunArgs {
  std::string scene_file, out = "sgcal-run", expect, detector = "model", axis_point = "ls", shading = "photoreal",
      methods = "ml,paper";
  std::optional<std::uint64_t> seed;
  int shots = 3, samples = 12, threads = 2, accuracy_poses = 10;
  double perturbation_mm = 2.0, encoder_noise_um = 3.0, expect_tolerance = 0.10;
  bool overlays = false;
};

double Seconds(std::chrono::steady_clock::time_point t0) {
  return std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
}

void RunRun(const RunArgs& a) {
  const auto t_start = std::chrono::steady_clock::now();
  Scene scene = a.scene_file.empty() ? DefaultScene() : LoadSceneFile(a.scene_file);
  if (a.seed) scene.seed = *a.seed;
  std::optional<json> baseline;
  if (!a.expect.empty()) baseline = LoadBaseline(a.expect);  // before any work: bad input fails fast
  ExpectOptions expect_options;
  expect_options.relative_tolerance = a.expect_tolerance;

  // Ground truth and a priori model.
  PerturbationOptions perturbation;
  perturbation.size_m = a.perturbation_mm * 1e-3;
  if (std::string e = perturbation.Validate(); !e.empty()) throw InputError("--perturbation-mm: " + e);
  Scene a_priori = scene;
  a_priori.platform = PerturbPlatform(scene.platform, CounterHash(scene.seed, kAprioriStream, 0), perturbation);
  a_priori.name = scene.name + "-a-priori";

  StagedOutputDir out(a.out);
  LogInfo("run: scene '{}', seed {}, {} placements x {} poses x {} shots, into {}", scene.name, scene.seed,
          scene.cameras.size(), scene.pose_plan.kind == PosePlan::Kind::kExplicit ? scene.pose_plan.poses.size()
                                                                                   : static_cast<size_t>(scene.pose_plan.count),
          a.shots, out.final_path().string());
  // 1. Render.
  DatasetOptions d;
  d.render.shading = ParseShading(a.shading);
  d.render.samples_per_pixel = a.samples;
  d.shots = a.shots;
  d.threads = a.threads;
  d.encoder_noise_m = a.encoder_noise_um * 1e-6;
  auto t0 = std::chrono::steady_clock::now();
  const DatasetSummary rendered = WriteDataset(scene, d, out.file("dataset"), FrameProgress("rendered"));
  const double render_s = Seconds(t0);
  LogInfo("run: {}", rendered.BriefReport());
  // 2. Detect with the a priori model.
  WriteTextFileAtomic(out.file("a_priori.yaml"), SceneToYaml(a_priori));
  DetectorOptions det;
  det.kind = ParseDetectorKind(a.detector);
  t0 = std::chrono::steady_clock::now();
  const DetectSummary detected = DetectDataset(out.file("dataset"), out.file("a_priori.yaml"), det,
                                               out.file("observations.json"), a.overlays ? out.file("overlays") : "",
                                               FrameProgress("detected"), a.threads);
  const double detect_s = Seconds(t0);
  LogInfo("run: {}", detected.BriefReport());
  // 3. Calibrate, with each method asked for (the first one is the report's).
  std::vector<std::string> methods;
  {
    std::stringstream ss(a.methods);
    for (std::string m; std::getline(ss, m, ',');)
      if (!m.empty()) methods.push_back(m);
  }
  const IdentificationParameters gt = ParametersFromPlatform(scene.platform);
  const auto readings = RandomAccuracyReadings(scene.platform, CounterHash(scene.seed, kAccuracyStream, 0), a.accuracy_poses);
  json report = {{"format", "sgcal-report"},
                 {"version", 1},
                 {"scene", scene.name},
                 {"seed", scene.seed},
                 {"detector", a.detector},
                 {"axis_point", a.axis_point},
                 {"shots", a.shots},
                 {"samples_per_pixel", a.samples},
                 {"perturbation_m", perturbation.size_m},
                 {"encoder_noise_m", d.encoder_noise_m},
                 {"detection", {{"frames", detected.frames}, {"legs", detected.legs}, {"legs_ok", detected.legs_ok}}}};
  json per_method = json::object();
  std::string lines;
  t0 = std::chrono::steady_clock::now();
  const std::vector<PlacementMeasurements> measurements =
      LoadMeasurements(out.file("observations.json"), a_priori, ParseAxisPoint(a.axis_point));
  double calibrate_s = Seconds(t0);
  for (size_t mi = 0; mi < methods.size(); ++mi) {
    CalibrationOptions co;
    co.method = methods[mi];
    co.axis_point = ParseAxisPoint(a.axis_point);
    t0 = std::chrono::steady_clock::now();
    const CalibrationSummary cal = CalibrateMeasurements(measurements, out.file("observations.json"), a_priori, co);
    calibrate_s += Seconds(t0);
    LogDebug("{}", cal.FullReport());
    const AccuracySummary before = EvaluateAccuracy(gt, cal.initial, scene.platform, readings);
    const AccuracySummary after = EvaluateAccuracy(gt, cal.identified, scene.platform, readings);
    if (after.poses == 0)
      LogInfo("run: method {}: forward kinematics of the identified model failed on every accuracy pose", co.method);
    json m = {{"method", cal.method},
              {"parameters", ParametersReportJson(gt, cal.initial, cal.identified)},
              {"accuracy", AccuracyJson(before, after)},
              {"calibration", CalibrationResultJson(cal)}};
    if (after.poses == 0) m["accuracy"]["position_error_after_m"] = m["accuracy"]["orientation_error_after_rad"] = nullptr;
    if (mi == 0) {
      WriteTextFileAtomic(out.file("calibration.json"), m["calibration"].dump(2) + "\n");
      for (auto it = m.begin(); it != m.end(); ++it) report[it.key()] = it.value();
      std::printf("method %s:\n%s", cal.method.c_str(), Table2Text(gt, cal.initial, cal.identified).c_str());
    } else {
      WriteTextFileAtomic(out.file("calibration_" + cal.method + ".json"), m["calibration"].dump(2) + "\n");
    }
    lines += fmt::format("{:<6} dX (eq. 13, mean over {} random poses) {:.4f} -> {} mm, dE (eq. 14) {:.5f} -> {} rad\n",
                         cal.method, after.poses, before.mean_position_error_m * 1e3,
                         after.poses ? fmt::format("{:.4f}", after.mean_position_error_m * 1e3) : "(FK failed)",
                         before.mean_orientation_error_rad,
                         after.poses ? fmt::format("{:.5f}", after.mean_orientation_error_rad) : "(FK failed)");
    per_method[cal.method] = m;
  }
  report["methods"] = per_method;
  const double total_s = Seconds(t_start);
  // No timings in the file: the same scene and seed give the same bytes (they go to stdout).
  WriteTextFileAtomic(out.file("report.json"), report.dump(2) + "\n");
  RunPlotScript("plot_figure5.py", {out.file("report.json"), out.file("figure5.png")});
  std::printf("%s(paper, section 4.3.3: dX 1 -> 0.08 mm, dE 0.12 -> 0.018 rad)\n", lines.c_str());
  std::printf("legs measured %d/%d; render %.1f s, detect %.1f s, calibrate %.2f s, total %.1f s\n", detected.legs_ok,
              detected.legs, render_s, detect_s, calibrate_s, total_s);
  std::vector<std::string> worse;
  if (baseline) worse = CompareWithBaseline(report, *baseline, a.expect, expect_options);
  out.Commit();
  std::printf("%s: report.json, figure5.png, calibration.json, observations.json, a_priori.yaml, dataset/\n",
              out.final_path().string().c_str());
  if (baseline) {
    if (!worse.empty()) {
      std::string msg = fmt::format("{} figure(s) worse than the baseline {}:", worse.size(), a.expect);
      for (const std::string& w : worse) msg += "\n  " + w;
      throw RunError(msg);
    }
    std::printf("every figure within tolerance of the baseline %s\n", a.expect.c_str());
  }
}

const json* Find(const json& j, const std::string& path) {
  const json* cur = &j;
  std::stringstream ss(path);
  for (std::string key; std::getline(ss, key, '.');) {
    if (!cur->is_object() || !cur->contains(key)) return nullptr;
    cur = &(*cur)[key];
  }
  return cur;
}

}  // namespace

json LoadBaseline(const std::string& path) {
  const json j = ReadJsonFile(path, "sgcal-report");
  for (const char* f : {"accuracy.position_error_after_m", "accuracy.orientation_error_after_rad", "parameters"}) {
    const json* v = Find(j, f);
    if (!v) throw InputError(path, f, "the field", "nothing (missing)");
    if (std::string(f) != "parameters" && !v->is_number()) throw InputError(path, f, "a number", v->dump());
  }
  return j;
}

std::vector<std::string> CompareWithBaseline(const json& report, const json& baseline, const std::string& file,
                                             const ExpectOptions& o) {
  std::vector<std::string> worse;
  auto check = [&](const std::string& path, double abs_tol, const char* unit, double scale) {
    const json* b = Find(baseline, path);
    if (!b) return;  // a baseline may hold fewer figures
    if (!b->is_number()) throw InputError(file, path, "a number", b->dump());
    const json* r = Find(report, path);
    if (!r || !r->is_number()) {
      worse.push_back(fmt::format("{}: missing from this run", path));
      return;
    }
    const double bv = b->get<double>(), rv = r->get<double>();
    if (!(rv <= bv * (1.0 + o.relative_tolerance) + abs_tol))
      worse.push_back(fmt::format("{}: {:.4g} {} (baseline {:.4g} {}, tolerance +{:.0f} % + {:.3g} {})", path, rv * scale,
                                  unit, bv * scale, unit, 100.0 * o.relative_tolerance, abs_tol * scale, unit));
  };
  check("accuracy.position_error_after_m", o.absolute_tolerance_m, "mm", 1e3);
  check("accuracy.orientation_error_after_rad", o.absolute_tolerance_rad, "mrad", 1e3);
  for (const std::string& name : ParameterNames()) check("parameters." + name + ".abs_error_m", o.absolute_tolerance_m, "um", 1e6);
  if (const json* b = Find(baseline, "detection.legs_ok"); b && b->is_number_integer()) {
    const json* r = Find(report, "detection.legs_ok");
    if (!r || !r->is_number_integer() || r->get<int>() < b->get<int>())
      worse.push_back(fmt::format("detection.legs_ok: {} (baseline {})", r ? r->dump() : "missing", b->get<int>()));
  }
  return worse;
}

void AddRunCommand(CLI::App& app) {
  auto a = std::make_shared<RunArgs>();
  CLI::App* cmd = app.add_subcommand(
      "run",
      "The whole pipeline on synthetic images (default: the built-in scene 'deltalab'): render the paper's 15 poses "
      "with extreme leg lengths from L = 3 placements (3 shots each), detect, calibrate from an a priori model 2 mm "
      "off, and compare with the exact truth: a Table 2-style table, dX and dE before/after (eq. 13-14), "
      "report.json and a Figure 5-style plot.");
  cmd->add_option("--scene", a->scene_file, "Scene file (YAML); its platform is the ground truth");
  cmd->add_option("--out", a->out, "Output folder (default ./sgcal-run; replaced when the run completes)");
  cmd->add_option("--seed", a->seed, "Seed for poses, a priori model and all noise (default: the scene's)");
  cmd->add_option("--expect", a->expect,
                  "Baseline report.json: exit 1 when a figure (dX, dE, each parameter's error, legs measured) is worse "
                  "beyond the tolerance");
  cmd->add_option("--expect-tolerance", a->expect_tolerance,
                  "Relative tolerance for --expect (default 0.10, plus 1 um / 1 urad)")
      ->check(CLI::NonNegativeNumber);
  cmd->add_option("--methods", a->methods,
                  "Calibration methods, comma-separated; the first is the report's (default ml,paper)")
      ->check([](const std::string& v) {
        std::stringstream ss(v);
        int n = 0;
        for (std::string m; std::getline(ss, m, ',');) {
          if (m != "paper" && m != "ml") return "expected paper and/or ml, got '" + m + "'";
          ++n;
        }
        return n ? std::string() : std::string("expected at least one method");
      });
  cmd->add_option("--detector", a->detector, "baseline, devernay or model (the default: devernay refined by a blurred-step fit with shading ramps)")
      ->check(CLI::IsMember({"baseline", "devernay", "model"}));
  cmd->add_option("--axis-point", a->axis_point, "Axis point for eq. 6: ls (default) or svd")->check(CLI::IsMember({"ls", "svd"}));
  cmd->add_option("--shading", a->shading, "photoreal (default) or flat")->check(CLI::IsMember({"photoreal", "flat"}));
  cmd->add_option("--shots", a->shots, "Images per pose and placement (default 3)")->check(CLI::Range(1, 100));
  cmd->add_option("--samples", a->samples, "Samples per pixel for the renderer (default 12: the run stays under 60 s on 2 cores; dX 0.042 mm, 0.031 mm at 16)")->check(CLI::Range(1, 4096));
  cmd->add_option("--perturbation-mm", a->perturbation_mm, "Half-width of the uniform a priori error per parameter (default 2)")
      ->check(CLI::PositiveNumber);
  cmd->add_option("--encoder-noise-um", a->encoder_noise_um, "Uniform encoder noise half-width (default 3)")
      ->check(CLI::NonNegativeNumber);
  cmd->add_option("--accuracy-poses", a->accuracy_poses, "Random poses for dX, dE (default 10)")->check(CLI::Range(1, 100000));
  cmd->add_option("--threads", a->threads, "Worker threads (default 2); results do not depend on it")->check(CLI::Range(1, 64));
  cmd->add_flag("--overlays", a->overlays, "Also write Figure 4-style overlays into OUT/overlays");
  cmd->callback([a] { RunRun(*a); });
}

}  // namespace sgcal
