// Scene files (YAML, written by people). docs/scene-format.md describes every
// field; examples/deltalab.yaml is the built-in default scene written out.
#pragma once

#include <cstdint>
#include <string>

#include "scenes/scene.h"

namespace sgcal {

// Parses and fully validates a scene (platform, cameras, lights, materials,
// pose plan, and the plan's explicit poses against the workspace). Throws
// InputError naming `source_name`, the field and what was expected.
Scene ParseSceneYaml(const std::string& text, const std::string& source_name);

// Limits on scene files (docs/limits.md): size, and nesting (flow brackets
// and block indentation), checked before yaml-cpp, whose recursive parser
// would overflow the stack on deep nesting.
inline constexpr std::uintmax_t kMaxSceneBytes = 16u << 20;  // 16 MiB
inline constexpr int kMaxSceneNesting = 64;
inline constexpr int kMaxSceneIndent = 256;

// Reads a file and parses it; a missing or unreadable file is an InputError.
Scene LoadSceneFile(const std::string& path);

// Writes a scene that ParseSceneYaml reads back to the same values (numbers in
// their shortest round-trip form).
std::string SceneToYaml(const Scene& scene);

}  // namespace sgcal
