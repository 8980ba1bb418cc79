// Fuzz target: scene files (scenes/scene_yaml.h). The input is the YAML text;
// ParseSceneYaml parses and fully validates it (platform, cameras, lights,
// materials, sensor, pose plan resolved against the workspace). Bad input
// must end in InputError or RunError; anything else escaping is a finding.
#include <cstddef>
#include <cstdint>
#include <string>

#include "scenes/errors.h"
#include "scenes/scene_yaml.h"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const std::string text(reinterpret_cast<const char*>(data), size);
  try {
    const sgcal::Scene scene = sgcal::ParseSceneYaml(text, "fuzz.yaml");
    (void)scene;
  } catch (const sgcal::InputError&) {
  } catch (const sgcal::RunError&) {
  }
  return 0;
}
