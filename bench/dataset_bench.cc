// `sgcal dataset` throughput against the renderer's own frame time, on the
// default randomisation spec (photoreal 1024x768, 16 samples per pixel):
//  - BM_RendererFrame/T: the renderer's own frame, what `sgcal render` makes of
//    it: T threads, each with its own renderer, draw and render the same
//    frames (DrawDatasetFrame + RenderCameraImage), apply the sensor model
//    and write the PNG;
//  - BM_Dataset/W: the whole dataset with W workers (sensor model, PNG, mask,
//    depth EXR, truth JSON with its RLE masks, checksums, manifest and COCO).
// The dataset's overhead (mask, depth, truth and annotations, checksums, the
// index files) is BM_Dataset/W over BM_RendererFrame/W (same frames).
//   build/bin/dataset_bench --benchmark_repetitions=3 --benchmark_report_aggregates_only=true
#include <atomic>
#include <filesystem>
#include <string>
#include <thread>
#include <vector>

#include <benchmark/benchmark.h>

#include "bench/bench_main.h"
#include "io/image_io.h"
#include "pipeline/training_dataset.h"
#include "render/frame_output.h"
#include "scenes/default_scene.h"

namespace sgcal {
namespace {

constexpr int kFrames = 8;

void BM_RendererFrame(benchmark::State& state) {
  const int threads = static_cast<int>(state.range(0));
  const std::filesystem::path dir = std::filesystem::temp_directory_path() / "sgcal_renderer_frame_bench";
  std::filesystem::create_directories(dir);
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
        const StoredValues v = ToStoredValues(img, f.scene, f.scene.sensor.enabled, static_cast<std::uint64_t>(i),
                                              threads == 1 ? 2 : 1);
        WriteGrayImage((dir / (std::to_string(i) + ".png")).string(), img.width, img.height, v.values, v.bits,
                       ImageMetadata{});
      }
    };
    std::vector<std::thread> pool;
    for (int t = 1; t < threads; ++t) pool.emplace_back(work);
    work();
    for (std::thread& t : pool) t.join();
  }
  std::filesystem::remove_all(dir);
  state.counters["frames_per_s"] = benchmark::Counter(kFrames, benchmark::Counter::kIsIterationInvariantRate);
}
BENCHMARK(BM_RendererFrame)->Arg(1)->Arg(2)->Unit(benchmark::kMillisecond)->UseRealTime()->Iterations(1);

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

SGCAL_BENCHMARK_MAIN()
