// Perception latency benchmarks (Google Benchmark): YOLOv3-tiny detection on
// one 1280x720 frame at several network input sizes, the whole image ->
// Measurement pipeline, and the camera renderer. Uses a real UE4/AirSim frame
// when ../shared/data/ue4_airsim is there, else a rendered view.
//   scripts/run unik_perception_bench [--benchmark_filter=Detect]
#include <benchmark/benchmark.h>

#include <iostream>
#include <memory>

#include <opencv2/core/utility.hpp>
#include <opencv2/imgcodecs.hpp>

#include "unik_search/perception/pfm.hpp"
#include "unik_search/perception/pipeline.hpp"
#include "unik_search/perception/renderer.hpp"
#include "unik_search/perception/tiling.hpp"

#ifndef UNIK_SOURCE_DIR
#define UNIK_SOURCE_DIR "."
#endif

namespace {

using namespace unik;
using namespace unik::perception;

struct Frame {
  cv::Mat bgr, depth;
  std::string what;
};

const Frame& benchFrame() {
  static const Frame frame = [] {
    Frame f;
    const std::string dir = std::string(UNIK_SOURCE_DIR) + "/../shared/data/ue4_airsim";
    f.bgr = cv::imread(dir + "/1_2.png", cv::IMREAD_COLOR);
    if (!f.bgr.empty()) {
      f.depth = readPfm(dir + "/1_2.pfm", PfmRowOrder::kTopToBottom);
      f.what = "UE4 1_2.png (4 people)";
      return f;
    }
    const CameraRenderer renderer(RendererParams{}, SpriteLibrary::fromVideo(SpriteLibrary::findDefaultVideo()));
    const GridGeometry grid;
    const SensingAction action{grid.index(8, 2), Heading::kNorth};
    const RgbdFrame r = renderer.render(grid, {grid.index(8, 3), grid.index(7, 4)}, cameraPoseForAction(grid, action));
    f.bgr = r.bgr;
    f.depth = r.depth_m;
    f.what = "rendered view (2 people)";
    return f;
  }();
  return frame;
}

void BM_Detect(benchmark::State& state) {
  DetectorParams params = DetectorParams::yoloV3Tiny(defaultModelDir());
  params.input_width = static_cast<int>(state.range(0));
  params.input_height = static_cast<int>(state.range(1));
  YoloDetector detector(params);
  const Frame& frame = benchFrame();
  detector.detect(frame.bgr);  // first run allocates
  size_t found = 0;
  for (auto _ : state) {
    const std::vector<Detection> d = detector.detect(frame.bgr);
    found = d.size();
    benchmark::DoNotOptimize(found);
  }
  state.counters["detections"] = static_cast<double>(found);
  state.counters["cv_threads"] = cv::getNumThreads();
  state.SetLabel(frame.what);
}
BENCHMARK(BM_Detect)->Args({416, 416})->Args({960, 544})->Args({1280, 736})->Unit(benchmark::kMillisecond)->UseRealTime();

// Far sight: the full frame at the given input plus the horizon band's
// tiles (default TilingParams: 320 px tiles, 48 px overlap, x3) of a level
// camera 1.8 m up with 15 m cells: 5 tiles of 320x68 px run at 960x224.
void BM_DetectTiled(benchmark::State& state) {
  DetectorParams params = DetectorParams::yoloV3Tiny(defaultModelDir());
  params.input_width = static_cast<int>(state.range(0));
  params.input_height = static_cast<int>(state.range(1));
  YoloDetector detector(params);
  const Frame& frame = benchFrame();
  const CameraIntrinsics k = CameraIntrinsics::fromHorizontalFov(frame.bgr.cols, frame.bgr.rows, 90.0);
  TilingParams tiling;
  tiling.enabled = true;
  TiledRun run = detectTiled(detector, frame.bgr, k, CameraMount{}, 15.0, tiling);  // first run allocates
  for (auto _ : state) {
    run = detectTiled(detector, frame.bgr, k, CameraMount{}, 15.0, tiling);
    benchmark::DoNotOptimize(run.detections.data());
  }
  state.counters["detections"] = static_cast<double>(run.detections.size());
  state.counters["tiles"] = static_cast<double>(run.tiles.size());
  state.counters["cv_threads"] = cv::getNumThreads();
  state.SetLabel(frame.what);
}
BENCHMARK(BM_DetectTiled)->Args({960, 544})->Args({1280, 736})->Unit(benchmark::kMillisecond)->UseRealTime();

void BM_ImageToMeasurement(benchmark::State& state) {
  DetectionPipeline pipeline(PipelineParams{});
  const Frame& frame = benchFrame();
  const GridGeometry grid;
  const SensingAction action{grid.index(8, 2), Heading::kNorth};
  const CameraPose2D pose = cameraPoseForAction(grid, action);
  const CameraIntrinsics k = CameraIntrinsics::fromHorizontalFov(frame.bgr.cols, frame.bgr.rows, 90.0);
  for (auto _ : state) {
    const PipelineOutput out = pipeline.process(frame.bgr, frame.depth, k, grid, action, pose, 0, 0, nullptr);
    benchmark::DoNotOptimize(out.result.measurement.y.data());
  }
  state.SetLabel(frame.what + ", 960x544 input");
}
BENCHMARK(BM_ImageToMeasurement)->Unit(benchmark::kMillisecond)->UseRealTime();

void BM_LocateAndBuild(benchmark::State& state) {
  // Everything after the network: box depths, bearings, cells, Measurement.
  DetectionPipeline pipeline(PipelineParams{});
  const Frame& frame = benchFrame();
  const std::vector<Detection> detections = pipeline.detector().detect(frame.bgr);
  const GridGeometry grid;
  const SensingAction action{grid.index(8, 2), Heading::kNorth};
  const CameraPose2D pose = cameraPoseForAction(grid, action);
  const CameraIntrinsics k = CameraIntrinsics::fromHorizontalFov(frame.bgr.cols, frame.bgr.rows, 90.0);
  for (auto _ : state) {
    const auto located = locateDetections(detections, frame.depth, k, DepthKind::kPlanar, BoxDepthParams{});
    const MeasurementResult r = buildMeasurement(grid, action, pose, located, MeasurementBuilderParams{}, 0, 0, nullptr);
    benchmark::DoNotOptimize(r.measurement.y.data());
  }
  state.counters["detections"] = static_cast<double>(detections.size());
}
BENCHMARK(BM_LocateAndBuild)->Unit(benchmark::kMicrosecond);

// Argument: terrain amplitude [cm] (0: the flat lawn).
void BM_RenderView(benchmark::State& state) {
  static const SpriteLibrary people = SpriteLibrary::fromVideo(SpriteLibrary::findDefaultVideo());
  RendererParams params;
  params.terrain_amplitude_m = 0.01 * static_cast<double>(state.range(0));
  const CameraRenderer renderer(params, people);
  const GridGeometry grid;
  const SensingAction action{grid.index(8, 2), Heading::kNorth};
  const CameraPose2D pose = cameraPoseForAction(grid, action);
  for (auto _ : state) {
    const RgbdFrame f = renderer.render(grid, {grid.index(8, 3), grid.index(7, 4), grid.index(9, 5)}, pose);
    benchmark::DoNotOptimize(f.bgr.data);
  }
}
BENCHMARK(BM_RenderView)->Arg(0)->Arg(50)->Unit(benchmark::kMillisecond)->UseRealTime();

}  // namespace

BENCHMARK_MAIN();
