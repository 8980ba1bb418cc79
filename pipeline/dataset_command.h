// `sgcal dataset`: randomised, exactly annotated training datasets
// (pipeline/training_dataset.h), with `merge` of shards and `verify`.
#pragma once

#include <CLI/CLI.hpp>

namespace sgcal {

void AddDatasetCommand(CLI::App& app);

}  // namespace sgcal
