#include <cstdio>
#include <memory>
#include <sstream>
#include <string>
#include <vector>

#include <CLI/CLI.hpp>

#include "pipeline/evaluate_detector_command.h"
#include "pipeline/detector_evaluation.h"
#include "io/output_dir.h"
#include "pipeline/cli_options.h"
#include "pipeline/log.h"
#include "scenes/errors.h"

namespace sgcal {
namespace {

struct Args {
  std::string scene, out, noise = "0.5,1,2,4", detectors = "baseline,devernay,model";
  int shots = 10, samples = 16;
  std::uint64_t seed = 1;
  bool force = false, reflections = false;
  double inside_reach_px = 0.0;
};

std::vector<std::string> Split(const std::string& s) {
  std::vector<std::string> parts;
  std::stringstream ss(s);
  std::string item;
  while (std::getline(ss, item, ',')) parts.push_back(item);
  return parts;
}

void Run(const Args& a) {
  EvaluateDetectorOptions o;
  o.noise_dn.clear();
  for (const std::string& n : Split(a.noise)) {
    try {
      size_t used = 0;
      o.noise_dn.push_back(std::stod(n, &used));
      if (used != n.size()) throw std::invalid_argument(n);
    } catch (const std::exception&) {
      throw InputError("--noise: expected a comma-separated list of numbers (DN), got '" + a.noise + "'");
    }
  }
  o.detectors.clear();
  for (const std::string& d : Split(a.detectors)) o.detectors.push_back(ParseDetectorKind(d));
  o.shots = a.shots;
  o.samples_per_pixel = a.samples;
  o.reflections = a.reflections;
  o.inside_reach_px = a.inside_reach_px;
  o.seed = a.seed;
  if (const std::string e = o.Validate(); !e.empty()) throw InputError(NameDetectorFlag("evaluate-detector: " + e));
  StagedOutputDir out(a.out, OutputOptions{"--out", "evaluate-detector", a.force, {a.scene}});
  const EvaluateDetectorSummary s = EvaluateDetectors(a.scene, o, out.path().string());
  out.Commit();
  std::printf("%-10s %-9s %12s %12s %12s\n", "noise_dn", "detector", "offset std", "offset bias", "CRLB (px)");
  for (const auto& r : s.rows)
    if (r.metric == "offset_px")
      std::printf("%-10.3g %-9s %12.5f %12.5f %12.5f\n", r.noise_dn, r.detector.c_str(), r.std, r.bias, r.crlb);
  for (const auto& [name, ms] : s.ms_per_image) std::printf("%s: %.1f ms per image (median)\n", name.c_str(), ms);
  std::printf("%s: detector_evaluation.csv, .json%s\n", a.out.c_str(), ", .png (when matplotlib is available)");
}

}  // namespace

void AddEvaluateDetectorCommand(CLI::App& app) {
  auto a = std::make_shared<Args>();
  CLI::App* cmd = app.add_subcommand(
      "evaluate-detector",
      "The paper's measurement-noise experiment (section 4.2) on rendered images: bias and standard deviation of the "
      "line offset and angle, axis angles and axis points per detector and noise level, beside Table 1 and the "
      "Cramer-Rao bound; CSV, JSON and a plot in --out.");
  cmd->add_option("--scene", a->scene, "Scene file; default the built-in scene (its first camera is used)");
  cmd->add_option("--noise", a->noise, "Comma-separated noise levels, DN rms of additive Gaussian noise (default 0.5,1,2,4)");
  cmd->add_option("--detectors", a->detectors, "Comma-separated detectors (default baseline,devernay,model)");
  cmd->add_option("--shots", a->shots, "Images per pose and noise level (default 10)")->check(CLI::Range(2, 10000));
  cmd->add_option("--samples", a->samples, "Render samples per pixel (default 16)")->check(CLI::Range(1, 4096));
  cmd->add_option("--seed", a->seed, "Noise seed (default 1)");
  cmd->add_flag("--reflections", a->reflections,
                "Render with the environment as a path tracer sees it (sgcal render --reflections; docs/render.md)");
  cmd->add_option("--inside-reach-px", a->inside_reach_px,
                  "Model detector: the step fit's profiles reach only this far into the leg (px, 1 to 4; sgcal detect "
                  "--inside-reach-px; default 0: 4 px)")
      ->check(CLI::Range(0.0, 4.0));
  cmd->add_option("--out", a->out, "Output folder (replaced when it is an earlier evaluate-detector output)")->required();
  cmd->add_flag("--force", a->force, "Write into an existing folder that is not an earlier evaluate-detector output");
  cmd->callback([a] { Run(*a); });
}

}  // namespace sgcal
