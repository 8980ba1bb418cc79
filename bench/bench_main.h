// main() of the frame benchmarks (detect, render, dataset): the allocator set as bin/sgcal sets it
// (scenes/allocator.h), so that a benchmark times what the program does, then Google Benchmark's own main.
#pragma once

#include <benchmark/benchmark.h>

#include "scenes/allocator.h"

#define SGCAL_BENCHMARK_MAIN()                                         \
  int main(int argc, char** argv) {                                    \
    sgcal::KeepFrameBuffersOnHeap();                                   \
    benchmark::Initialize(&argc, argv);                                \
    if (benchmark::ReportUnrecognizedArguments(argc, argv)) return 1;  \
    benchmark::RunSpecifiedBenchmarks();                               \
    benchmark::Shutdown();                                             \
    return 0;                                                          \
  }
