// `sgcal detect`: observations of a dataset's legs.
#pragma once

#include <CLI/CLI.hpp>

namespace sgcal {

void AddDetectCommand(CLI::App& app);

}  // namespace sgcal
