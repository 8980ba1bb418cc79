#include "pipeline/run_command.h"

#include <cstdio>
#include <filesystem>
#include <memory>
#include <optional>
#include <string>

#include <fmt/format.h>

#include "calib/calibration_report.h"
#include "pipeline/baseline.h"
#include "pipeline/cli_options.h"
#include "pipeline/log.h"
#include "pipeline/plot.h"
#include "io/json_file.h"
#include "io/output_dir.h"
#include "pipeline/run_experiment.h"
#include "scenes/default_scene.h"
#include "scenes/errors.h"
#include "scenes/scene_yaml.h"

namespace sgcal {
namespace {

struct RunArgs {
  std::string scene_file, out = "sgcal-run", expect, detector = "model", axis_point = "ls", shading = "photoreal",
      methods = "ml,paper";
  std::optional<std::uint64_t> seed;
  int shots = 3, samples = 1, edge_samples = 12, threads = 2, accuracy_poses = 10,
      edge_candidates = DetectorOptions{}.edge_candidates;
  double perturbation_mm = 2.0, encoder_noise_um = 3.0, joint_clearance_um = 0.0, expect_tolerance = 0.10,
         inside_reach_px = StepFitOptions{}.inside_half_width_px, pair_width_px = DetectorOptions{}.pair_width_px;
  bool overlays = false, force = false, reflections = false, width_rescue = DetectorOptions{}.width_rescue, edge_samples_given = false;
};

void RunRun(const RunArgs& a) {
  Scene scene = a.scene_file.empty() ? DefaultScene() : LoadSceneFile(a.scene_file);
  if (a.seed) scene.seed = *a.seed;
  std::optional<nlohmann::json> baseline;
  if (!a.expect.empty()) baseline = LoadBaseline(a.expect);  // before any work: bad input fails fast
  ExpectOptions expect_options;
  expect_options.relative_tolerance = a.expect_tolerance;
  if (std::string e = expect_options.Validate(); !e.empty()) throw InputError("--expect-tolerance: " + e);
  RunExperimentOptions o;
  o.methods = ParseEnumList(a.methods, "--methods", "paper and/or ml", ParseCalibrationMethod);
  o.detector = ParseDetectorKind(a.detector);
  o.width_rescue = a.width_rescue;
  o.edge_candidates = a.edge_candidates;
  o.inside_reach_px = a.inside_reach_px;
  o.pair_width_px = a.pair_width_px;
  o.axis_point = ParseAxisPoint(a.axis_point);
  o.shading = ParseShading(a.shading);
  o.shots = a.shots;
  o.samples_per_pixel = a.samples;
  if (a.samples > 1 && a.edge_samples_given && a.edge_samples > 0)
    throw InputError(fmt::format("--edge-samples: expected 0 with --samples {} (the edge passes refine the one pass of "
                                 "--samples 1), got {}", a.samples, a.edge_samples));
  o.edge_samples = a.samples > 1 ? 0 : a.edge_samples;
  o.reflections = a.reflections;
  o.threads = a.threads;
  o.accuracy_poses = a.accuracy_poses;
  o.perturbation_m = a.perturbation_mm * 1e-3;
  o.encoder_noise_m = a.encoder_noise_um * 1e-6;
  o.joint_clearance_m = a.joint_clearance_um * 1e-6;
  o.overlays = a.overlays;
  o.scene_file = a.scene_file;
  if (std::string e = o.Validate(); !e.empty()) throw InputError(NameDetectorFlag("run: " + e));

  StagedOutputDir out(a.out, OutputOptions{"--out", "run", a.force, {a.scene_file, a.expect}});
  LogInfo("run: scene '{}', seed {}, {} placements x {} poses x {} shots, into {}", scene.name, scene.seed,
          scene.cameras.size(), scene.pose_plan.kind == PosePlan::Kind::kExplicit ? scene.pose_plan.poses.size()
                                                                                   : static_cast<size_t>(scene.pose_plan.count),
          a.shots, out.final_path().string());
  // Python and matplotlib load while the run's checks and renders go on.
  PendingPlot figure5("plot_figure5.py", {out.file("report.json"), out.file("figure5.png")});
  RunExperimentResult r;
  {
    LogCapture log;
    try {
      r = RunExperiment(scene, o, out.path().string(), out.final_path().string());
    } catch (const std::runtime_error& e) {
      // A run that fails after rendering keeps what it made, to look at. Its
      // inputs were checked before: what fails now is the run (exit 1).
      if (!std::filesystem::exists(out.path() / "dataset" / "manifest.json")) throw;
      std::string text = fmt::format("sgcal run failed: {}\n\nlog:\n", e.what());
      for (const std::string& line : log.lines()) text += line + "\n";
      WriteTextFileAtomic(out.file("failure.txt"), text);
      out.Commit();
      throw RunError(fmt::format("{}\nwhat the run made before it failed is kept in {} (failure.txt with this message "
                                 "and the log; dataset/, a_priori.yaml and whatever later step finished)",
                                 e.what(), out.final_path().string()));
    }
  }
  const RunMethodResult& first = r.First();
  std::printf("method %s:\n%s", ToString(first.calibration.method),
              Table2Text(r.ground_truth, first.calibration.initial, first.calibration.identified).c_str());
  figure5.Go();
  std::printf("%s", r.BriefReport().c_str());
  std::vector<std::string> worse;
  if (baseline) worse = CompareWithBaseline(r.report, *baseline, a.expect, expect_options);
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

}  // namespace

void AddRunCommand(CLI::App& app) {
  auto a = std::make_shared<RunArgs>();
  CLI::App* cmd = app.add_subcommand(
      "run",
      "The whole pipeline on synthetic images (default: the built-in scene 'deltalab'): render the paper's 15 poses "
      "with extreme leg lengths from L = 3 placements (3 shots each), detect, calibrate from an a priori model 2 mm "
      "off, and compare with the exact truth: a Table 2-style table, dX and dE before/after (eq. 13-14), "
      "report.json and a Figure 5-style plot.");
  cmd->add_option("--scene", a->scene_file, "Scene file (YAML); its platform is the ground truth");
  cmd->add_option("--out", a->out, "Output folder (default ./sgcal-run; replaced when the run completes if it is an "
                  "earlier `sgcal run` output; another non-empty folder is refused unless --force)");
  cmd->add_flag("--force", a->force, "Write into an existing folder that is not an earlier `sgcal run` output");
  cmd->add_option("--seed", a->seed, "Seed for poses, a priori model and all noise (default: the scene's)");
  cmd->add_option("--expect", a->expect,
                  "Baseline report.json: exit 1 when a figure (dX, dE, each parameter's error, legs measured) is worse "
                  "beyond the tolerance");
  cmd->add_option("--expect-tolerance", a->expect_tolerance,
                  "Relative tolerance for --expect (default 0.10, plus 1 um / 1 urad)")
      ->check(CLI::Range(0.0, 100.0));
  cmd->add_option("--methods", a->methods,
                  "Calibration methods, comma-separated; the first is the report's (default ml,paper)")
      ->check([](const std::string& v) {
        try {
          ParseEnumList(v, "--methods", "paper and/or ml", ParseCalibrationMethod);
        } catch (const InputError& e) {
          return std::string(e.what());
        }
        return std::string();
      });
  cmd->add_option("--detector", a->detector, "baseline, devernay or model (the default: devernay refined by a blurred-step fit with shading ramps)")
      ->check(CLI::IsMember({"baseline", "devernay", "model"}));
  cmd->add_option("--edge-candidates", a->edge_candidates,
                  "Lines each outline's band may offer the width check (sgcal detect --edge-candidates; default 3)")
      ->check(CLI::Range(1, 8));
  cmd->add_option("--inside-reach-px", a->inside_reach_px,
                  "Model detector: the step fit's profiles reach only this far into the leg (px, 1 to 4; sgcal detect "
                  "--inside-reach-px; default 0: 4 px; 3 for images with reflections, docs/vision.md)")
      ->check(CLI::Range(0.0, 4.0));
  cmd->add_option("--pair-width-px", a->pair_width_px,
                  "A leg not as wide as predicted gets a retry from the edge points that have a "
                  "partner on the other outline at the predicted width, within this many px (sgcal detect "
                  "--pair-width-px; default 0: off; 0.5, docs/vision.md)")
      ->check(CLI::Range(0.0, 2.0));
  cmd->add_flag("--width-rescue,!--no-width-rescue", a->width_rescue,
                "Model detector: a leg whose outlines are not as far apart as predicted gets a second try (sgcal "
                "detect --width-rescue; on by default, --no-width-rescue: off)");
  cmd->add_option("--axis-point", a->axis_point, "Axis point for eq. 6: ls (default) or svd")->check(CLI::IsMember({"ls", "svd"}));
  cmd->add_option("--shading", a->shading, "photoreal (default) or flat")->check(CLI::IsMember({"photoreal", "flat"}));
  cmd->add_option("--shots", a->shots, "Images per pose and placement (default 3)")->check(CLI::Range(1, 100));
  cmd->add_option("--samples", a->samples, "Samples per pixel for the renderer (default 1: one pass with exact coverage of the legs' silhouettes, refined near the outlines by --edge-samples; N > 1: N point-sampled passes everywhere, 12: 45 s on 2 cores, method ml dX 0.041 mm)")->check(CLI::Range(1, 4096));
  cmd->add_option_function<int>("--edge-samples", [a](int n) { a->edge_samples = n, a->edge_samples_given = true; }, "Point-sampled passes shaded only within 6 px of the legs' outlines, after the one pass (default 12 with --samples 1, 0 with --samples N > 1: 31 s on 2 cores, dX 0.044 mm; 0: the one pass alone, 12-13 s, dX 0.081 mm, the same mean over seeds 1-9; docs/render.md)")->check(CLI::Range(0, 4096));
  cmd->add_option("--perturbation-mm", a->perturbation_mm, "Half-width of the uniform a priori error per parameter (default 2)")
      ->check(CLI::Range(1e-6, 1000.0));
  cmd->add_option("--encoder-noise-um", a->encoder_noise_um, "Uniform encoder noise half-width (default 3)")
      ->check(CLI::Range(0.0, 9999.0));
  cmd->add_option("--joint-clearance-um", a->joint_clearance_um,
                  "Render joint clearance: every joint centre moves within a ball of this radius (um) from pose to "
                  "pose (default 0); the joint-clearance test's verdicts are printed")
      ->check(CLI::Range(0.0, 9999.0));
  cmd->add_option("--accuracy-poses", a->accuracy_poses, "Random poses for dX, dE (default 10)")->check(CLI::Range(1, 100000));
  cmd->add_option("--threads", a->threads, "Worker threads (default 2); results do not depend on it")->check(CLI::Range(1, 64));
  cmd->add_flag("--reflections", a->reflections,
                "Render with the environment as a path tracer sees it (sgcal render --reflections; off by default)");
  cmd->add_flag("--overlays", a->overlays, "Also write Figure 4-style overlays into OUT/overlays");
  cmd->callback([a] { RunRun(*a); });
}

}  // namespace sgcal
