// detector_node's latency per frame (Google Benchmark), image -> Measurement:
// what the node does with one matched 1280x720 frame (sensor_msgs colour,
// 32FC1 depth and CameraInfo -> cv::Mat -> YOLOv3-tiny -> box depths ->
// cells -> unik_search/Measurement) at both calibrated input sizes, the
// message handling alone, ROS serialization of the frame (what TCPROS adds
// besides the socket copy), and world_node's camera frame (render + messages).
// Needs no master. The frame is a rendered view with three people.
//   scripts/run unik_detector_bench [--benchmark_filter=Frame]
#include <benchmark/benchmark.h>

#include <memory>

#include <opencv2/core/utility.hpp>
#include <ros/serialization.h>

#include "unik_search/perception/renderer.hpp"
#include "unik_search/perception/ros/detector_node.hpp"

namespace {

using namespace unik;
using namespace unik::perception;

const GridGeometry kGrid;  // 16x16 cells of 15 m
const SensingAction kAction{kGrid.index(8, 2), Heading::kNorth};

const CameraRenderer& renderer() {
  static const CameraRenderer r(RendererParams{}, SpriteLibrary::fromVideo(SpriteLibrary::findDefaultVideo()));
  return r;
}

struct Messages {
  sensor_msgs::Image color, depth;
  sensor_msgs::CameraInfo info;
};

Messages frameMessages(const RgbdFrame& frame) {
  Messages m;
  unik::node::toColorMessage(frame.bgr, &m.color);
  unik::node::toDepthMessage(frame.depth_m, &m.depth);
  unik::node::toCameraInfo(frame.intrinsics, &m.info);
  m.color.header.frame_id = "robot_0/camera_optical_frame";
  m.depth.header = m.info.header = m.color.header;
  return m;
}

const Messages& benchFrame() {
  static const Messages m = frameMessages(renderer().render(
      kGrid, {kGrid.index(8, 3), kGrid.index(7, 4), kGrid.index(9, 5)}, cameraPoseForAction(kGrid, kAction)));
  return m;
}

void BM_FrameToMeasurement(benchmark::State& state) {
  unik::node::DetectorNodeParams params;
  params.pipeline.detector.input_width = static_cast<int>(state.range(0));
  params.pipeline.detector.input_height = static_cast<int>(state.range(1));
  unik::node::FrameProcessor processor(params);
  const Messages& m = benchFrame();
  const CameraPose2D pose = cameraPoseForAction(kGrid, kAction);
  processor.process(m.color, m.depth, m.info, pose);  // the first run allocates
  double detected = 0;
  for (auto _ : state) {
    const unik::node::FrameProcessor::Result r = processor.process(m.color, m.depth, m.info, pose);
    detected = 0;
    for (double y : r.measurement.y) detected += y > 0.0;
    benchmark::DoNotOptimize(r.measurement.y.data());
  }
  state.counters["cells_detected"] = detected;
  state.counters["cv_threads"] = cv::getNumThreads();
}
BENCHMARK(BM_FrameToMeasurement)->Args({960, 544})->Args({1280, 736})->Unit(benchmark::kMillisecond)->UseRealTime();

void BM_FrameMessagesToMats(benchmark::State& state) {
  const Messages& m = benchFrame();
  for (auto _ : state) {
    cv::Mat bgr, depth;
    CameraIntrinsics k;
    std::string detail;
    unik::node::colorFromMessage(m.color, &bgr, &detail);
    unik::node::depthFromMessage(m.depth, &depth, &detail);
    unik::node::intrinsicsFromMessage(m.info, &k, &detail);
    benchmark::DoNotOptimize(bgr.data);
    benchmark::DoNotOptimize(depth.data);
  }
}
BENCHMARK(BM_FrameMessagesToMats)->Unit(benchmark::kMillisecond)->UseRealTime();

template <class M>
size_t roundTrip(const M& msg) {
  namespace ser = ros::serialization;
  const uint32_t size = ser::serializationLength(msg);
  std::vector<uint8_t> buffer(size);
  ser::OStream out(buffer.data(), size);
  ser::serialize(out, msg);
  M back;
  ser::IStream in(buffer.data(), size);
  ser::deserialize(in, back);
  return back.data.size() + size;
}

void BM_FrameSerialization(benchmark::State& state) {
  const Messages& m = benchFrame();
  size_t bytes = 0;
  for (auto _ : state) {
    bytes = roundTrip(m.color) + roundTrip(m.depth);
    benchmark::DoNotOptimize(bytes);
  }
  state.counters["frame_MB"] = static_cast<double>(m.color.data.size() + m.depth.data.size()) / 1e6;
}
BENCHMARK(BM_FrameSerialization)->Unit(benchmark::kMillisecond)->UseRealTime();

void BM_WorldCameraFrame(benchmark::State& state) {
  const CameraPose2D pose = cameraPoseForAction(kGrid, kAction);
  for (auto _ : state) {
    const Messages m =
        frameMessages(renderer().render(kGrid, {kGrid.index(8, 3), kGrid.index(7, 4), kGrid.index(9, 5)}, pose));
    benchmark::DoNotOptimize(m.color.data.data());
  }
}
BENCHMARK(BM_WorldCameraFrame)->Unit(benchmark::kMillisecond)->UseRealTime();

}  // namespace

BENCHMARK_MAIN();
