// detector_node's work on one frame without a master (FrameProcessor):
// rendered RGB-D views of a person at a known cell, sent as sensor_msgs in
// each encoding the node reads, come out as the action's Measurement with
// that cell and the image's header; malformed frames are named errors that
// leave the node's sequence alone; missing or corrupt model files stop it
// with a message naming the parameter, the file and how to get it.
#include <gtest/gtest.h>

#include <cstdio>
#include <fstream>
#include <limits>
#include <memory>

#include <opencv2/imgproc.hpp>

#include "test_support.hpp"
#include "unik_search/core/measurement.hpp"
#include "unik_search/perception/renderer.hpp"
#include "unik_search/perception/ros/detector_node.hpp"
#include "unik_search/ros/conversions.hpp"

namespace unik::node {
namespace {

using namespace unik::perception;

DetectorNodeParams nodeParams() {
  DetectorNodeParams p;
  p.robot_id = 1;
  p.boot_epoch = 42;
  p.pipeline.measurement.fov = p.sensor.fov;
  return p;  // 16x16 cells of 15 m, YOLOv3-tiny at 960x544
}

struct Messages {
  sensor_msgs::Image color;
  sensor_msgs::Image depth;
  sensor_msgs::CameraInfo info;
};

Messages toMessages(const RgbdFrame& frame) {
  Messages m;
  toColorMessage(frame.bgr, &m.color);
  toDepthMessage(frame.depth_m, &m.depth);
  toCameraInfo(frame.intrinsics, &m.info);
  std_msgs::Header header;
  header.stamp = ros::Time(123, 456);
  header.frame_id = "robot_1/camera_optical_frame";
  m.color.header = m.depth.header = m.info.header = header;
  return m;
}

class FrameProcessorTest : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    const std::string video = SpriteLibrary::findDefaultVideo();
    if (video.empty() || !test::pathExists(test::defaultDetectorParams().weights_path)) return;
    processor_ = std::make_unique<FrameProcessor>(nodeParams());
    YoloDetector detector(test::defaultDetectorParams());
    renderer_ = std::make_unique<CameraRenderer>(
        RendererParams{}, detectableSprites(SpriteLibrary::fromVideo(video), detector, RendererParams{}, 15.0, 0.5));
  }
  static void TearDownTestSuite() {
    processor_.reset();
    renderer_.reset();
  }
  static std::unique_ptr<FrameProcessor> processor_;
  static std::unique_ptr<CameraRenderer> renderer_;
  unik::GridGeometry grid;  // as nodeParams()
  const unik::SensingAction action{grid.index(8, 2), unik::Heading::kNorth};
  const int target = grid.index(8, 3);
};
std::unique_ptr<FrameProcessor> FrameProcessorTest::processor_;
std::unique_ptr<CameraRenderer> FrameProcessorTest::renderer_;

void expectOnlyTarget(const unik_search::Measurement& m, int target, double threshold) {
  bool seen = false;
  for (size_t q = 0; q < m.cells.size(); ++q) {
    if (m.cells[q] == target) {
      seen = true;
      EXPECT_GE(m.y[q], threshold) << "target cell " << target;
    } else {
      EXPECT_EQ(m.y[q], 0.0) << "cell " << m.cells[q] << " with the target in " << target;
    }
  }
  EXPECT_TRUE(seen) << "cell " << target << " is not a row of the measurement";
}

TEST_F(FrameProcessorTest, RenderedPersonAtAKnownCellIsMeasuredInThatCell) {
  UNIK_REQUIRE_VIDEO();
  UNIK_REQUIRE_MODEL();
  const CameraPose2D pose = cameraPoseForAction(grid, action);
  const Messages in = toMessages(renderer_->render(grid, {target}, pose));
  const uint64_t first = processor_->nextSequence();
  const FrameProcessor::Result r = processor_->process(in.color, in.depth, in.info, pose);
  ASSERT_EQ(r.error, FrameError::kNone) << r.detail;
  const unik_search::Measurement& m = r.measurement;
  EXPECT_EQ(m.header.stamp, in.color.header.stamp);
  EXPECT_EQ(m.header.frame_id, "robot_1/camera_optical_frame");
  EXPECT_EQ(m.robot_id, 1);
  EXPECT_EQ(m.boot_epoch, 42u);
  EXPECT_EQ(m.sequence, first);
  EXPECT_EQ(m.action.cell, action.cell);
  EXPECT_EQ(m.action.heading, unik_search::SensingAction::NORTH);
  unik::Measurement core;
  fromMessage(m, &core);
  EXPECT_TRUE(unik::validateMeasurement(core, grid, 2).ok());
  // The rows are the core's field of view of the action.
  const std::vector<unik::FovCell> fov = unik::fieldOfView(grid, action, unik::FovParams{});
  ASSERT_EQ(m.cells.size(), fov.size());
  for (size_t q = 0; q < fov.size(); ++q) {
    EXPECT_EQ(m.cells[q], fov[q].cell);
    EXPECT_DOUBLE_EQ(m.ranges[q], fov[q].range_cells);
  }
  expectOnlyTarget(m, target, 0.5);
  ASSERT_EQ(r.placed.size(), 1u);
  EXPECT_EQ(r.placed[0].placement, Placement::kInView);
  EXPECT_EQ(r.placed[0].cell, target);

  // The other encodings of the same frame: rgb8 colour, 16UC1 depth in mm.
  Messages other = in;
  cv::Mat bgr, depth_m, rgb, mm;
  std::string detail;
  ASSERT_EQ(colorFromMessage(in.color, &bgr, &detail), FrameError::kNone);
  ASSERT_EQ(depthFromMessage(in.depth, &depth_m, &detail), FrameError::kNone);
  cv::cvtColor(bgr, rgb, cv::COLOR_BGR2RGB);
  toColorMessage(rgb, &other.color);  // rgb pixels ...
  other.color.encoding = "rgb8";      // ... labelled as such
  cv::Mat finite = depth_m.clone();
  finite.setTo(0.0f, depth_m != depth_m);  // NaN: no return
  finite.setTo(0.0f, depth_m > 65.0f);     // sky (inf) and beyond 16-bit mm: no return
  finite.convertTo(mm, CV_16UC1, 1000.0);
  toDepthMessage(depth_m, &other.depth);
  other.depth.encoding = "16UC1";
  other.depth.step = static_cast<uint32_t>(mm.cols * 2);
  other.depth.data.assign(mm.datastart, mm.dataend);
  other.color.header = other.depth.header = in.color.header;
  const FrameProcessor::Result again = processor_->process(other.color, other.depth, other.info, pose);
  ASSERT_EQ(again.error, FrameError::kNone) << again.detail;
  EXPECT_EQ(again.measurement.sequence, first + 1);
  expectOnlyTarget(again.measurement, target, 0.5);
  ASSERT_EQ(again.measurement.y.size(), m.y.size());
  for (size_t q = 0; q < m.y.size(); ++q) EXPECT_NEAR(again.measurement.y[q], m.y[q], 1e-6);
}

TEST_F(FrameProcessorTest, MalformedFramesAreNamedErrorsNotCrashes) {
  UNIK_REQUIRE_VIDEO();
  UNIK_REQUIRE_MODEL();
  const CameraPose2D pose = cameraPoseForAction(grid, action);
  const RgbdFrame frame = renderer_->render(grid, {target}, pose);
  const Messages good = toMessages(frame);
  const uint64_t sequence = processor_->nextSequence();
  auto expectError = [&](const Messages& m, FrameError error, const std::string& words,
                         const CameraPose2D& camera) {
    const FrameProcessor::Result r = processor_->process(m.color, m.depth, m.info, camera);
    EXPECT_EQ(r.error, error) << toString(r.error) << ": " << r.detail;
    EXPECT_NE(r.detail.find(words), std::string::npos) << r.detail;
    EXPECT_EQ(processor_->nextSequence(), sequence) << "a dropped frame must not use a sequence number";
  };
  Messages small = good;
  cv::Mat small_depth;
  cv::resize(frame.depth_m, small_depth, cv::Size(640, 360), 0, 0, cv::INTER_NEAREST);
  toDepthMessage(small_depth, &small.depth);
  expectError(small, FrameError::kSizeMismatch, "depth image is 640x360", pose);
  Messages other_info = good;
  toCameraInfo(CameraIntrinsics::fromHorizontalFov(640, 480, 90.0), &other_info.info);
  expectError(other_info, FrameError::kSizeMismatch, "camera info is for 640x480", pose);
  Messages yuv = good;
  yuv.color.encoding = "yuv422";
  expectError(yuv, FrameError::kBadEncoding, "yuv422", pose);
  Messages mono_depth = good;
  mono_depth.depth.encoding = "mono8";
  expectError(mono_depth, FrameError::kBadEncoding, "mono8", pose);
  Messages empty = good;
  empty.color.data.clear();
  expectError(empty, FrameError::kEmptyImage, "bytes of data", pose);
  Messages truncated = good;
  truncated.depth.data.resize(truncated.depth.data.size() / 2);
  expectError(truncated, FrameError::kBadLayout, "needs", pose);
  Messages uncalibrated = good;
  uncalibrated.info.K = {};
  expectError(uncalibrated, FrameError::kBadCameraInfo, "focal", pose);
  CameraPose2D outside = pose;
  outside.position_m = Eigen::Vector2d(-40.0, 7.0);
  expectError(good, FrameError::kOffGrid, "is outside the 16x16 grid", outside);
  CameraPose2D facing_out;  // cell 0, looking south: no cell in view
  facing_out.position_m = grid.cellCenterMeters(0);
  facing_out.yaw_rad = -M_PI / 2;
  expectError(good, FrameError::kOffGrid, "sees no cell", facing_out);

  // NaN depth everywhere: the person is detected, cannot be placed, and the
  // measurement says so (0 in every cell) instead of failing.
  Messages nan = good;
  const cv::Mat nan_depth(frame.depth_m.size(), CV_32FC1, cv::Scalar(std::numeric_limits<float>::quiet_NaN()));
  toDepthMessage(nan_depth, &nan.depth);
  const FrameProcessor::Result r = processor_->process(nan.color, nan.depth, nan.info, pose);
  ASSERT_EQ(r.error, FrameError::kNone) << r.detail;
  ASSERT_EQ(r.placed.size(), 1u);
  EXPECT_EQ(r.placed[0].placement, Placement::kNoRange);
  for (double y : r.measurement.y) EXPECT_EQ(y, 0.0);
  EXPECT_EQ(processor_->nextSequence(), sequence + 1);
}

TEST(FrameProcessor, MissingModelFilesNameTheParameterTheFileAndTheFix) {
  DetectorNodeParams p = nodeParams();
  p.pipeline.detector.weights_path = "/nonexistent/models/yolov3-tiny.weights";
  try {
    FrameProcessor processor(p);
    FAIL() << "loaded without weights";
  } catch (const ParamError& e) {
    const std::string what = e.what();
    EXPECT_NE(what.find("detector/weights"), std::string::npos) << what;
    EXPECT_NE(what.find("'/nonexistent/models/yolov3-tiny.weights' is missing"), std::string::npos) << what;
    EXPECT_NE(what.find("scripts/setup"), std::string::npos) << what;
  }
  p = nodeParams();
  p.pipeline.detector.cfg_path = "/nonexistent/yolov3-tiny.cfg";
  try {
    FrameProcessor processor(p);
    FAIL() << "loaded without cfg";
  } catch (const ParamError& e) {
    EXPECT_NE(std::string(e.what()).find("detector/cfg"), std::string::npos) << e.what();
  }
}

TEST(FrameProcessor, TruncatedWeightsNameTheFile) {
  UNIK_REQUIRE_MODEL();
  const DetectorParams d = test::defaultDetectorParams();
  const std::string truncated = ::testing::TempDir() + "/truncated-yolov3-tiny.weights";
  {
    std::ifstream in(d.weights_path, std::ios::binary);
    std::vector<char> head(1 << 20);
    in.read(head.data(), static_cast<std::streamsize>(head.size()));
    std::ofstream(truncated, std::ios::binary).write(head.data(), in.gcount());
  }
  DetectorNodeParams p = nodeParams();
  p.pipeline.detector.weights_path = truncated;
  try {
    FrameProcessor processor(p);
    FAIL() << "loaded a truncated weights file";
  } catch (const ParamError& e) {
    const std::string what = e.what();
    EXPECT_NE(what.find("detector/weights"), std::string::npos) << what;
    EXPECT_NE(what.find(truncated), std::string::npos) << what;
    EXPECT_NE(what.find("truncated"), std::string::npos) << what;
  }
  std::remove(truncated.c_str());
}

}  // namespace
}  // namespace unik::node
