#include "pipeline/simulate_command.h"

#include <cstdio>
#include <memory>
#include <optional>
#include <string>

#include <fmt/format.h>

#include "io/json_file.h"
#include "pipeline/cli_options.h"
#include "io/output_dir.h"
#include "pipeline/plot.h"
#include "pipeline/simulation_study.h"
#include "scenes/default_scene.h"
#include "scenes/errors.h"
#include "scenes/scene_yaml.h"

namespace sgcal {
namespace {

struct SimulateArgs {
  std::string scene_file, out, protocol = "paper", readings = "deg,rad", axis_point = "ls", save_observations,
      methods = "paper", ml_weighting = "auto";
  std::optional<std::uint64_t> seed;
  int trials = 100, threads = 2;
  double joint_clearance_um = 0.0, clearance_alpha = 0.05;
  bool force = false;
};

void RunSimulate(const SimulateArgs& a) {
  const Scene scene = a.scene_file.empty() ? DefaultScene() : LoadSceneFile(a.scene_file);
  SimulationStudyOptions o;
  o.readings = ParseEnumList(a.readings, "--readings", "deg or rad", ParseAngleReading);
  o.methods = ParseEnumList(a.methods, "--methods", "paper or ml", ParseCalibrationMethod);
  o.simulation.trials = a.trials;
  o.simulation.threads = a.threads;
  o.simulation.calibration.axis_point = ParseAxisPoint(a.axis_point);
  o.simulation.calibration.ml.weighting = *ParsePlaneWeighting(a.ml_weighting);
  o.simulation.joint_clearance_m = a.joint_clearance_um * 1e-6;
  o.simulation.calibration.joint_centre.clearance_alpha = a.clearance_alpha;
  if (std::string e = o.Validate(); !e.empty()) throw InputError("simulate: " + e);
  if (!a.save_observations.empty() &&
      (PathContains(a.out, a.save_observations) || PathContains(a.save_observations, a.out)))
    throw InputError(fmt::format("--save-observations {}: expected a folder apart from --out {}", a.save_observations, a.out));
  StagedOutputDir out(a.out, OutputOptions{"--out", "simulate", a.force, {a.scene_file}});
  std::optional<StagedOutputDir> obs_out;
  if (!a.save_observations.empty()) {
    obs_out.emplace(a.save_observations,
                    OutputOptions{"--save-observations", "simulate --save-observations", a.force, {a.scene_file}});
    o.observations_dir = obs_out->path().string();
  }
  const SimulationStudyResult r = RunSimulationStudy(scene, a.seed.value_or(scene.seed), o);
  WriteTextFileAtomic(out.file("simulation.json"), r.simulation.dump(2) + "\n");
  RunPlotScript("plot_figure5.py", {out.file("simulation.json"), out.file("figure5.png")});
  std::printf("%s", r.table.c_str());
  out.Commit();
  if (obs_out) obs_out->Commit();
  std::printf("%s: simulation.json, figure5.png\n", out.final_path().string().c_str());
}

}  // namespace

void AddSimulateCommand(CLI::App& app) {
  auto a = std::make_shared<SimulateArgs>();
  CLI::App* cmd = app.add_subcommand(
      "simulate",
      "The paper's simulation study (section 4.3): noise with Table 1's standard deviations injected on the measured "
      "leg axes, encoder noise 3 um, a priori = model + uniform 2 mm, 15 poses with extreme leg lengths, 3 images per "
      "pose, the paper's identification (or --methods); mean gains beside Table 2 and dX, dE beside the paper's, for both readings "
      "of Table 1's angle unit. Writes DIR/simulation.json and a Figure 5-style plot.");
  cmd->add_option("--scene", a->scene_file, "Scene whose platform is the ground truth (default: built-in 'deltalab')");
  cmd->add_option("--protocol", a->protocol, "Protocol (only 'paper', section 4.3.2)")->check(CLI::IsMember({"paper"}));
  cmd->add_option("--trials", a->trials, "Number of simulated calibrations (default 100)")->check(CLI::Range(1, 100000));
  cmd->add_option("--seed", a->seed, "Seed (default: the scene's); trial t uses streams keyed on (seed, t)");
  cmd->add_option("--readings", a->readings, "Units to read Table 1's angles in: deg, rad or deg,rad (default)");
  cmd->add_option("--methods", a->methods,
                  "Calibration methods, comma-separated (paper, ml); the first fills each reading's fields, all are "
                  "under \"methods\" (default paper)");
  cmd->add_option("--axis-point", a->axis_point, "Axis point fed to eq. 6: ls (default, M_LS) or svd (M_SVD)")
      ->check(CLI::IsMember({"ls", "svd"}));
  cmd->add_option("--ml-weighting", a->ml_weighting,
                  "Method ml's plane residuals: auto (default; here the same as covariance: whitened by the injected "
                  "noise) or isotropic (one robust sigma)")
      ->check(CLI::IsMember({"auto", "covariance", "isotropic"}));
  cmd->add_option("--joint-clearance-um", a->joint_clearance_um,
                  "Inject joint clearance: every joint centre moves within a ball of this radius (um) from pose to "
                  "pose (default 0); the joint-clearance test's detections are reported")
      ->check(CLI::Range(0.0, 9999.0));
  cmd->add_option("--clearance-alpha", a->clearance_alpha,
                  "False-alarm rate of the joint-clearance test (default 0.05)")
      ->check(CLI::Range(1e-9, 0.5));
  cmd->add_option("--threads", a->threads, "Trials run in parallel (default 2); results do not depend on it")
      ->check(CLI::Range(1, 256));
  cmd->add_option("--save-observations", a->save_observations,
                  "Folder for each trial's injected observations, true and a priori scenes (READING/trial_NNN/)");
  cmd->add_option("--out", a->out, "Output folder (simulation.json, figure5.png); replaced when it is an earlier "
                  "`sgcal simulate` output, refused when it is another non-empty folder (unless --force)")->required();
  cmd->add_flag("--force", a->force, "Write into existing folders that are not earlier outputs of this command");
  cmd->callback([a] { RunSimulate(*a); });
}

}  // namespace sgcal
