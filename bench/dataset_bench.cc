// `sgcal dataset` throughput against the renderer's own frame time, on the
// default randomisation spec (photoreal 1024x768, 16 samples per pixel):
//  - BM_RenderOnly/T: T threads, each with its own renderer, draw and render
//    the same frames (DrawDatasetFrame + RenderCameraImage), nothing written;
//  - BM_Dataset/W: the whole dataset with W workers (sensor model, PNG, mask,
//    depth EXR, truth JSON with its RLE masks, checksums, manifest and COCO).
// The dataset's overhead is BM_Dataset/W over BM_RenderOnly/W (same frames).
//   build/bin/dataset_bench --benchmark_repetitions=3 --benchmark_report_aggregates_only=true
#include <atomic>
#include <filesystem>
#include <thread>
#include <vector>

#include <benchmark/benchmark.h>

#include "pipeline/training_dataset.h"
#include "render/frame_output.h"
#include "scenes/default_scene.h"

namespace sgcal {
namespace {

constexpr int kFrames = 8;

void BM_RenderOnly(benchmark::State& state) {
  const int threads = static_cast<int>(state.range(0));
  const Scene base = DefaultScene();
  const DatasetSpec spec;
  RenderOptions o;
  o.samples_per_pixel = spec.samples_per_pixel;
  o.depth = o.masks = true;
  for (auto _ : state) {
    std::atomic<int> next{0};
    auto work = [&] {
      Renderer r(o);
      for (int i = next++; i < kFrames; i = next++) {
        const DatasetFrame f = DrawDatasetFrame(spec, base, 1, i);
        const RenderedImage img =
            RenderCameraImage(r, f.scene, f.scene.cameras[static_cast<size_t>(f.camera_placement)], f.T_base_effector);
        benchmark::DoNotOptimize(img.value.data());
      }
    };
    std::vector<std::thread> pool;
    for (int t = 1; t < threads; ++t) pool.emplace_back(work);
    work();
    for (std::thread& t : pool) t.join();
  }
  state.counters["frames_per_s"] = benchmark::Counter(kFrames, benchmark::Counter::kIsIterationInvariantRate);
}
BENCHMARK(BM_RenderOnly)->Arg(1)->Arg(2)->Unit(benchmark::kMillisecond)->UseRealTime()->Iterations(1);

void BM_Dataset(benchmark::State& state) {
  const Scene base = DefaultScene();
  const DatasetSpec spec;
  TrainingDatasetOptions o;
  o.count = kFrames;
  o.workers = static_cast<int>(state.range(0));
  const std::filesystem::path dir = std::filesystem::temp_directory_path() / "sgcal_dataset_bench";
  for (auto _ : state) {
    state.PauseTiming();
    std::filesystem::remove_all(dir);
    state.ResumeTiming();
    const TrainingDatasetSummary s = GenerateTrainingDataset(base, spec, o, dir.string());
    benchmark::DoNotOptimize(s.frames);
  }
  std::filesystem::remove_all(dir);
  state.counters["frames_per_s"] = benchmark::Counter(kFrames, benchmark::Counter::kIsIterationInvariantRate);
}
BENCHMARK(BM_Dataset)->Arg(1)->Arg(2)->Unit(benchmark::kMillisecond)->UseRealTime()->Iterations(1);

}  // namespace
}  // namespace sgcal

BENCHMARK_MAIN();
