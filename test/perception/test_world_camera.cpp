// world_node in camera mode with robot_0's detector_node (rostest
// world_camera.test, one robot on 8x8 cells of 15 m, lockstep off); this
// node plays the planner. For an action next to a true target the world
// publishes the camera's RGB-D frame in robot_0's optical frame with the
// camera's pose on tf at the frame's stamp, publishes no measurement of its
// own, and the detector's measurement of that frame has the target's cell.
#include <cmath>
#include <string>
#include <vector>

#include <geometry_msgs/TransformStamped.h>
#include <gtest/gtest.h>
#include <ros/ros.h>
#include <sensor_msgs/CameraInfo.h>
#include <sensor_msgs/Image.h>
#include <tf2_ros/buffer.h>
#include <tf2_ros/transform_listener.h>
#include <unik_search/GroundTruth.h>
#include <unik_search/Measurement.h>
#include <unik_search/SensingAction.h>

#include "../ros/ros_test_helpers.hpp"
#include "test_support.hpp"
#include "unik_search/core/action.hpp"
#include "unik_search/perception/ros/image_conversions.hpp"
#include "unik_search/ros/conversions.hpp"
#include "unik_search/ros/params.hpp"

namespace {

using unik_test::waitFor;

using unik::perception::test::actionNextTo;

TEST(WorldCamera, RendersTheRobotsViewForItsDetector) {
  UNIK_REQUIRE_VIDEO();
  UNIK_REQUIRE_MODEL();
  ros::NodeHandle nh;
  ASSERT_TRUE(waitFor([&] { return nh.hasParam("/world/agents"); }, 10.0));
  unik::node::ParamReader reader(ros::NodeHandle("/world"));
  const unik::node::WorldParams params = unik::node::loadWorldParams(reader);
  ASSERT_EQ(params.sensor_mode, "camera");
  ASSERT_FALSE(params.lockstep);

  unik_search::GroundTruth::ConstPtr truth;
  sensor_msgs::Image::ConstPtr image, depth;
  sensor_msgs::CameraInfo::ConstPtr info;
  std::vector<unik_search::Measurement> measurements;
  std::vector<std::string> publishers;  // the node that sent each measurement
  auto truth_sub = nh.subscribe<unik_search::GroundTruth>(
      "/ground_truth", 1, [&](const unik_search::GroundTruth::ConstPtr& m) { truth = m; });
  auto image_sub = nh.subscribe<sensor_msgs::Image>("/robot_0/camera/color/image_raw", 1,
                                                    [&](const sensor_msgs::Image::ConstPtr& m) { image = m; });
  auto depth_sub = nh.subscribe<sensor_msgs::Image>("/robot_0/camera/aligned_depth_to_color/image_raw", 1,
                                                    [&](const sensor_msgs::Image::ConstPtr& m) { depth = m; });
  auto info_sub = nh.subscribe<sensor_msgs::CameraInfo>("/robot_0/camera/color/camera_info", 1,
                                                        [&](const sensor_msgs::CameraInfo::ConstPtr& m) { info = m; });
  using MeasurementEvent = ros::MessageEvent<const unik_search::Measurement>;
  const boost::function<void(const MeasurementEvent&)> on_measurement = [&](const MeasurementEvent& event) {
    measurements.push_back(*event.getMessage());
    publishers.push_back(event.getPublisherName());
  };
  ros::SubscribeOptions options;
  options.initByFullCallbackType<const MeasurementEvent&>("/robot_0/measurements", 10, on_measurement);
  ros::Subscriber measurement_sub = nh.subscribe(options);
  auto action_pub = nh.advertise<unik_search::SensingAction>("/robot_0/action", 10);
  tf2_ros::Buffer tf_buffer;
  tf2_ros::TransformListener tf_listener(tf_buffer);

  ASSERT_TRUE(waitFor([&] { return truth != nullptr; }, 60.0)) << "world_node did not start (see its log)";
  ASSERT_TRUE(unik_test::waitForSubscribers(action_pub, 1, 30.0));
  ASSERT_TRUE(waitFor([&] { return image_sub.getNumPublishers() > 0 && measurement_sub.getNumPublishers() > 0; },
                      60.0))
      << "no camera or no detector_node (see their logs)";
  // The world serves the camera; the only measurements publisher is the detector.
  EXPECT_EQ(measurement_sub.getNumPublishers(), 1u);

  unik::World world;
  std::vector<int> starts;
  ASSERT_TRUE(unik::node::fromMessage(*truth, &world, &starts));
  const unik::GridGeometry& grid = world.grid;
  ASSERT_FALSE(world.targets.empty());

  int checked = 0;
  for (int target : world.targets) {
    unik::SensingAction action;
    if (!actionNextTo(grid, target, &action) || world.isTarget(action.cell)) continue;
    const size_t before = measurements.size();
    image.reset();
    unik_search::SensingAction msg;
    ASSERT_TRUE(unik::node::toMessage(action, grid, &msg));
    action_pub.publish(msg);
    ASSERT_TRUE(waitFor([&] { return measurements.size() > before; }, 60.0)) << "no measurement for cell " << target;
    const unik_search::Measurement m = measurements[before];
    // The frame comes on its own connections: under load the detector's
    // measurement of it can reach this node first.
    ASSERT_TRUE(waitFor([&] { return image && depth && info; }, 30.0)) << "no camera frame";
    // The frame: robot_0's optical frame, one stamp, colour + registered depth.
    EXPECT_EQ(image->header.frame_id, "robot_0/camera_optical_frame");
    EXPECT_EQ(image->header.stamp, m.header.stamp);
    EXPECT_EQ(depth->header.stamp, m.header.stamp);
    EXPECT_EQ(info->header.stamp, m.header.stamp);
    EXPECT_EQ(image->encoding, "bgr8");
    EXPECT_EQ(depth->encoding, "32FC1");
    EXPECT_EQ(image->width, 1280u);
    EXPECT_EQ(depth->height, 720u);
    EXPECT_DOUBLE_EQ(info->K[0], 640.0);  // 90 deg over 1280 px
    // The camera's pose at the stamp: world/camera/x ahead of the cell centre, looking along the heading.
    geometry_msgs::TransformStamped t;
    ASSERT_NO_THROW(t = tf_buffer.lookupTransform("map", "robot_0/camera_optical_frame", m.header.stamp,
                                                  ros::Duration(2.0)));
    unik::perception::CameraPose2D pose;
    std::string detail;
    ASSERT_EQ(unik::node::cameraPoseFromTransform(t.transform, &pose, &detail), unik::node::FrameError::kNone);
    const double yaw = unik::headingYaw(action.heading);
    const Eigen::Vector2d expected = grid.cellCenterMeters(action.cell) +
                                     params.camera_x_m * Eigen::Vector2d(std::cos(yaw), std::sin(yaw));
    EXPECT_NEAR((pose.position_m - expected).norm(), 0.0, 1e-6);
    EXPECT_NEAR(std::remainder(pose.yaw_rad - yaw, 2 * M_PI), 0.0, 1e-6);
    EXPECT_NEAR(t.transform.translation.z, params.camera_z_m, 1e-9);
    // The detector's measurement of it.
    EXPECT_EQ(m.header.frame_id, "robot_0/camera_optical_frame");
    EXPECT_EQ(publishers[before], "/robot_0/detector") << "the measurement is not the detector's";
    EXPECT_EQ(m.action.cell, action.cell);
    EXPECT_EQ(m.action.heading, static_cast<uint8_t>(action.heading));
    for (size_t q = 0; q < m.cells.size(); ++q) {
      if (m.cells[q] == target) {
        EXPECT_GE(m.y[q], 0.5) << "the person in cell " << target << " one cell ahead";
      } else if (!world.isTarget(m.cells[q])) {
        EXPECT_EQ(m.y[q], 0.0) << "cell " << m.cells[q] << " holds no person";
      }
    }
    ++checked;
    if (checked == 2) break;
  }
  EXPECT_GE(checked, 1);
}

}  // namespace
