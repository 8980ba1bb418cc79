#include "pipeline/simulation_study.h"

#include <algorithm>
#include <cmath>
#include <filesystem>

#include <fmt/format.h>

#include "calib/calibration_report.h"
#include "io/json_file.h"
#include "io/observations.h"
#include "pipeline/log.h"
#include "scenes/errors.h"
#include "scenes/scene_yaml.h"

namespace sgcal {
namespace {

namespace fs = std::filesystem;
using nlohmann::json;

json PerParameter(const std::array<double, kNumParameters>& v) {
  json o = json::object();
  for (int i = 0; i < kNumParameters; ++i) o[ParameterNames()[static_cast<size_t>(i)]] = v[static_cast<size_t>(i)];
  return o;
}

json TrialJson(const TrialRecord& t) {
  json j = {{"trial", t.trial}, {"ok", t.ok}};
  if (!t.ok) {
    j["error"] = t.error;
    return j;
  }
  j["error_m"] = PerParameter(t.error_m);
  if (t.predicted_std_m) j["predicted_std_m"] = PerParameter(*t.predicted_std_m);
  if (t.crlb_std_m) j["crlb_std_m"] = PerParameter(*t.crlb_std_m);
  j["clearance_tested"] = t.clearance_tested;
  j["clearance_flagged"] = t.clearance_flagged;
  if (t.accuracy_ok) {
    j["position_error_after_m"] = t.position_error_after_m;
    j["orientation_error_after_rad"] = t.orientation_error_after_rad;
  }
  return j;
}

json ReadingJson(const ReadingSummary& r) {
  json params = json::object();
  for (int i = 0; i < kNumParameters; ++i) {
    const ParameterStats& p = r.parameters[static_cast<size_t>(i)];
    json q = {{"mean_gain", p.mean_gain},
              {"median_gain", p.median_gain},
              {"mean_abs_error_m", p.mean_abs_error_m},
              {"paper_mean_gain", PaperTable2Gains()[static_cast<size_t>(i)]},
              {"bias_m", p.bias_m},
              {"rms_error_m", p.rms_error_m},
              {"observed_std_m", p.observed_std_m}};
    if (r.has_predicted_std) q["predicted_std_m"] = p.predicted_std_m;
    if (r.has_crlb) {
      q["crlb_std_m"] = p.crlb_std_m;
      q["efficiency"] = p.efficiency;
    }
    params[ParameterNames()[static_cast<size_t>(i)]] = q;
  }
  json trials = json::array();
  for (const TrialRecord& t : r.trials) trials.push_back(TrialJson(t));
  return {{"parameters", params},
          {"per_trial", trials},
          {"accuracy",
           {{"position_error_before_m", r.position_error_before_m},
            {"position_error_after_m", r.position_error_after_m},
            {"orientation_error_before_rad", r.orientation_error_before_rad},
            {"orientation_error_after_rad", r.orientation_error_after_rad}}},
          {"trials_ok", r.trials_ok},
          {"trials_failed", r.trials_failed},
          {"accuracy_failed_trials", r.accuracy_failed},
          {"joint_clearance",
           {{"injected_m", r.joint_clearance_m},
            {"joints_tested", r.clearance_tested},
            {"joints_flagged", r.clearance_flagged},
            {"flagged_fraction", r.clearance_tested ? static_cast<double>(r.clearance_flagged) / r.clearance_tested : 0.0}}},
          {"failures", r.failures}};  // no timings: the same seed gives the same bytes (they go to stdout)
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

// The trial's files; the observations, scenes and truth once (first method), every method's calibration as
// calibration_METHOD.json and the first's also as calibration.json.
void SaveTrial(const fs::path& dir, const Scene& scene, const TrialResult& tr, bool first_method) {
  const std::string method = ToString(tr.calibration.method);
  if (!first_method) {
    if (tr.ok) WriteTextFileAtomic((dir / ("calibration_" + method + ".json")).string(),
                                   CalibrationResultJson(tr.calibration).dump(2) + "\n");
    return;
  }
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
    const std::string text = CalibrationResultJson(tr.calibration).dump(2) + "\n";
    WriteTextFileAtomic((dir / "calibration.json").string(), text);
    WriteTextFileAtomic((dir / ("calibration_" + method + ".json")).string(), text);
  }
}

std::string Table(const std::vector<ReadingSummary>& summaries, const std::vector<std::string>& extra_lines,
                  AngleReading best) {
  std::string t;
  std::string head = fmt::format("{:<6} {:>9}", "param", "paper %");
  for (const ReadingSummary& s : summaries)
    head += fmt::format(" {:>10} {:>11}", std::string(ToString(s.reading)) + " %", std::string(ToString(s.reading)) + " err um");
  t += head + "\n";
  for (int i = 0; i < kNumParameters; ++i) {
    std::string row = fmt::format("{:<6} {:>9.1f}", ParameterNames()[static_cast<size_t>(i)],
                                  100.0 * PaperTable2Gains()[static_cast<size_t>(i)]);
    for (const ReadingSummary& s : summaries)
      row += fmt::format(" {:>10.1f} {:>11.1f}", 100.0 * s.parameters[static_cast<size_t>(i)].mean_gain,
                         1e6 * s.parameters[static_cast<size_t>(i)].mean_abs_error_m);
    t += row + "\n";
  }
  t += fmt::format("{:<12} {:<22} {:<22}\n", "", "dX before -> after", "dE before -> after");
  t += fmt::format("{:<12} {:7.3f} -> {:7.3f} mm     {:6.4f} -> {:6.4f} rad\n", "paper", 1.0, 0.08, 0.12, 0.018);
  for (const ReadingSummary& s : summaries)
    t += fmt::format("{:<12} {:7.3f} -> {:7.3f} mm     {:6.4f} -> {:6.4f} rad   ({} trials ok, {} failed, {} with FK "
                     "failing on the identified model, {:.1f} s)\n",
                     std::string("ours, ") + ToString(s.reading), s.position_error_before_m * 1e3,
                     s.position_error_after_m * 1e3, s.orientation_error_before_rad, s.orientation_error_after_rad,
                     s.trials_ok, s.trials_failed, s.accuracy_failed, s.seconds);
  for (const std::string& l : extra_lines) t += l + "\n";
  if (summaries.size() > 1) {
    std::string d;
    for (const ReadingSummary& s : summaries)
      d += fmt::format("{}{} {:.1f} %", d.empty() ? "" : ", ", ToString(s.reading), 100.0 * XyGainDistance(s));
    t += fmt::format("Table 1 read in {} reproduces the paper (mean |gain - Table 2| over x, y: {})\n", ToString(best), d);
  }
  return t;
}

}  // namespace

std::string SimulationStudyOptions::Validate() const {
  if (readings.empty()) return "readings: expected deg, rad or both, got none";
  if (methods.empty()) return "methods: expected paper, ml or both, got none";
  return simulation.Validate();
}

SimulationStudyResult RunSimulationStudy(const Scene& scene, std::uint64_t seed, const SimulationStudyOptions& options) {
  if (std::string e = options.Validate(); !e.empty()) throw InputError("simulate: " + e);
  SimulationStudyResult result;
  SimulationOptions o = options.simulation;
  o.cramer_rao = true;
  json readings_json = json::object();
  std::vector<std::string> extra_lines, efficiency_lines;
  for (AngleReading reading : options.readings) {
    o.reading = reading;
    const std::string reading_name = ToString(reading);
    json per_method = json::object();
    for (size_t mi = 0; mi < options.methods.size(); ++mi) {
      o.calibration.method = options.methods[mi];
      const std::string method = ToString(o.calibration.method);
      LogInfo("simulate: {} trials of the paper protocol on scene '{}', Table 1 read in {}, method {}, seed {}, {} threads",
              o.trials, scene.name, reading_name, method, seed, o.threads);
      auto on_trial = [&](const TrialResult& tr) {
        if (!tr.ok) LogInfo("simulate: trial {} failed: {}", tr.trial, tr.error);
        if (!options.observations_dir.empty())
          SaveTrial(fs::path(options.observations_dir) / reading_name / fmt::format("trial_{:03d}", tr.trial), scene, tr,
                    mi == 0);
      };
      const ReadingSummary s =
          RunSimulation(scene, seed, o, on_trial, FrameProgress("simulated (" + reading_name + ", " + method + ")"));
      if (s.trials_ok == 0)
        throw RunError(fmt::format("simulate: every trial failed with Table 1 read in {} (method {}); first: {}",
                                   reading_name, method, s.failures.empty() ? "?" : s.failures.front()));
      per_method[method] = ReadingJson(s);
      if (s.has_crlb) {
        std::vector<double> eff, ratio;
        for (const ParameterStats& p : s.parameters) {
          eff.push_back(p.efficiency);
          if (s.has_predicted_std && p.rms_error_m > 0) ratio.push_back(p.predicted_std_m / p.rms_error_m);
        }
        std::sort(eff.begin(), eff.end());
        std::string line = fmt::format("{:<12} Cramer-Rao efficiency (CRLB / MSE) over the 30 parameters: median {:.2f}, "
                                       "min {:.2f} (method {})",
                                       "ours, " + reading_name, eff[eff.size() / 2], eff.front(), method);
        if (!ratio.empty()) {
          std::sort(ratio.begin(), ratio.end());
          line += fmt::format("; predicted std / RMS error {:.2f}..{:.2f}", ratio.front(), ratio.back());
        }
        efficiency_lines.push_back(line);
      }
      if (mi == 0 && s.clearance_tested > 0)
        efficiency_lines.push_back(fmt::format(
            "{:<12} joint-clearance test (eq. 6, chi^2 at alpha {:.3g}): {} of {} base joints flagged ({:.1f} %), "
            "{:.1f} um injected", "ours, " + reading_name, o.calibration.joint_centre.clearance_alpha,
            s.clearance_flagged, s.clearance_tested, 100.0 * s.clearance_flagged / s.clearance_tested,
            s.joint_clearance_m * 1e6));
      if (mi == 0) {
        result.first_method.push_back(s);
      } else {
        extra_lines.push_back(fmt::format("{:<12} {:7.3f} -> {:7.3f} mm     {:6.4f} -> {:6.4f} rad   (method {})",
                                          "ours, " + reading_name, s.position_error_before_m * 1e3,
                                          s.position_error_after_m * 1e3, s.orientation_error_before_rad,
                                          s.orientation_error_after_rad, method));
      }
    }
    json R = per_method[ToString(options.methods[0])];
    if (options.methods.size() > 1) R["methods"] = per_method;
    readings_json[reading_name] = R;
  }
  // Which reading reproduces the paper: gains of x, y closest to Table 2.
  AngleReading best = AngleReading::kDegrees;
  double best_score = 1e300;
  for (const ReadingSummary& s : result.first_method) {
    const double score = XyGainDistance(s);
    if (score < best_score) best_score = score, best = s.reading;
  }
  std::vector<std::string> method_names;
  for (CalibrationMethod m : options.methods) method_names.push_back(ToString(m));
  result.simulation = {{"format", "sgcal-simulation"},
                       {"version", 1},
                       {"protocol", "paper"},
                       {"trials", o.trials},
                       {"seed", seed},
                       {"scene", scene.name},
                       {"axis_point", ToString(o.calibration.axis_point)},
                       {"methods", method_names},
                       {"ground_truth", ParametersJson(ParametersFromPlatform(scene.platform))},
                       {"paper", {{"position_error_before_m", 1e-3}, {"position_error_after_m", 0.08e-3},
                                  {"orientation_error_before_rad", 0.12}, {"orientation_error_after_rad", 0.018}}},
                       {"reproduces_paper", ToString(best)},
                       {"readings", readings_json}};
  extra_lines.insert(extra_lines.end(), efficiency_lines.begin(), efficiency_lines.end());
  result.table = Table(result.first_method, extra_lines, best);
  return result;
}

}  // namespace sgcal
