// Time per 1024x768 frame of the default scene: flat and photoreal at the
// default (one pass, exact coverage) and at 16 supersampling passes, the
// sensor model alone (1 and 2 threads), the PNG alone, and a whole frame with its PNG
// (render + sensor + encode + write). The ...WithoutShortcuts variants render
// without RenderOptions::exact_shortcuts (the same image, as before them):
// the before and after of that work in one run.
//   build/bin/render_bench --benchmark_repetitions=5 --benchmark_report_aggregates_only=true
#include <filesystem>

#include <benchmark/benchmark.h>

#include "bench/bench_main.h"
#include "io/image_io.h"
#include "render/renderer.h"
#include "render/sensor_model.h"
#include "scenes/default_scene.h"

namespace sgcal {
namespace {

const Scene& TheScene() {
  static const Scene s = DefaultScene();
  return s;
}

void RenderFrame(benchmark::State& state, Shading shading, int samples, int msaa = 1, bool shortcuts = true,
                 int edge_samples = 0) {
  RenderOptions o;
  o.edge_samples = edge_samples;
  o.exact_shortcuts = shortcuts;
  o.shading = shading;
  o.samples_per_pixel = samples;
  o.msaa_samples = msaa;
  Renderer r(o);
  const Scene& s = TheScene();
  for (auto _ : state) {
    RenderedImage img = r.Render(s, s.cameras[0], s.cameras[0].intrinsics, s.platform.T_base_effector_home());
    benchmark::DoNotOptimize(img.value.data());
  }
}
// The default: one pass, exact coverage of the legs' silhouettes.
void BM_RenderFlat(benchmark::State& state) { RenderFrame(state, Shading::kFlat, 1); }
void BM_RenderPhotoreal(benchmark::State& state) { RenderFrame(state, Shading::kPhotoreal, 1); }
void BM_RenderFlatWithoutShortcuts(benchmark::State& state) { RenderFrame(state, Shading::kFlat, 1, 1, false); }
void BM_RenderPhotorealWithoutShortcuts(benchmark::State& state) { RenderFrame(state, Shading::kPhotoreal, 1, 1, false); }
// Supersampling: 16 point-sampled passes (the former default), and 4 passes of 4-sample MSAA.
void BM_RenderFlat16(benchmark::State& state) { RenderFrame(state, Shading::kFlat, 16); }
void BM_RenderPhotoreal16(benchmark::State& state) { RenderFrame(state, Shading::kPhotoreal, 16); }
void BM_RenderPhotoreal16Msaa4(benchmark::State& state) { RenderFrame(state, Shading::kPhotoreal, 16, 4); }
void BM_RenderPhotoreal16WithoutShortcuts(benchmark::State& state) {
  RenderFrame(state, Shading::kPhotoreal, 16, 1, false);
}
// sgcal run's renderer: the one pass, then 12 point-sampled passes shaded within 6 px of the outlines only,
// against 12 passes everywhere (the former default) in the same run.
void BM_RenderPhotorealEdge12(benchmark::State& state) { RenderFrame(state, Shading::kPhotoreal, 1, 1, true, 12); }
void BM_RenderPhotoreal12(benchmark::State& state) { RenderFrame(state, Shading::kPhotoreal, 12); }
BENCHMARK(BM_RenderPhotorealEdge12)->Unit(benchmark::kMillisecond);
BENCHMARK(BM_RenderPhotoreal12)->Unit(benchmark::kMillisecond);
BENCHMARK(BM_RenderFlat)->Unit(benchmark::kMillisecond);
BENCHMARK(BM_RenderPhotoreal)->Unit(benchmark::kMillisecond);
BENCHMARK(BM_RenderFlatWithoutShortcuts)->Unit(benchmark::kMillisecond);
BENCHMARK(BM_RenderPhotorealWithoutShortcuts)->Unit(benchmark::kMillisecond);
BENCHMARK(BM_RenderFlat16)->Unit(benchmark::kMillisecond);
BENCHMARK(BM_RenderPhotoreal16)->Unit(benchmark::kMillisecond);
BENCHMARK(BM_RenderPhotoreal16Msaa4)->Unit(benchmark::kMillisecond);
BENCHMARK(BM_RenderPhotoreal16WithoutShortcuts)->Unit(benchmark::kMillisecond);

void BM_SensorModel(benchmark::State& state) {
  std::vector<float> Y(1024 * 768);
  for (size_t i = 0; i < Y.size(); ++i) Y[i] = 0.3f + 0.4f * static_cast<float>(i % 1024) / 1024.0f;
  std::uint64_t key = 0;
  for (auto _ : state) {
    SensorImage img = ApplySensor(Y, 1024, 768, TheScene().sensor, 1, key++, static_cast<int>(state.range(0)));
    benchmark::DoNotOptimize(img.dn.data());
  }
}
BENCHMARK(BM_SensorModel)->Arg(1)->Arg(2)->Unit(benchmark::kMillisecond)->UseRealTime();

// The PNG alone (encode + write) of a photoreal frame after the sensor model, as `sgcal render` writes it.
void BM_WriteFramePng(benchmark::State& state) {
  Renderer r(RenderOptions{});
  const Scene& s = TheScene();
  const RenderedImage img = r.Render(s, s.cameras[0], s.cameras[0].intrinsics, s.platform.T_base_effector_home());
  const SensorImage dn = ApplySensor(img.value, img.width, img.height, s.sensor, 1, 0, 2);
  const std::string path = (std::filesystem::temp_directory_path() / "sgcal_render_bench_png.png").string();
  for (auto _ : state) WriteGrayImage(path, dn.width, dn.height, dn.dn, dn.bits, ImageMetadata{});
  state.counters["kB"] = static_cast<double>(std::filesystem::file_size(path)) / 1e3;
  std::filesystem::remove(path);
}
BENCHMARK(BM_WriteFramePng)->Unit(benchmark::kMillisecond)->UseRealTime();

void PhotorealFrameWithPng(benchmark::State& state, bool shortcuts) {
  RenderOptions o;
  o.exact_shortcuts = shortcuts;
  Renderer r(o);
  const Scene& s = TheScene();
  const std::string path = (std::filesystem::temp_directory_path() / "sgcal_render_bench.png").string();
  std::uint64_t key = 0;
  for (auto _ : state) {
    RenderedImage img = r.Render(s, s.cameras[0], s.cameras[0].intrinsics, s.platform.T_base_effector_home());
    SensorImage dn = ApplySensor(img.value, img.width, img.height, s.sensor, 1, key++, 2);
    WriteGrayImage(path, dn.width, dn.height, dn.dn, dn.bits, ImageMetadata{});
  }
  std::filesystem::remove(path);
}
void BM_PhotorealFrameWithPng(benchmark::State& state) { PhotorealFrameWithPng(state, true); }
void BM_PhotorealFrameWithPngWithoutShortcuts(benchmark::State& state) { PhotorealFrameWithPng(state, false); }
BENCHMARK(BM_PhotorealFrameWithPng)->Unit(benchmark::kMillisecond)->UseRealTime();
BENCHMARK(BM_PhotorealFrameWithPngWithoutShortcuts)->Unit(benchmark::kMillisecond)->UseRealTime();

}  // namespace
}  // namespace sgcal

SGCAL_BENCHMARK_MAIN()
