// The ROS side of perception without a master: the stamp matcher of
// detector_node, sensor_msgs <-> cv::Mat for every encoding it reads and the
// ones it refuses, CameraInfo, and the tf pose <-> camera pose round trip.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstring>
#include <limits>
#include <memory>
#include <string>

#include "unik_search/perception/frame_matcher.hpp"
#include "unik_search/perception/ros/image_conversions.hpp"

namespace unik::node {
namespace {

using unik::perception::CameraIntrinsics;
using unik::perception::CameraPose2D;
using unik::perception::FrameStream;
using Matcher = unik::perception::FrameMatcher<int, int, int>;

TEST(FrameMatcher, MatchesEqualStampsInAnyOrder) {
  Matcher m;
  EXPECT_FALSE(m.addDepth(100, 2));
  EXPECT_FALSE(m.addInfo(100, 3));
  const auto frame = m.addColor(100, 1);
  ASSERT_TRUE(frame);
  EXPECT_EQ(frame->stamp_ns, 100u);
  EXPECT_EQ(frame->color, 1);
  EXPECT_EQ(frame->depth, 2);
  EXPECT_EQ(frame->info, 3);
  EXPECT_EQ(m.matched(), 1u);
  // The same frame sent again (world_node's resend) matches again.
  EXPECT_FALSE(m.addInfo(100, 3));
  EXPECT_FALSE(m.addColor(100, 1));
  EXPECT_TRUE(m.addDepth(100, 2));
  EXPECT_EQ(m.matched(), 2u);
  for (FrameStream s : {FrameStream::kColor, FrameStream::kDepth, FrameStream::kInfo}) EXPECT_EQ(m.dropped(s), 0u);
}

TEST(FrameMatcher, KeepsOnlyTheNewestAndCountsWhatItDrops) {
  Matcher m;
  EXPECT_FALSE(m.addColor(100, 1));
  EXPECT_FALSE(m.addDepth(100, 1));
  // A newer colour image: the frame of 100 can no longer complete (its info
  // would have to come after a newer colour image, and streams are in order).
  EXPECT_FALSE(m.addColor(200, 2));
  EXPECT_EQ(m.dropped(FrameStream::kColor), 1u);
  EXPECT_EQ(m.dropped(FrameStream::kDepth), 1u);
  // A late camera info of 100 is dropped at once.
  EXPECT_FALSE(m.addInfo(100, 1));
  EXPECT_EQ(m.dropped(FrameStream::kInfo), 1u);
  EXPECT_FALSE(m.addDepth(200, 2));
  const auto frame = m.addInfo(200, 2);
  ASSERT_TRUE(frame);
  EXPECT_EQ(frame->stamp_ns, 200u);
  EXPECT_EQ(frame->color, 2);
  // A colour image replaced by one of the same stream unused is superseded.
  EXPECT_FALSE(m.addColor(300, 3));
  EXPECT_FALSE(m.addColor(400, 4));
  EXPECT_EQ(m.dropped(FrameStream::kColor), 2u);
  EXPECT_EQ(m.matched(), 1u);
}

TEST(FrameMatcher, RestartsWhenTimeJumpsBack) {
  Matcher m(1000);
  EXPECT_FALSE(m.addColor(1000000, 1));
  EXPECT_FALSE(m.addDepth(1000000, 1));
  // A bag played again from its start: stamps far older than the newest.
  EXPECT_FALSE(m.addColor(10, 2));
  EXPECT_EQ(m.restarts(), 1u);
  EXPECT_FALSE(m.addDepth(10, 2));
  EXPECT_TRUE(m.addInfo(10, 2));
  // Within the jump tolerance an older stamp is just late.
  EXPECT_FALSE(m.addColor(2000, 3));
  EXPECT_FALSE(m.addDepth(1500, 3));
  EXPECT_EQ(m.restarts(), 1u);
  EXPECT_EQ(m.dropped(FrameStream::kDepth), 2u);
}

sensor_msgs::Image image(const std::string& encoding, uint32_t width, uint32_t height, uint32_t bytes_per_pixel) {
  sensor_msgs::Image msg;
  msg.encoding = encoding;
  msg.width = width;
  msg.height = height;
  msg.step = width * bytes_per_pixel;
  msg.data.assign(static_cast<size_t>(msg.step) * height, 0);
  return msg;
}

TEST(ImageConversions, ColourEncodingsBecomeBgr) {
  sensor_msgs::Image rgb = image("rgb8", 4, 2, 3);
  rgb.data[0] = 10;  // R of pixel (0, 0)
  rgb.data[1] = 20;  // G
  rgb.data[2] = 30;  // B
  cv::Mat out;
  std::string detail;
  ASSERT_EQ(colorFromMessage(rgb, &out, &detail), FrameError::kNone) << detail;
  ASSERT_EQ(out.type(), CV_8UC3);
  EXPECT_EQ(out.at<cv::Vec3b>(0, 0), cv::Vec3b(30, 20, 10));

  sensor_msgs::Image bgr = rgb;
  bgr.encoding = "bgr8";
  ASSERT_EQ(colorFromMessage(bgr, &out, &detail), FrameError::kNone);
  EXPECT_EQ(out.at<cv::Vec3b>(0, 0), cv::Vec3b(10, 20, 30));

  sensor_msgs::Image rgba = image("rgba8", 3, 3, 4);
  rgba.data[4] = 1;  // R of pixel (0, 1)
  rgba.data[6] = 3;  // B
  ASSERT_EQ(colorFromMessage(rgba, &out, &detail), FrameError::kNone);
  ASSERT_EQ(out.type(), CV_8UC4);
  EXPECT_EQ(out.at<cv::Vec4b>(0, 1)[0], 3);
  EXPECT_EQ(out.at<cv::Vec4b>(0, 1)[2], 1);

  sensor_msgs::Image mono = image("mono8", 5, 4, 1);
  mono.data[7] = 99;
  ASSERT_EQ(colorFromMessage(mono, &out, &detail), FrameError::kNone);
  EXPECT_EQ(out.type(), CV_8UC1);
  EXPECT_EQ(out.at<uint8_t>(1, 2), 99);

  // Rows padded beyond width x 3 (step > row size) are read row by row.
  sensor_msgs::Image padded = image("bgr8", 2, 2, 3);
  padded.step = 8;
  padded.data.assign(16, 0);
  padded.data[8] = 7;  // B of pixel (1, 0)
  ASSERT_EQ(colorFromMessage(padded, &out, &detail), FrameError::kNone);
  EXPECT_EQ(out.at<cv::Vec3b>(1, 0)[0], 7);
  // The copy owns its pixels: the message may go away.
  padded.data.assign(16, 1);
  EXPECT_EQ(out.at<cv::Vec3b>(1, 0)[0], 7);
}

TEST(ImageConversions, RefusesWhatItDoesNotReadWithANamedReason) {
  cv::Mat out;
  std::string detail;
  for (const char* encoding : {"yuv422", "bayer_rggb8", "rgb16", "32FC1", "16UC1", ""}) {
    sensor_msgs::Image msg = image(encoding, 4, 4, 4);
    EXPECT_EQ(colorFromMessage(msg, &out, &detail), FrameError::kBadEncoding) << encoding;
    EXPECT_NE(detail.find("encoding"), std::string::npos) << detail;
  }
  for (const char* encoding : {"mono8", "bgr8", "32FC2", "64FC1", "mono16"}) {
    sensor_msgs::Image msg = image(encoding, 4, 4, 4);
    EXPECT_EQ(depthFromMessage(msg, &out, &detail), FrameError::kBadEncoding) << encoding;
    EXPECT_NE(detail.find("32FC1 in metres or 16UC1 in millimetres"), std::string::npos) << detail;
  }
  EXPECT_EQ(colorFromMessage(image("bgr8", 0, 0, 3), &out, &detail), FrameError::kEmptyImage);
  EXPECT_EQ(depthFromMessage(image("32FC1", 8, 0, 4), &out, &detail), FrameError::kEmptyImage);
  sensor_msgs::Image short_data = image("bgr8", 4, 4, 3);
  short_data.data.resize(40);
  EXPECT_EQ(colorFromMessage(short_data, &out, &detail), FrameError::kBadLayout);
  EXPECT_NE(detail.find("needs 48"), std::string::npos) << detail;
  sensor_msgs::Image short_step = image("32FC1", 4, 4, 4);
  short_step.step = 12;
  EXPECT_EQ(depthFromMessage(short_step, &out, &detail), FrameError::kBadLayout);
  sensor_msgs::Image huge = image("mono8", 1, 1, 1);
  huge.width = 100000;
  EXPECT_EQ(colorFromMessage(huge, &out, &detail), FrameError::kBadLayout);
}

TEST(ImageConversions, DepthInMetresAndMillimetres) {
  cv::Mat depth(2, 3, CV_32FC1, cv::Scalar(4.25f));
  depth.at<float>(1, 2) = std::numeric_limits<float>::quiet_NaN();
  depth.at<float>(0, 1) = std::numeric_limits<float>::infinity();
  sensor_msgs::Image msg;
  toDepthMessage(depth, &msg);
  EXPECT_EQ(msg.encoding, "32FC1");
  cv::Mat back;
  std::string detail;
  ASSERT_EQ(depthFromMessage(msg, &back, &detail), FrameError::kNone) << detail;
  ASSERT_EQ(back.type(), CV_32FC1);
  EXPECT_EQ(back.at<float>(0, 0), 4.25f);
  EXPECT_TRUE(std::isnan(back.at<float>(1, 2)));
  EXPECT_TRUE(std::isinf(back.at<float>(0, 1)));

  // The other byte order is swapped.
  sensor_msgs::Image swapped = msg;
  swapped.is_bigendian = msg.is_bigendian ? 0 : 1;
  for (size_t i = 0; i + 3 < swapped.data.size(); i += 4) std::reverse(swapped.data.begin() + i, swapped.data.begin() + i + 4);
  ASSERT_EQ(depthFromMessage(swapped, &back, &detail), FrameError::kNone);
  EXPECT_EQ(back.at<float>(1, 1), 4.25f);

  // 16UC1 millimetres (REP 118): 0 is no return.
  sensor_msgs::Image mm = image("16UC1", 2, 1, 2);
  mm.is_bigendian = msg.is_bigendian;
  const uint16_t values[2] = {18750, 0};
  std::memcpy(mm.data.data(), values, sizeof(values));
  ASSERT_EQ(depthFromMessage(mm, &back, &detail), FrameError::kNone) << detail;
  EXPECT_FLOAT_EQ(back.at<float>(0, 0), 18.75f);
  EXPECT_TRUE(std::isnan(back.at<float>(0, 1)));
}

TEST(ImageConversions, ColourRoundTrip) {
  cv::Mat bgr(3, 5, CV_8UC3);
  cv::randu(bgr, 0, 255);
  sensor_msgs::Image msg;
  toColorMessage(bgr, &msg);
  EXPECT_EQ(msg.encoding, "bgr8");
  EXPECT_EQ(msg.step, 15u);
  cv::Mat back;
  std::string detail;
  ASSERT_EQ(colorFromMessage(msg, &back, &detail), FrameError::kNone);
  EXPECT_EQ(cv::norm(bgr, back, cv::NORM_INF), 0.0);
}

TEST(ImageConversions, CameraInfo) {
  const CameraIntrinsics k = CameraIntrinsics::fromHorizontalFov(1280, 720, 90.0);
  sensor_msgs::CameraInfo info;
  toCameraInfo(k, &info);
  CameraIntrinsics back;
  std::string detail;
  ASSERT_EQ(intrinsicsFromMessage(info, &back, &detail), FrameError::kNone) << detail;
  EXPECT_EQ(back.width, 1280);
  EXPECT_EQ(back.height, 720);
  EXPECT_DOUBLE_EQ(back.fx, 640.0);
  EXPECT_DOUBLE_EQ(back.cx, 639.5);
  EXPECT_DOUBLE_EQ(back.cy, 359.5);

  sensor_msgs::CameraInfo zero = info;
  zero.K = {};  // an uncalibrated driver
  EXPECT_EQ(intrinsicsFromMessage(zero, &back, &detail), FrameError::kBadCameraInfo);
  EXPECT_NE(detail.find("focal"), std::string::npos) << detail;
  sensor_msgs::CameraInfo binned = info;
  binned.binning_x = 2;
  EXPECT_EQ(intrinsicsFromMessage(binned, &back, &detail), FrameError::kBadCameraInfo);
  sensor_msgs::CameraInfo roi = info;
  roi.roi.width = 640;
  roi.roi.height = 360;
  EXPECT_EQ(intrinsicsFromMessage(roi, &back, &detail), FrameError::kBadCameraInfo);
  roi.roi.width = 1280;
  roi.roi.height = 720;  // the full image: fine
  EXPECT_EQ(intrinsicsFromMessage(roi, &back, &detail), FrameError::kNone);
}

TEST(ImageConversions, CameraPoseRoundTripsThroughTheOpticalFrame) {
  for (double yaw_deg : {0.0, 90.0, 180.0, -90.0, 33.0, -147.0}) {
    CameraPose2D pose;
    pose.position_m = Eigen::Vector2d(12.5, -3.0);
    pose.yaw_rad = yaw_deg * M_PI / 180.0;
    const geometry_msgs::Transform t = opticalTransform(pose, 1.5);
    EXPECT_DOUBLE_EQ(t.translation.z, 1.5);
    CameraPose2D back;
    std::string detail;
    ASSERT_EQ(cameraPoseFromTransform(t, &back, &detail), FrameError::kNone) << detail;
    EXPECT_NEAR(back.position_m.x(), 12.5, 1e-12);
    EXPECT_NEAR(back.position_m.y(), -3.0, 1e-12);
    EXPECT_NEAR(std::remainder(back.yaw_rad - pose.yaw_rad, 2 * M_PI), 0.0, 1e-12) << yaw_deg;
  }
  // world_node's optical frame (REP 103 quaternion under a yaw-0 base): looks east.
  geometry_msgs::Transform t;
  t.rotation.x = -0.5;
  t.rotation.y = 0.5;
  t.rotation.z = -0.5;
  t.rotation.w = 0.5;
  CameraPose2D east;
  std::string detail;
  ASSERT_EQ(cameraPoseFromTransform(t, &east, &detail), FrameError::kNone);
  EXPECT_NEAR(east.yaw_rad, 0.0, 1e-12);
  // A body frame (x forward) used as the image's frame looks down its z: refused.
  geometry_msgs::Transform body;
  body.rotation.w = 1.0;
  EXPECT_EQ(cameraPoseFromTransform(body, &east, &detail), FrameError::kBadCameraPose);
  EXPECT_NE(detail.find("optical frame"), std::string::npos) << detail;
  geometry_msgs::Transform nan = t;
  nan.translation.x = std::numeric_limits<double>::quiet_NaN();
  EXPECT_EQ(cameraPoseFromTransform(nan, &east, &detail), FrameError::kBadCameraPose);
}

// The mount the horizon band follows: the optical frame's height above the
// map and its axis' pitch below the horizontal.
TEST(ImageConversions, CameraMountFromTheOpticalFrame) {
  CameraPose2D pose;
  pose.position_m = Eigen::Vector2d(3.0, 4.0);
  pose.yaw_rad = 0.7;
  const geometry_msgs::Transform level = opticalTransform(pose, 1.8);
  unik::perception::CameraMount mount = cameraMountFromTransform(level);
  EXPECT_DOUBLE_EQ(mount.height_m, 1.8);
  EXPECT_NEAR(mount.pitch_rad, 0.0, 1e-12);
  for (const double pitch_deg : {-10.0, 5.0, 25.0}) {
    // Tilt the optical frame about its own x (right) axis: +a turns z
    // (forward) towards -y (up), so looking down by p is a = -p.
    const double a = -pitch_deg * M_PI / 180.0;
    const geometry_msgs::Quaternion& q = level.rotation;
    const double rx = std::sin(a / 2), rw = std::cos(a / 2);
    geometry_msgs::Transform tilted = level;
    tilted.rotation.w = q.w * rw - q.x * rx;
    tilted.rotation.x = q.w * rx + q.x * rw;
    tilted.rotation.y = q.y * rw + q.z * rx;
    tilted.rotation.z = q.z * rw - q.y * rx;
    mount = cameraMountFromTransform(tilted);
    EXPECT_NEAR(mount.pitch_rad * 180.0 / M_PI, pitch_deg, 1e-9);
    CameraPose2D back;
    std::string detail;
    ASSERT_EQ(cameraPoseFromTransform(tilted, &back, &detail), FrameError::kNone) << detail;
    EXPECT_NEAR(std::remainder(back.yaw_rad - pose.yaw_rad, 2 * M_PI), 0.0, 1e-9) << "pitch leaves the yaw";
  }
}

TEST(FrameErrors, HaveStableNames) {
  EXPECT_STREQ(toString(FrameError::kBadEncoding), "bad_encoding");
  EXPECT_STREQ(toString(FrameError::kStale), "stale_frame");
  for (int e = 0; e < kFrameErrorCount; ++e) EXPECT_STRNE(toString(static_cast<FrameError>(e)), "invalid");
}

}  // namespace
}  // namespace unik::node
