// `sgcal scene show [FILE] [--yaml]` and `sgcal scene validate FILE...`.
#pragma once

#include <CLI/CLI.hpp>

namespace sgcal {

// Adds the `scene` command and its sub-commands to `app`.
void AddSceneCommand(CLI::App& app);

}  // namespace sgcal
