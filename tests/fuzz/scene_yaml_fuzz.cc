// Fuzz target: scene files (scenes/scene_yaml.h). The input is the YAML text;
// ParseSceneYaml parses and fully validates it (platform, cameras, lights,
// materials, sensor, pose plan resolved against the workspace). Bad input
// must end in InputError or RunError; anything else escaping is a finding.
//
// Known finding, still open (README.md): a map key that is not a scalar
// ("{}:", "[a]: 1") makes YamlField::RequireMap's kv.first.as<std::string>()
// throw YAML::TypedBadConversion<std::string>, which escapes ParseSceneYaml.
// Reproducer: crashes/scene_yaml/nonscalar_map_key_bad_conversion.yaml. With
// SGCAL_FUZZ_SKIP_KNOWN=1 in the environment the target swallows
// YAML::BadConversion (every other as<> of the reader is inside a catch of
// YAML::Exception, so this hides only that finding) and a run can go on.
#include <cstddef>
#include <cstdint>
#include <string>

#include <yaml-cpp/yaml.h>

#include "scenes/errors.h"
#include "scenes/scene_yaml.h"
#include "tests/fuzz/fuzz_util.h"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const std::string text(reinterpret_cast<const char*>(data), size);
  try {
    const sgcal::Scene scene = sgcal::ParseSceneYaml(text, "fuzz.yaml");
    (void)scene;
  } catch (const sgcal::InputError&) {
  } catch (const sgcal::RunError&) {
  } catch (const YAML::BadConversion&) {
    if (!sgcal::fuzz::SkipKnownFindings()) throw;
  }
  return 0;
}
