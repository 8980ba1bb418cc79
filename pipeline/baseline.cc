#include "pipeline/baseline.h"

#include <cmath>
#include <sstream>

#include <fmt/format.h>

#include "io/json_file.h"
#include "scenes/errors.h"
#include "scenes/identification.h"

namespace sgcal {
namespace {

using nlohmann::json;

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

std::string ExpectOptions::Validate() const {
  if (!(relative_tolerance >= 0.0 && std::isfinite(relative_tolerance)))
    return fmt::format("relative tolerance: expected a finite number >= 0, got {}", relative_tolerance);
  if (!(absolute_tolerance_m >= 0.0) || !(absolute_tolerance_rad >= 0.0)) return "absolute tolerances: expected >= 0";
  return "";
}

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

}  // namespace sgcal
