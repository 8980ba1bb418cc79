// Scene files (YAML, written by people). docs/scene-format.md describes every
// field; examples/deltalab.yaml is the built-in default scene written out.
#pragma once

#include <string>

#include "scenes/scene.h"

namespace sgcal {

// Parses and fully validates a scene (platform, cameras, lights, materials,
// pose plan, and the plan's explicit poses against the workspace). Throws
// InputError naming `source_name`, the field and what was expected.
Scene ParseSceneYaml(const std::string& text, const std::string& source_name);

// Reads a file and parses it; a missing or unreadable file is an InputError.
Scene LoadSceneFile(const std::string& path);

// Writes a scene that ParseSceneYaml reads back to the same values (numbers in
// their shortest round-trip form).
std::string SceneToYaml(const Scene& scene);

}  // namespace sgcal
