// `sgcal render`: renders a scene's pose plan for each camera placement into a dataset.
#pragma once

#include <CLI/CLI.hpp>

namespace sgcal {

void AddRenderCommand(CLI::App& app);

}  // namespace sgcal
