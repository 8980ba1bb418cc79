#include "pipeline/simulate_command.h"

#include <cmath>
#include <cstdio>
#include <filesystem>
#include <memory>
#include <optional>
#include <sstream>
#include <string>

#include <fmt/format.h>
#include <nlohmann/json.hpp>

#include "calib/simulation.h"
#include "pipeline/calibration_report.h"
#include "pipeline/log.h"
#include "pipeline/output_dir.h"
#include "render/image_io.h"
#include "scenes/default_scene.h"
#include "scenes/errors.h"
#include "scenes/scene_yaml.h"

namespace sgcal {
namespace {

namespace fs = std::filesystem;
using nlohmann::json;

struct SimulateArgs {
  std::string scene_file, out, protocol = "paper", readings = "deg,rad", axis_point = "ls", save_observations,
      methods = "paper";
  std::optional<std::uint64_t> seed;
  int trials = 100, threads = 2;
};

std::vector<std::string> SplitList(const std::string& s) {
  std::vector<std::string> out;
  std::stringstream ss(s);
  for (std::string item; std::getline(ss, item, ',');)
    if (!item.empty()) out.push_back(item);
  return out;
}

json ReadingJson(const ReadingSummary& r) {
  json params = json::object();
  for (int i = 0; i < kNumParameters; ++i) {
    const ParameterStats& p = r.parameters[static_cast<size_t>(i)];
    params[ParameterNames()[static_cast<size_t>(i)]] = {{"mean_gain", p.mean_gain},
                                                        {"median_gain", p.median_gain},
                                                        {"mean_abs_error_m", p.mean_abs_error_m},
                                                        {"paper_mean_gain", PaperTable2Gains()[static_cast<size_t>(i)]}};
  }
  return {{"parameters", params},
          {"accuracy",
           {{"position_error_before_m", r.position_error_before_m},
            {"position_error_after_m", r.position_error_after_m},
            {"orientation_error_before_rad", r.orientation_error_before_rad},
            {"orientation_error_after_rad", r.orientation_error_after_rad}}},
          {"trials_ok", r.trials_ok},
          {"trials_failed", r.trials_failed},
          {"accuracy_failed_trials", r.accuracy_failed},
          {"failures", r.failures},
          {"seconds", r.seconds}};
}

// Mean |gain - paper gain| over the x and y components (Table 2's well-determined ones).
double XyGainDistance(const ReadingSummary& r) {
  double sum = 0.0;
  int n = 0;
  for (int i = 0; i < 24; ++i) {
    const char c = ParameterNames()[static_cast<size_t>(i)][0];
    if (c != 'x' && c != 'y') continue;
    sum += std::abs(r.parameters[static_cast<size_t>(i)].mean_gain - PaperTable2Gains()[static_cast<size_t>(i)]);
    ++n;
  }
  return sum / n;
}

void SaveTrial(const fs::path& dir, const Scene& scene, const TrialResult& tr) {
  fs::create_directories(dir);
  SaveObservations(tr.observations, (dir / "observations.json").string());
  WriteTextFileAtomic((dir / "truth.yaml").string(), SceneToYaml(scene));
  if (tr.a_priori) {
    Scene apriori = scene;
    apriori.platform = *tr.a_priori;
    apriori.name = scene.name + "-a-priori";
    WriteTextFileAtomic((dir / "a_priori.yaml").string(), SceneToYaml(apriori));
  }
  const json gt = {{"format", "sgcal-calibration"}, {"version", 1}, {"method", "ground_truth"},
                   {"parameters", ParametersJson(tr.ground_truth)}};
  WriteTextFileAtomic((dir / "ground_truth.json").string(), gt.dump(2) + "\n");
  if (tr.ok) {
    WriteTextFileAtomic((dir / "calibration.json").string(), CalibrationResultJson(tr.calibration).dump(2) + "\n");
  }
}

void RunSimulate(const SimulateArgs& a) {
  if (a.protocol != "paper") throw InputError(fmt::format("--protocol: expected paper, got '{}'", a.protocol));
  Scene scene = a.scene_file.empty() ? DefaultScene() : LoadSceneFile(a.scene_file);
  const std::uint64_t seed = a.seed.value_or(scene.seed);
  const std::vector<std::string> readings = SplitList(a.readings);
  if (readings.empty()) throw InputError("--readings: expected deg, rad or deg,rad, got an empty list");
  for (const std::string& r : readings)
    if (r != "deg" && r != "rad") throw InputError(fmt::format("--readings: expected deg or rad, got '{}'", r));
  SimulationOptions o;
  o.trials = a.trials;
  o.threads = a.threads;
  o.calibration.axis_point = ParseAxisPoint(a.axis_point);
  StagedOutputDir out(a.out);
  std::optional<StagedOutputDir> obs_out;
  if (!a.save_observations.empty()) obs_out.emplace(a.save_observations, "--save-observations");

  const std::vector<std::string> methods = SplitList(a.methods);
  if (methods.empty()) throw InputError("--methods: expected paper, ml or paper,ml, got an empty list");
  for (const std::string& m : methods)
    if (m != "paper" && m != "ml") throw InputError(fmt::format("--methods: expected paper or ml, got '{}'", m));
  json readings_json = json::object();
  std::vector<ReadingSummary> summaries;        // first method, per reading
  std::vector<std::string> extra_lines;
  for (const std::string& reading : readings) {
    o.reading = reading;
    json per_method = json::object();
    for (size_t mi = 0; mi < methods.size(); ++mi) {
      o.calibration.method = methods[mi];
      if (std::string e = o.Validate(); !e.empty()) throw InputError("simulate: " + e);
      LogInfo("simulate: {} trials of the paper protocol on scene '{}', Table 1 read in {}, method {}, seed {}, {} threads",
              o.trials, scene.name, reading, methods[mi], seed, o.threads);
      auto on_trial = [&](const TrialResult& tr) {
        if (!tr.ok) LogInfo("simulate: trial {} failed: {}", tr.trial, tr.error);
        if (obs_out && mi == 0) SaveTrial(obs_out->path() / reading / fmt::format("trial_{:03d}", tr.trial), scene, tr);
      };
      const ReadingSummary s =
          RunSimulation(scene, seed, o, on_trial, FrameProgress("simulated (" + reading + ", " + methods[mi] + ")"));
      if (s.trials_ok == 0)
        throw RunError(fmt::format("simulate: every trial failed with Table 1 read in {} (method {}); first: {}", reading,
                                   methods[mi], s.failures.empty() ? "?" : s.failures.front()));
      per_method[methods[mi]] = ReadingJson(s);
      if (mi == 0) {
        summaries.push_back(s);
      } else {
        extra_lines.push_back(fmt::format("{:<12} {:7.3f} -> {:7.3f} mm     {:6.4f} -> {:6.4f} rad   (method {})",
                                          "ours, " + reading, s.position_error_before_m * 1e3,
                                          s.position_error_after_m * 1e3, s.orientation_error_before_rad,
                                          s.orientation_error_after_rad, methods[mi]));
      }
    }
    json R = per_method[methods[0]];
    if (methods.size() > 1) R["methods"] = per_method;
    readings_json[reading] = R;
  }
  // Which reading reproduces the paper: gains of x, y closest to Table 2 and dX after near 0.08 mm.
  std::string best;
  double best_score = 1e300;
  for (const ReadingSummary& s : summaries) {
    const double score = XyGainDistance(s);
    if (score < best_score) best_score = score, best = s.reading;
  }
  IdentificationParameters gt = ParametersFromPlatform(scene.platform);
  const json root = {{"format", "sgcal-simulation"},
                     {"version", 1},
                     {"protocol", a.protocol},
                     {"trials", o.trials},
                     {"seed", seed},
                     {"scene", scene.name},
                     {"axis_point", a.axis_point},
                     {"methods", methods},
                     {"ground_truth", ParametersJson(gt)},
                     {"paper", {{"position_error_before_m", 1e-3}, {"position_error_after_m", 0.08e-3},
                                {"orientation_error_before_rad", 0.12}, {"orientation_error_after_rad", 0.018}}},
                     {"reproduces_paper", best},
                     {"readings", readings_json}};
  WriteTextFileAtomic(out.file("simulation.json"), root.dump(2) + "\n");
  RunPlotScript("plot_figure5.py", {out.file("simulation.json"), out.file("figure5.png")});

  // The table on stdout: our mean gains beside Table 2.
  std::string head = fmt::format("{:<6} {:>9}", "param", "paper %");
  for (const ReadingSummary& s : summaries) head += fmt::format(" {:>10} {:>11}", s.reading + " %", s.reading + " err um");
  std::printf("%s\n", head.c_str());
  for (int i = 0; i < kNumParameters; ++i) {
    std::string row = fmt::format("{:<6} {:>9.1f}", ParameterNames()[static_cast<size_t>(i)],
                                  100.0 * PaperTable2Gains()[static_cast<size_t>(i)]);
    for (const ReadingSummary& s : summaries)
      row += fmt::format(" {:>10.1f} {:>11.1f}", 100.0 * s.parameters[static_cast<size_t>(i)].mean_gain,
                         1e6 * s.parameters[static_cast<size_t>(i)].mean_abs_error_m);
    std::printf("%s\n", row.c_str());
  }
  std::printf("%-12s %-22s %-22s\n", "", "dX before -> after", "dE before -> after");
  std::printf("%-12s %7.3f -> %7.3f mm     %6.4f -> %6.4f rad\n", "paper", 1.0, 0.08, 0.12, 0.018);
  for (const ReadingSummary& s : summaries)
    std::printf("%-12s %7.3f -> %7.3f mm     %6.4f -> %6.4f rad   (%d trials ok, %d failed, %d with FK failing on "
                "the identified model, %.1f s)\n",
                ("ours, " + s.reading).c_str(), s.position_error_before_m * 1e3, s.position_error_after_m * 1e3,
                s.orientation_error_before_rad, s.orientation_error_after_rad, s.trials_ok, s.trials_failed,
                s.accuracy_failed, s.seconds);
  for (const std::string& l : extra_lines) std::printf("%s\n", l.c_str());
  if (summaries.size() > 1)
    std::printf("Table 1 read in %s reproduces the paper (mean |gain - Table 2| over x, y: %s)\n", best.c_str(),
                [&] {
                  std::string t;
                  for (const ReadingSummary& s : summaries)
                    t += fmt::format("{}{} {:.1f} %", t.empty() ? "" : ", ", s.reading, 100.0 * XyGainDistance(s));
                  return t;
                }()
                    .c_str());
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
  cmd->add_option("--threads", a->threads, "Trials run in parallel (default 2); results do not depend on it")
      ->check(CLI::Range(1, 256));
  cmd->add_option("--save-observations", a->save_observations,
                  "Folder for each trial's injected observations, true and a priori scenes (READING/trial_NNN/)");
  cmd->add_option("--out", a->out, "Output folder (simulation.json, figure5.png)")->required();
  cmd->callback([a] { RunSimulate(*a); });
}

}  // namespace sgcal
