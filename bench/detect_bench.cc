// Detection time per 1024x768 photoreal image of the default scene, per
// detector, beside cv::Canny alone on the same image.
//   build/bin/detect_bench --benchmark_repetitions=5 --benchmark_report_aggregates_only=true
#include <benchmark/benchmark.h>
#include <opencv2/imgproc.hpp>

#include "bench/bench_main.h"
#include "render/ground_truth.h"
#include "render/renderer.h"
#include "render/sensor_model.h"
#include "scenes/default_scene.h"
#include "scenes/kinematics.h"
#include "vision/leg_detector.h"
#include "vision/prediction.h"
#include "vision/subpixel_edges.h"

namespace sgcal {
namespace {

struct Fixture {
  Scene scene = DefaultScene();
  cv::Mat grey;
  Prediction prediction;
  Fixture() {
    Renderer r(RenderOptions{});
    const Iso3& home = scene.platform.T_base_effector_home();
    const RenderedImage img = r.Render(scene, scene.cameras[0], scene.cameras[0].intrinsics, home);
    const SensorImage dn = ApplySensor(img.value, img.width, img.height, scene.sensor, 1, 1);
    grey.create(img.height, img.width, CV_32F);
    for (int i = 0; i < img.width * img.height; ++i) grey.at<float>(i / img.width, i % img.width) = dn.dn[static_cast<size_t>(i)];
    prediction = PredictLegs(scene.platform, scene.cameras[0], InverseKinematics(scene.platform, home).encoder_m);
  }
};

const Fixture& F() {
  static const Fixture f;
  return f;
}

void BM_CannyAlone(benchmark::State& state) {
  cv::Mat u8, edges;
  F().grey.convertTo(u8, CV_8U);
  for (auto _ : state) {
    cv::Canny(u8, edges, 15, 45);
    benchmark::DoNotOptimize(edges.data);
  }
}
BENCHMARK(BM_CannyAlone)->Unit(benchmark::kMillisecond);

// The detector's stages alone: the edge pass (smoothing, gradient, Canny, subpixel) with its noise
// statistics, and the image noise estimate.
void BM_DetectEdges(benchmark::State& state) {
  EdgeStats stats;
  for (auto _ : state) {
    auto edges = DetectEdges(F().grey, EdgeOptions{}, &stats);
    benchmark::DoNotOptimize(edges.data());
  }
}
BENCHMARK(BM_DetectEdges)->Unit(benchmark::kMillisecond);

// The edge pass in the model detector's search region around the predicted outlines (the default).
void BM_DetectEdgesInRegion(benchmark::State& state) {
  EdgeStats stats;
  const cv::Mat region = EdgeSearchRegion(F().grey.size(), F().scene.cameras[0].intrinsics, F().prediction.legs, DetectorOptions{});
  for (auto _ : state) {
    auto edges = DetectEdges(F().grey, EdgeOptions{}, &stats, region);
    benchmark::DoNotOptimize(edges.data());
  }
}
BENCHMARK(BM_DetectEdgesInRegion)->Unit(benchmark::kMillisecond);

void BM_ImageNoiseSigma(benchmark::State& state) {
  for (auto _ : state) benchmark::DoNotOptimize(ImageNoiseSigma(F().grey));
}
BENCHMARK(BM_ImageNoiseSigma)->Unit(benchmark::kMillisecond);

void BM_DetectLegs(benchmark::State& state, DetectorKind kind, bool full_frame_edges = false,
                   double reach_error_scale = DetectorOptions{}.reach_error_scale) {
  DetectorOptions o;
  o.kind = kind;
  o.full_frame_edges = full_frame_edges;
  o.reach_error_scale = reach_error_scale;
  for (auto _ : state) {
    auto legs = DetectLegs(F().grey, F().scene.cameras[0].intrinsics, F().prediction.legs, F().scene.platform.leg().radius_m, o);
    benchmark::DoNotOptimize(legs.data());
  }
}
void BM_DetectBaseline(benchmark::State& state) { BM_DetectLegs(state, DetectorKind::kPixelLeastSquares); }
void BM_DetectDevernay(benchmark::State& state) { BM_DetectLegs(state, DetectorKind::kDevernayTls); }
void BM_DetectModel(benchmark::State& state) { BM_DetectLegs(state, DetectorKind::kModelStep); }
// The model detector with the whole frame's edges (as before 2026-12-20).
void BM_DetectModelFullFrame(benchmark::State& state) { BM_DetectLegs(state, DetectorKind::kModelStep, true); }
// The model detector without the second step fit per outline that its reported sigma's reach error takes
// (as before 2026-12-25).
void BM_DetectModelNoReachError(benchmark::State& state) {
  BM_DetectLegs(state, DetectorKind::kModelStep, false, 0.0);
}
BENCHMARK(BM_DetectBaseline)->Unit(benchmark::kMillisecond);
BENCHMARK(BM_DetectDevernay)->Unit(benchmark::kMillisecond);
BENCHMARK(BM_DetectModel)->Unit(benchmark::kMillisecond);
BENCHMARK(BM_DetectModelFullFrame)->Unit(benchmark::kMillisecond);
BENCHMARK(BM_DetectModelNoReachError)->Unit(benchmark::kMillisecond);

}  // namespace
}  // namespace sgcal

SGCAL_BENCHMARK_MAIN()
