// `sgcal evaluate-detector`: parses its options and runs EvaluateDetectors
// (pipeline/detector_evaluation.h).
#pragma once

#include <CLI/CLI.hpp>

namespace sgcal {

void AddEvaluateDetectorCommand(CLI::App& app);

}  // namespace sgcal
