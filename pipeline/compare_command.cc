#include "pipeline/compare_command.h"

#include <cstdio>
#include <fstream>
#include <memory>
#include <sstream>
#include <string>

#include <fmt/format.h>
#include <nlohmann/json.hpp>

#include "calib/evaluation.h"
#include "calib/calibration_report.h"
#include "io/json_file.h"
#include "io/output_dir.h"
#include "scenes/errors.h"
#include "scenes/random.h"
#include "scenes/scene_yaml.h"

namespace sgcal {
namespace {

using nlohmann::json;

struct CompareArgs {
  std::string result, truth, a_priori, out;
  int poses = 10;
  std::uint64_t seed = 1;
};

IdentificationParameters ReadParameters(const std::string& path) {
  const json j = ReadJsonFile(path, "sgcal-calibration");
  if (!j.contains("parameters") || !j["parameters"].is_object())
    throw InputError(path, "parameters", "an object with the 30 parameters", "nothing");
  IdentificationParameters p;
  for (int i = 0; i < kNumParameters; ++i) {
    const std::string& name = ParameterNames()[static_cast<size_t>(i)];
    const json& v = j["parameters"].contains(name) ? j["parameters"][name] : json();
    if (!v.is_number()) throw InputError(path, "parameters." + name, "a number (m)", v.is_null() ? "nothing" : ShortJson(v));
    p[i] = v.get<double>();
  }
  return p;
}

void RunCompare(const CompareArgs& a) {
  if (!a.out.empty()) PrepareOutputFile(a.out, "--out", {a.result, a.truth, a.a_priori});
  const Scene truth = LoadSceneFile(a.truth);
  const IdentificationParameters gt = ParametersFromPlatform(truth.platform);
  const IdentificationParameters id = ReadParameters(a.result);
  const IdentificationParameters ini = a.a_priori.empty() ? gt : ParametersFromPlatform(LoadSceneFile(a.a_priori).platform);
  const auto readings = RandomAccuracyReadings(truth.platform, a.seed, a.poses);
  const AccuracySummary after = EvaluateAccuracy(gt, id, truth.platform, readings);
  const AccuracySummary before = EvaluateAccuracy(gt, ini, truth.platform, readings);
  std::printf("%s", Table2Text(gt, ini, id).c_str());
  std::printf("dX (eq. 13, %d random poses): %s mm; dE (eq. 14): %s rad%s\n", after.poses,
              after.poses ? fmt::format("{:.4f}", after.mean_position_error_m * 1e3).c_str() : "FK failed",
              after.poses ? fmt::format("{:.5f}", after.mean_orientation_error_rad).c_str() : "FK failed",
              a.a_priori.empty() ? ""
                                 : fmt::format(" (a priori: {:.4f} mm, {:.5f} rad)", before.mean_position_error_m * 1e3,
                                               before.mean_orientation_error_rad)
                                       .c_str());
  if (!a.out.empty()) {
    const json j = {{"format", "sgcal-comparison"}, {"version", 1}, {"result", a.result}, {"truth", a.truth},
                    {"parameters", ParametersReportJson(gt, ini, id)}, {"accuracy", AccuracyJson(before, after)}};
    WriteTextFileAtomic(a.out, j.dump(2) + "\n");
  }
}

}  // namespace

void AddCompareCommand(CLI::App& app) {
  auto a = std::make_shared<CompareArgs>();
  CLI::App* cmd = app.add_subcommand(
      "compare", "Compare a calibration result with a ground-truth scene: per-parameter errors and gains (eq. 12, "
                 "with --a-priori), dX and dE (eq. 13-14) over random poses.");
  cmd->add_option("--result", a->result, "Calibration result (sgcal-calibration JSON)")->required();
  cmd->add_option("--truth", a->truth, "Scene whose platform is the ground truth (YAML)")->required();
  cmd->add_option("--a-priori", a->a_priori, "Scene with the a priori platform, for gains and 'before' figures");
  cmd->add_option("--poses", a->poses, "Random poses for dX, dE (default 10)")->check(CLI::Range(1, 100000));
  cmd->add_option("--seed", a->seed, "Seed of the random poses (default 1)");
  cmd->add_option("--out", a->out, "Also write the comparison as JSON (sgcal-comparison)");
  cmd->callback([a] { RunCompare(*a); });
}

}  // namespace sgcal
