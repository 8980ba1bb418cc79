// `sgcal import`: a dataset from a real camera's images (pipeline/import_dataset.h).
#pragma once

#include <CLI/CLI.hpp>

namespace sgcal {

void AddImportCommand(CLI::App& app);

}  // namespace sgcal
