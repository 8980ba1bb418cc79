#include "pipeline/detect_command.h"

#include <algorithm>
#include <cstdio>
#include <memory>
#include <optional>
#include <string>

#include "io/dataset_file.h"
#include "io/json_file.h"
#include "io/observations.h"
#include "io/output_dir.h"
#include "pipeline/cli_options.h"
#include "pipeline/detection_truth.h"
#include "pipeline/log.h"
#include "scenes/errors.h"
#include "scenes/scene_yaml.h"
#include "vision/detect_dataset.h"

namespace sgcal {
namespace {

struct DetectArgs {
  std::string dataset, out, scene, detector = "model", overlay, truth_report;
  bool model_free = false, force = false, fixed_edges = false, step_curvature = false, width_rescue = DetectorOptions{}.width_rescue,
       full_frame_edges = false;
  int threads = 2, edge_candidates = DetectorOptions{}.edge_candidates;
  double model_error_scale = DetectorOptions{}.model_error_scale;
  double reach_error_scale = DetectorOptions{}.reach_error_scale;
  double profile_consistency_sd = StepFitOptions{}.profile_consistency_sd;
  double inside_reach_px = StepFitOptions{}.inside_half_width_px;
  double pair_width_px = DetectorOptions{}.pair_width_px;
};

void RunDetect(const DetectArgs& a) {
  DetectDatasetOptions o;
  o.detector.kind = ParseDetectorKind(a.detector);
  o.detector.model_free = a.model_free;
  o.detector.edges.adaptive = !a.fixed_edges;
  o.detector.step.square_root_ramp = a.step_curvature;
  o.detector.width_rescue = a.width_rescue;
  o.detector.edge_candidates = a.edge_candidates;
  o.detector.full_frame_edges = a.full_frame_edges;
  o.detector.model_error_scale = a.model_error_scale;
  o.detector.reach_error_scale = a.reach_error_scale;
  o.detector.step.profile_consistency_sd = a.profile_consistency_sd;
  o.detector.step.inside_half_width_px = a.inside_reach_px;
  o.detector.pair_width_px = a.pair_width_px;
  if (const std::string e = o.detector.Validate(); !e.empty())  // named by the flag that set it, where one did
    throw InputError(NameDetectorFlag("detector: " + e));
  o.threads = a.threads;
  const DatasetManifest dataset = ReadDatasetManifest(a.dataset);
  const std::string scene_file = a.scene.empty() ? dataset.Path(dataset.scene) : a.scene;
  // The observations may not overwrite what they are made from.
  std::vector<std::string> inputs = {dataset.manifest_path(), scene_file};
  for (const DatasetEntry& e : dataset.frames) {
    inputs.push_back(dataset.Path(e.frame));
    inputs.push_back(dataset.Path(e.image));
  }
  PrepareOutputFile(a.out, "--out", inputs);
  if (!a.truth_report.empty()) {
    if (std::none_of(dataset.frames.begin(), dataset.frames.end(), [](const DatasetEntry& e) { return e.frame_is_truth; }))
      throw InputError(dataset.manifest_path(), "frames[].truth", "a rendered dataset's truth files for --truth-report",
                       "no frame with truth (imported images)");
    inputs.push_back(a.out);
    PrepareOutputFile(a.truth_report, "--truth-report", inputs);
  }
  const Scene scene = LoadSceneFile(scene_file);
  std::optional<StagedOutputDir> overlays;
  if (!a.overlay.empty()) {
    overlays.emplace(a.overlay, OutputOptions{"--overlay", "detect --overlay", a.force, {a.dataset, scene_file, a.out}});
    o.overlay_dir = overlays->path().string();
  }
  LogInfo("detecting legs in {} with the {} detector", a.dataset, a.detector);
  const DetectSummary s = DetectDataset(dataset, scene, o, a.out, FrameProgress("detected"));
  if (overlays) overlays->Commit();
  std::printf("%s: %s\n", a.out.c_str(), s.BriefReport().c_str());
  if (!a.truth_report.empty()) {
    const DetectionTruthSummary t = EvaluateDetectionAgainstTruth(dataset, LoadObservations(a.out), a.threads);
    const nlohmann::json j = {{"format", "sgcal-detection-truth"}, {"version", 1}, {"dataset", a.dataset},
                              {"observations", a.out}, {"detector", a.detector}, {"detection_truth", t.ToJson()}};
    WriteTextFileAtomic(a.truth_report, j.dump(2) + "\n");
    std::printf("%s: %s\n", a.truth_report.c_str(), t.BriefReport().c_str());
  }
}

}  // namespace

void AddDetectCommand(CLI::App& app) {
  auto a = std::make_shared<DetectArgs>();
  CLI::App* cmd = app.add_subcommand(
      "detect",
      "Detect every observed leg's outline lines and axis in a dataset's images (observations JSON); the a priori "
      "model (--scene, else the dataset's scene.yaml) and the encoder readings predict where to look.");
  cmd->add_option("--dataset", a->dataset, "Dataset folder (with manifest.json)")->required();
  cmd->add_option("--out", a->out, "Observations file to write (JSON)")->required();
  cmd->add_option("--scene", a->scene, "Scene with the a priori model and nominal camera placements");
  cmd->add_option("--detector", a->detector, "baseline (pixel Canny + least squares), devernay (sub-pixel edges + robust TLS) or model (default: devernay refined by a blurred-step fit with shading ramps)")
      ->check(CLI::IsMember({"baseline", "devernay", "model"}));
  cmd->add_option("--threads", a->threads, "Frames detected in parallel (default 2); the output does not depend on it")
      ->check(CLI::Range(1, 64));
  cmd->add_flag("--model-free", a->model_free,
                "No a priori model: find pairs of long nearly parallel lines and write them per frame as numbered "
                "\"cylinders\" (u pointing up the image) instead of legs");
  cmd->add_flag("--fixed-edges", a->fixed_edges,
                "Fixed edge thresholds (5 / 15 grey levels per px) instead of 3 / 8 x the image's gradient noise: "
                "fewer dim legs found, those found slightly more accurate (docs/vision.md)");
  cmd->add_option("--model-error-scale", a->model_error_scale,
                  "Model detector: the reported outline offset sigma adds this many times the profiles' misfit "
                  "(residual beyond the image noise) over the edge slope to the edge points' scatter (default 3; "
                  "0: the scatter alone; docs/vision.md)")
      ->check(CLI::Range(0.0, 1000.0));
  cmd->add_option("--reach-error-scale", a->reach_error_scale,
                  "Model detector: each measured outline is refitted with the step fit reaching 1 px less into the "
                  "leg, and the reported outline offset sigma adds this many times how far the line moved (the "
                  "step model's error seen through its window; 0: off; docs/vision.md)")
      ->check(CLI::Range(0.0, 1000.0));
  cmd->add_option("--profile-consistency", a->profile_consistency_sd,
                  "Model detector: a profile whose own edge lies more than this many robust standard deviations "
                  "off the line through the other profiles' edges (another edge beside the outline: a floor edge, a "
                  "shadow) is left out and the line refitted, up to 3 rounds (e.g. 2.5; default 0: every profile "
                  "kept; docs/vision.md)")
      ->check(CLI::Range(0.0, 1000.0));
  cmd->add_flag("--step-curvature", a->step_curvature,
                "Model detector: on the leg's side of each outline a square-root shading ramp (a cylinder's normal "
                "turns as sqrt(distance) near its silhouette) instead of the linear one (docs/vision.md; off by "
                "default)");
  cmd->add_option("--inside-reach-px", a->inside_reach_px,
                  "Model detector: the step fit's profiles reach only this far into the leg (px, 1 to 4; default 0: "
                  "4 px, as outside). Near a polished leg's silhouette path-traced and real images darken over the "
                  "last 2-3 px, which one linear ramp over 4 px cannot follow: 3 lowers method ml's dX on 11 of 12 "
                  "image sets with reflections, but costs precision on sgcal's default images (docs/vision.md)")
      ->check(CLI::Range(0.0, 4.0));
  cmd->add_option("--edge-candidates", a->edge_candidates,
                  "Lines each outline's band may offer when a leg's first pair of lines is not as wide as predicted: "
                  "the pair closest to the predicted width is measured (the outline beside a highlight or a shadow; "
                  "default 3, 1: the first fit alone; docs/vision.md)")
      ->check(CLI::Range(1, 8));
  cmd->add_option("--pair-width-px", a->pair_width_px,
                  "A leg whose outlines are not as far apart as predicted (after --edge-candidates, before "
                  "--width-rescue) "
                  "gets a retry: each band's edge points are kept only where the other outline's band has one at "
                  "the predicted width, within this many px, and both lines are fitted again (e.g. 0.5; default 0: "
                  "off). More legs found on every image set measured; method ml's dX lower on 9 of 11 sets with "
                  "reflections, 1.14x higher on the default run (docs/vision.md)")
      ->check(CLI::Range(0.0, 2.0));
  cmd->add_flag("--width-rescue,!--no-width-rescue", a->width_rescue,
                "Model detector: a leg whose outlines are not as far apart as predicted, with no pair of its bands' "
                "lines of the predicted width, gets a second try, the outline that moved farther from its prediction "
                "refitted where the other one puts it (on by default; --no-width-rescue: off; docs/vision.md)");
  cmd->add_flag("--full-frame-edges", a->full_frame_edges,
                "Seek edge points over the whole frame, not only around the predicted outlines (the default: the "
                "same observations but for Canny's hysteresis through pixels outside the region, in less time; "
                "docs/vision.md)");
  cmd->add_option("--overlay", a->overlay, "Folder for overlay images (edge points green, fitted lines red; "
                                           "predicted outline samples hidden magenta, crowded orange)");
  cmd->add_option("--truth-report", a->truth_report,
                  "Also score the observations against the dataset's exact truth (recall, outline offset RMS and "
                  "signed bias; docs/vision.md) and write it as JSON (sgcal-detection-truth)");
  cmd->add_flag("--force", a->force,
                "Write the overlays into an existing folder that is not an earlier `sgcal detect --overlay` output "
                "(beside its files, replacing only same-named ones)");
  cmd->callback([a] { RunDetect(*a); });
}

}  // namespace sgcal
