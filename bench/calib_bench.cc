// Identification timings on the paper protocol (section 4.3.2, Table 1 in
// degrees), default scene:
//   build/bin/calib_bench --benchmark_repetitions=5 --benchmark_report_aggregates_only=true
// MlSolve / PaperSolve: one identification from one trial's injected
// observations (grouped, a priori 2 mm off); CramerRaoBound: the bound of that
// trial's design; Simulate100: `sgcal simulate --trials 100 --methods paper,ml
// --readings deg` without files (both methods, 2 threads, bounds included).
#include <benchmark/benchmark.h>

#include "calib/bundle_adjustment.h"
#include "calib/simulation.h"
#include "scenes/default_scene.h"

namespace sgcal {
namespace {

const Scene& Deltalab() {
  static const Scene s = DefaultScene();
  return s;
}

// One trial's grouped observations and a priori model, made once.
struct TrialInput {
  std::vector<PlacementMeasurements> grouped;
  Platform a_priori;
};

const TrialInput& Input() {
  static const TrialInput in = [] {
    SimulationOptions o;
    o.trials = 1;
    const TrialResult r = RunTrial(Deltalab(), 1, 0, o);
    return TrialInput{GroupByPose(r.observations, AxisPoint::kLs, "bench"), *r.a_priori};
  }();
  return in;
}

void BM_MlSolve(benchmark::State& state) {
  CalibrationOptions o;
  o.method = CalibrationMethod::kMaximumLikelihood;
  for (auto _ : state) benchmark::DoNotOptimize(Calibrate(Input().grouped, Input().a_priori, o));
}
BENCHMARK(BM_MlSolve)->Unit(benchmark::kMillisecond);

void BM_PaperSolve(benchmark::State& state) {
  CalibrationOptions o;
  for (auto _ : state) benchmark::DoNotOptimize(Calibrate(Input().grouped, Input().a_priori, o));
}
BENCHMARK(BM_PaperSolve)->Unit(benchmark::kMillisecond);

void BM_Simulate100(benchmark::State& state) {
  for (auto _ : state)
    for (CalibrationMethod m : {CalibrationMethod::kPaper, CalibrationMethod::kMaximumLikelihood}) {
      SimulationOptions o;
      o.trials = 100;
      o.threads = 2;
      o.cramer_rao = true;
      o.calibration.method = m;
      benchmark::DoNotOptimize(RunSimulation(Deltalab(), 1, o));
    }
}
BENCHMARK(BM_Simulate100)->Unit(benchmark::kSecond)->Iterations(1)->UseRealTime();

}  // namespace
}  // namespace sgcal

BENCHMARK_MAIN();
