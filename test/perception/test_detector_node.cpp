// detector_node with a master (rostest detector_node.test): this node plays
// the camera and tf. Rendered views of a person at a known cell, sent as
// colour + depth + CameraInfo with the camera's pose on tf at the image's
// stamp, come back as the action's Measurement with that cell, the image's
// stamp and frame; the pose is the one at the stamp; a frame sent again gets
// the same measurement; bad encodings, sizes, NaN depth and stale frames are
// counted under their names (diagnostics) and the node keeps measuring.
#include <map>
#include <memory>
#include <string>

#include <diagnostic_msgs/DiagnosticArray.h>
#include <gtest/gtest.h>
#include <opencv2/imgproc.hpp>
#include <ros/ros.h>
#include <tf2_msgs/TFMessage.h>
#include <unik_search/MeasureReply.h>
#include <unik_search/MeasureRequest.h>
#include <unik_search/Measurement.h>

#include "../ros/ros_test_helpers.hpp"
#include "test_support.hpp"
#include "unik_search/perception/renderer.hpp"
#include "unik_search/perception/ros/image_conversions.hpp"
#include "unik_search/ros/topics.hpp"

namespace {

using namespace unik::perception;
using unik::GridGeometry;
using unik::Heading;
using unik::SensingAction;
using unik_test::waitFor;
using unik_test::waitForSubscribers;

const char* const kOpticalFrame = "robot_0/camera_optical_frame";

class DetectorNodeTest : public ::testing::Test {
 protected:
  void SetUp() override {
    UNIK_REQUIRE_VIDEO();
    UNIK_REQUIRE_MODEL();
    YoloDetector detector(test::defaultDetectorParams());
    renderer_ = std::make_unique<CameraRenderer>(
        RendererParams{}, detectableSprites(SpriteLibrary::fromVideo(SpriteLibrary::findDefaultVideo()), detector,
                                            RendererParams{}, 15.0, 0.5));
    const std::string ns = std::string("/") + robotNamespace() + "/";
    image_pub_ = nh_.advertise<sensor_msgs::Image>(ns + unik::node::topics::kCameraImage, 1);
    depth_pub_ = nh_.advertise<sensor_msgs::Image>(ns + unik::node::topics::kCameraDepth, 1);
    info_pub_ = nh_.advertise<sensor_msgs::CameraInfo>(ns + unik::node::topics::kCameraInfo, 1);
    tf_pub_ = nh_.advertise<tf2_msgs::TFMessage>("/tf", 10);
    measurement_sub_ = nh_.subscribe<unik_search::Measurement>(
        ns + "measurements", 10, [this](const unik_search::Measurement::ConstPtr& m) { received_.push_back(*m); });
    diagnostics_sub_ = nh_.subscribe<diagnostic_msgs::DiagnosticArray>(
        "/diagnostics", 10, [this](const diagnostic_msgs::DiagnosticArray::ConstPtr& a) {
          for (const auto& status : a->status) {
            if (status.name.find("detector") == std::string::npos) continue;
            for (const auto& kv : status.values) counters_[kv.key] = kv.value;
          }
        });
    ASSERT_TRUE(waitForSubscribers(image_pub_, 1, 60.0)) << "detector_node did not subscribe (did it start?)";
    ASSERT_TRUE(waitForSubscribers(depth_pub_, 1, 10.0));
    ASSERT_TRUE(waitForSubscribers(info_pub_, 1, 10.0));
    ASSERT_TRUE(waitForSubscribers(tf_pub_, 1, 10.0)) << "detector_node's tf listener did not connect";
    ASSERT_TRUE(waitFor([&] { return measurement_sub_.getNumPublishers() > 0; }, 10.0));
  }

  // robot_0: continuous mode; robot_1: triggered (detector_node.test).
  virtual const char* robotNamespace() const { return "robot_0"; }

  struct Sent {
    sensor_msgs::ImagePtr color, depth;
    sensor_msgs::CameraInfoPtr info;
  };

  // The view of `action` with people in `targets`, stamped `stamp`, with
  // the camera's pose on tf at that stamp.
  Sent send(const SensingAction& action, const std::vector<int>& targets, const ros::Time& stamp) {
    const CameraPose2D pose = cameraPoseForAction(grid_, action);
    const RgbdFrame frame = renderer_->render(grid_, targets, pose);
    Sent s{boost::make_shared<sensor_msgs::Image>(), boost::make_shared<sensor_msgs::Image>(),
           boost::make_shared<sensor_msgs::CameraInfo>()};
    unik::node::toColorMessage(frame.bgr, s.color.get());
    unik::node::toDepthMessage(frame.depth_m, s.depth.get());
    unik::node::toCameraInfo(frame.intrinsics, s.info.get());
    s.color->header.stamp = stamp;
    s.color->header.frame_id = kOpticalFrame;
    s.depth->header = s.info->header = s.color->header;
    sendTf(pose, stamp);
    return s;
  }
  void sendTf(const CameraPose2D& pose, const ros::Time& stamp) {
    tf2_msgs::TFMessage tf;
    geometry_msgs::TransformStamped t;
    t.header.stamp = stamp;
    t.header.frame_id = "map";
    t.child_frame_id = kOpticalFrame;
    t.transform = unik::node::opticalTransform(pose, renderer_->params().camera_height_m);
    tf.transforms.push_back(t);
    tf_pub_.publish(tf);
  }
  void publish(const Sent& s) {
    info_pub_.publish(s.info);
    depth_pub_.publish(s.depth);
    image_pub_.publish(s.color);
  }
  // The next measurement the detector publishes, or fails.
  unik_search::Measurement next(double timeout_s = 30.0) {
    const size_t before = received_.size();
    EXPECT_TRUE(waitFor([&] { return received_.size() > before; }, timeout_s)) << "no measurement";
    return received_.size() > before ? received_[before] : unik_search::Measurement();
  }
  double yOf(const unik_search::Measurement& m, int cell) {
    for (size_t q = 0; q < m.cells.size(); ++q) {
      if (m.cells[q] == cell) return m.y[q];
    }
    ADD_FAILURE() << "cell " << cell << " is not in the measurement";
    return -1.0;
  }
  // Waits for the detector's diagnostics to show `key` = `value`.
  void expectCounter(const std::string& key, const std::string& value) {
    waitFor([&] { return counters_.count(key) && counters_[key] == value; }, 10.0);
    EXPECT_EQ(counters_[key], value) << key;
  }
  void expectOnly(const unik_search::Measurement& m, int target) {
    EXPECT_GE(yOf(m, target), 0.5) << "target cell " << target;
    for (size_t q = 0; q < m.cells.size(); ++q) {
      if (m.cells[q] != target) {
        EXPECT_EQ(m.y[q], 0.0) << "cell " << m.cells[q];
      }
    }
  }

  ros::NodeHandle nh_;
  GridGeometry grid_;  // 16x16 cells of 15 m, as detector_node.test
  std::unique_ptr<CameraRenderer> renderer_;
  ros::Publisher image_pub_, depth_pub_, info_pub_, tf_pub_;
  ros::Subscriber measurement_sub_, diagnostics_sub_;
  std::vector<unik_search::Measurement> received_;
  std::map<std::string, std::string> counters_;
};

TEST_F(DetectorNodeTest, MeasuresRenderedPeopleAtTheirCellsAndSurvivesBadFrames) {
  const SensingAction north{grid_.index(8, 2), Heading::kNorth};
  const int north_target = grid_.index(8, 3);
  const SensingAction east{grid_.index(3, 5), Heading::kEast};
  const int east_target = grid_.index(4, 5);

  const ros::Time t1 = ros::Time::now();
  const Sent a = send(north, {north_target, east_target}, t1);
  publish(a);
  const unik_search::Measurement m1 = next();
  EXPECT_EQ(m1.header.stamp, t1);
  EXPECT_EQ(m1.header.frame_id, kOpticalFrame);
  EXPECT_EQ(m1.robot_id, 0);
  EXPECT_EQ(m1.action.cell, north.cell);
  EXPECT_EQ(m1.action.heading, unik_search::SensingAction::NORTH);
  expectOnly(m1, north_target);

  // A second pose at a later stamp: the detector takes the pose at the
  // image's stamp, not the first one.
  const ros::Time t2 = ros::Time::now();
  const Sent b = send(east, {north_target, east_target}, t2);
  publish(b);
  const unik_search::Measurement m2 = next();
  EXPECT_EQ(m2.header.stamp, t2);
  EXPECT_EQ(m2.action.cell, east.cell);
  EXPECT_EQ(m2.action.heading, unik_search::SensingAction::EAST);
  EXPECT_EQ(m2.sequence, m1.sequence + 1);
  expectOnly(m2, east_target);

  // The same frame again (a resend): the same measurement, no new sequence.
  publish(b);
  const unik_search::Measurement m2_again = next();
  EXPECT_EQ(m2_again.sequence, m2.sequence);
  EXPECT_EQ(m2_again.y, m2.y);

  // Bad frames are counted under their names and produce nothing: the next
  // measurement is the good frame's after them. (One at a time: the node's
  // queues hold one message each, so a burst would drop some uncounted.)
  Sent yuv = send(north, {north_target}, ros::Time::now());
  yuv.color->encoding = "yuv422";
  publish(yuv);
  expectCounter("dropped bad_encoding", "1");
  Sent small = send(north, {north_target}, ros::Time::now());
  small.depth->width /= 2;
  small.depth->height /= 2;
  small.depth->step /= 2;
  small.depth->data.resize(small.depth->step * small.depth->height);
  publish(small);
  expectCounter("dropped size_mismatch", "1");
  Sent mono16 = send(north, {north_target}, ros::Time::now());
  mono16.depth->encoding = "mono16";
  publish(mono16);
  expectCounter("dropped bad_encoding", "2");
  Sent stale = send(north, {north_target}, ros::Time::now() - ros::Duration(5.0));
  publish(stale);
  expectCounter("dropped stale_frame", "1");
  const ros::Time t3 = ros::Time::now();
  publish(send(east, {east_target}, t3));
  const unik_search::Measurement m3 = next();
  EXPECT_EQ(m3.header.stamp, t3) << "a bad frame produced a measurement";
  EXPECT_EQ(m3.sequence, m2.sequence + 1);
  expectOnly(m3, east_target);

  // NaN depth: a measurement of zeros (the person cannot be placed), not a crash.
  Sent nan = send(north, {north_target}, ros::Time::now());
  const cv::Mat nan_depth(static_cast<int>(nan.depth->height), static_cast<int>(nan.depth->width), CV_32FC1,
                          cv::Scalar(std::numeric_limits<float>::quiet_NaN()));
  unik::node::toDepthMessage(nan_depth, nan.depth.get());
  publish(nan);
  const unik_search::Measurement m4 = next();
  EXPECT_EQ(m4.header.stamp, nan.color->header.stamp);
  for (double y : m4.y) EXPECT_EQ(y, 0.0);

  expectCounter("detections no_range", "1");
  expectCounter("frames repeated (same measurement sent again)", "1");
  expectCounter("measurements published", "4");
  expectCounter("dropped no_transform", "0");
}

// Triggered mode (robots): frames without a request, or stamped before it, or
// whose camera pose is not the requested action's, never become measurements;
// the first matching frame after the request does, exactly once; a request no
// frame answers fails with the reason.
class TriggeredDetectorTest : public DetectorNodeTest {
 protected:
  const char* robotNamespace() const override { return "robot_1"; }
  void SetUp() override {
    DetectorNodeTest::SetUp();
    if (IsSkipped() || HasFatalFailure()) return;
    request_pub_ = nh_.advertise<unik_search::MeasureRequest>("/robot_1/measure_request", 10);
    reply_sub_ = nh_.subscribe<unik_search::MeasureReply>(
        "/robot_1/measure_reply", 10, [this](const unik_search::MeasureReply::ConstPtr& r) { replies_.push_back(*r); });
    ASSERT_TRUE(waitForSubscribers(request_pub_, 1, 10.0));
    ASSERT_TRUE(waitFor([&] { return reply_sub_.getNumPublishers() > 0; }, 10.0));
  }
  unik_search::MeasureRequest request(uint32_t id, const SensingAction& action, double timeout_s) {
    unik_search::MeasureRequest r;
    r.header.stamp = ros::Time::now();
    r.header.frame_id = "map";
    r.robot_id = 0;
    r.request_id = id;
    r.action.cell = action.cell;
    r.action.heading = static_cast<uint8_t>(action.heading);
    r.position_tolerance = 1.0;
    r.yaw_tolerance = 0.35;
    r.timeout = timeout_s;
    request_pub_.publish(r);
    return r;
  }
  ros::Publisher request_pub_;
  ros::Subscriber reply_sub_;
  std::vector<unik_search::MeasureReply> replies_;
};

TEST_F(TriggeredDetectorTest, MeasuresOnlyOnRequestFromTheFirstMatchingFrameAfterIt) {
  const SensingAction north{grid_.index(8, 2), Heading::kNorth};
  const int north_target = grid_.index(8, 3);
  const SensingAction east{grid_.index(3, 5), Heading::kEast};

  publish(send(north, {north_target}, ros::Time::now()));
  EXPECT_FALSE(waitFor([&] { return !received_.empty(); }, 2.0)) << "measured a frame nobody asked for";

  const unik_search::MeasureRequest asked = request(1, north, 20.0);
  // A frame stamped before the request (the robot was still on its way) is not used.
  publish(send(north, {north_target}, asked.header.stamp - ros::Duration(0.5)));
  EXPECT_FALSE(waitFor([&] { return !received_.empty(); }, 2.0)) << "used a frame stamped before the request";
  // The camera looks the wrong way: not used either.
  waitFor([] { return false; }, 0.05);
  publish(send(east, {north_target}, ros::Time::now()));
  EXPECT_FALSE(waitFor([&] { return !received_.empty(); }, 2.0)) << "used a frame of another action";
  waitFor([] { return false; }, 0.05);
  const ros::Time good = ros::Time::now();
  publish(send(north, {north_target}, good));
  const unik_search::Measurement m = next();
  EXPECT_EQ(m.header.stamp, good);
  EXPECT_EQ(m.action.cell, north.cell);
  expectOnly(m, north_target);
  ASSERT_TRUE(waitFor([&] { return !replies_.empty(); }, 5.0));
  EXPECT_TRUE(replies_[0].success) << replies_[0].reason;
  EXPECT_EQ(replies_[0].request_id, 1u);
  EXPECT_EQ(replies_[0].sequence, m.sequence);
  // Answered: later frames are not measurements.
  waitFor([] { return false; }, 0.05);
  publish(send(north, {north_target}, ros::Time::now()));
  EXPECT_FALSE(waitFor([&] { return received_.size() > 1; }, 2.0)) << "a second measurement for one request";

  // A request no frame matches fails with the reason when its timeout passes.
  request(2, east, 1.5);
  waitFor([] { return false; }, 0.1);
  publish(send(north, {north_target}, ros::Time::now()));
  ASSERT_TRUE(waitFor([&] { return replies_.size() > 1; }, 10.0));
  EXPECT_FALSE(replies_[1].success);
  EXPECT_EQ(replies_[1].request_id, 2u);
  EXPECT_NE(replies_[1].reason.find("the camera is"), std::string::npos) << replies_[1].reason;
  EXPECT_NE(replies_[1].reason.find("from cell " + std::to_string(east.cell)), std::string::npos)
      << replies_[1].reason;
  EXPECT_EQ(received_.size(), 1u);
}

}  // namespace
