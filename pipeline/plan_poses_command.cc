#include "pipeline/plan_poses_command.h"

#include <cstdio>
#include <memory>
#include <optional>
#include <string>

#include <fmt/format.h>

#include "calib/pose_selection.h"
#include "io/json_file.h"
#include "io/output_dir.h"
#include "pipeline/log.h"
#include "scenes/default_scene.h"
#include "scenes/errors.h"
#include "scenes/scene_yaml.h"

namespace sgcal {
namespace {

struct PlanPosesArgs {
  std::string scene_file, out, reading = "deg";
  std::optional<std::uint64_t> seed;
  int count = 15, candidates = 3000, exchange_passes = 4;
};

void RunPlanPoses(const PlanPosesArgs& a) {
  PrepareOutputFile(a.out, "--out", {a.scene_file});
  Scene scene = a.scene_file.empty() ? DefaultScene() : LoadSceneFile(a.scene_file);
  PoseSelectionOptions o;
  o.count = a.count;
  o.candidates = a.candidates;
  o.exchange_passes = a.exchange_passes;
  o.noise.reading = *ParseAngleReading(a.reading);  // the option checks the word
  if (std::string e = o.Validate(); !e.empty()) throw InputError("plan-poses: " + e);
  const std::uint64_t seed = a.seed.value_or(scene.seed);
  LogInfo("plan-poses: {} of {} candidate poses of scene '{}' for the D-optimal ml bound (Table 1 in {}), seed {}",
          o.count, o.candidates, scene.name, a.reading, seed);
  const PoseSelectionResult r = SelectPoses(scene, seed, o, FrameProgress("planned (greedy, exchange)", "steps"));
  PosePlan plan = scene.pose_plan;
  plan.kind = PosePlan::Kind::kExplicit;
  plan.poses.clear();
  for (const Iso3& T : r.poses) plan.poses.push_back(ExplicitPose{T, std::nullopt});
  scene.pose_plan = plan;
  scene.name += fmt::format("-planned-{}", o.count);
  WriteTextFileAtomic(a.out, SceneToYaml(scene));
  std::printf("%-6s %14s %18s %7s\n", "param", "planned std um", "paper plan std um", "ratio");
  for (int i = 0; i < kNumParameters; ++i) {
    const size_t k = static_cast<size_t>(i);
    std::printf("%-6s %14.2f %18.2f %7.2f\n", ParameterNames()[k].c_str(), 1e6 * r.std_m[k], 1e6 * r.reference_std_m[k],
                r.reference_std_m[k] / r.std_m[k]);
  }
  std::printf("geometric mean %6.2f um planned, %6.2f um for the paper's plan of %d poses (extreme leg lengths): %.2fx "
              "smaller; log det %.1f vs %.1f; %d candidates, %d exchanges\n",
              1e6 * r.GeometricMeanStd(), 1e6 * r.ReferenceGeometricMeanStd(), o.count,
              r.ReferenceGeometricMeanStd() / r.GeometricMeanStd(), r.log_det, r.reference_log_det, r.candidates,
              r.exchanges);
  std::printf("%s: scene '%s' with the %d planned poses (explicit plan)\n", a.out.c_str(), scene.name.c_str(), o.count);
}

}  // namespace

void AddPlanPosesCommand(CLI::App& app) {
  auto a = std::make_shared<PlanPosesArgs>();
  CLI::App* cmd = app.add_subcommand(
      "plan-poses",
      "Choose --count platform poses of the scene's workspace that make the calibration best determined: the "
      "D-optimal index (log det of the 30 parameters' Fisher information) of method ml's Cramer-Rao bound under the "
      "paper protocol's noise, greedy then Fedorov exchange over candidate poses. Writes the scene with that explicit "
      "pose plan, and prints the predicted standard deviations beside the paper's extreme-leg plan of the same size.");
  cmd->add_option("--scene", a->scene_file, "Scene (its platform, cameras, workspace; default: built-in 'deltalab')");
  cmd->add_option("--count", a->count, "Poses to choose, T (default 15)")->check(CLI::Range(1, 20000));
  cmd->add_option("--out", a->out, "Scene file to write (YAML) with the planned poses")->required();
  cmd->add_option("--candidates", a->candidates, "Candidate poses drawn from the workspace (default 3000)")
      ->check(CLI::Range(10, 20000));
  cmd->add_option("--exchange-passes", a->exchange_passes, "Fedorov exchange passes after the greedy start (default 4)")
      ->check(CLI::Range(0, 100));
  cmd->add_option("--readings", a->reading, "Table 1's angle unit for the noise model: deg (default) or rad")
      ->check(CLI::IsMember({"deg", "rad"}));
  cmd->add_option("--seed", a->seed, "Seed of the candidates and of the paper plan compared with (default: the scene's)");
  cmd->callback([a] { RunPlanPoses(*a); });
}

}  // namespace sgcal
