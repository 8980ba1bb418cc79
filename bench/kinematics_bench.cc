// Forward and inverse kinematics timings on the default platform.
//   build/bin/kinematics_bench --benchmark_repetitions=5 --benchmark_report_aggregates_only=true
// "Warm": the start is the previous pose of a trajectory whose poses are 1 mm
// and 1 mrad apart (what a controller or a calibration loop does);
// "FromHome": every solve starts at the home pose.
#include <vector>

#include <benchmark/benchmark.h>

#include "scenes/default_scene.h"
#include "scenes/kinematics.h"
#include "scenes/pose_plan.h"
#include "scenes/random.h"

namespace sgcal {
namespace {

const Platform& Deltalab() {
  static const Platform p = Platform::Create(DeltalabPlatformSpec());
  return p;
}

std::vector<Iso3> WorkspacePoses(int n) {
  PosePlan plan;
  plan.kind = PosePlan::Kind::kRandomWorkspace;
  plan.count = n;
  plan.translation_half_range_m = Vec3(0.08, 0.08, 0.05);
  plan.rotation_half_range_rad = Vec3(0.45, 0.45, 0.6);
  return ResolvePosePlan(Deltalab(), plan, 123);
}

void BM_InverseKinematics(benchmark::State& state) {
  const auto poses = WorkspacePoses(256);
  size_t i = 0;
  for (auto _ : state) {
    benchmark::DoNotOptimize(InverseKinematics(Deltalab(), poses[i++ & 255]));
  }
}
BENCHMARK(BM_InverseKinematics);

void BM_ForwardKinematicsFromHome(benchmark::State& state) {
  const auto poses = WorkspacePoses(256);
  std::vector<PerLeg<double>> q;
  for (const Iso3& T : poses) q.push_back(InverseKinematics(Deltalab(), T).encoder_m);
  const ForwardKinematicsOptions options;
  size_t i = 0;
  int iterations = 0;
  for (auto _ : state) {
    Iso3 T;
    const auto s = ForwardKinematics(Deltalab(), q[i++ & 255], Deltalab().T_base_effector_home(), options, &T);
    iterations += s.iterations;
    benchmark::DoNotOptimize(T);
  }
  state.counters["newton_iterations"] = benchmark::Counter(iterations, benchmark::Counter::kAvgIterations);
}
BENCHMARK(BM_ForwardKinematicsFromHome);

void BM_ForwardKinematicsWarm(benchmark::State& state) {
  // A trajectory: 1 mm and 1 mrad between consecutive poses.
  const Platform& p = Deltalab();
  std::vector<Iso3> trajectory;
  Iso3 T = p.T_base_effector_home();
  Rng rng(7, 0);
  while (trajectory.size() < 1024) {
    Vec3 dp(rng.Uniform(-1, 1), rng.Uniform(-1, 1), rng.Uniform(-1, 1));
    Vec3 dw(rng.Uniform(-1, 1), rng.Uniform(-1, 1), rng.Uniform(-1, 1));
    const Iso3 next = MakeIso3(ExpSO3(dw.normalized() * 1e-3) * T.linear(), T.translation() + dp.normalized() * 1e-3);
    if (!WorkspaceViolation(p, next, {}).empty()) continue;
    T = next;
    trajectory.push_back(T);
  }
  std::vector<PerLeg<double>> q;
  for (const Iso3& X : trajectory) q.push_back(InverseKinematics(p, X).encoder_m);
  const ForwardKinematicsOptions options;
  size_t i = 1;
  int iterations = 0;
  for (auto _ : state) {
    Iso3 X;
    const size_t k = i++ & 1023;
    const auto s = ForwardKinematics(p, q[k], trajectory[(k + 1023) & 1023], options, &X);
    iterations += s.iterations;
    benchmark::DoNotOptimize(X);
  }
  state.counters["newton_iterations"] = benchmark::Counter(iterations, benchmark::Counter::kAvgIterations);
}
BENCHMARK(BM_ForwardKinematicsWarm);

void BM_ExtremeLegLengthPlan(benchmark::State& state) {
  const Scene scene = DefaultScene();
  for (auto _ : state) benchmark::DoNotOptimize(ResolvePosePlan(scene.platform, scene.pose_plan, scene.seed));
}
BENCHMARK(BM_ExtremeLegLengthPlan)->Unit(benchmark::kMillisecond);

}  // namespace
}  // namespace sgcal

BENCHMARK_MAIN();
