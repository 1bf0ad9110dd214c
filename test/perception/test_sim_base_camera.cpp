// sim_base_node's camera sensor with robot_0's triggered detector_node
// (rostest sim_base_camera.test). A measurement is asked for while the base
// still drives to the action: every frame is rendered at the pose the base
// has on tf at the frame's stamp (frames on the way do not match the action
// and are refused by the detector), and the measurement comes from a frame
// taken standing at the action, seeing the person one cell ahead.
#include <cmath>
#include <mutex>
#include <string>
#include <vector>

#include <actionlib/client/simple_action_client.h>
#include <geometry_msgs/TransformStamped.h>
#include <gtest/gtest.h>
#include <move_base_msgs/MoveBaseAction.h>
#include <ros/ros.h>
#include <sensor_msgs/Image.h>
#include <tf2_ros/buffer.h>
#include <tf2_ros/transform_listener.h>
#include <unik_search/GroundTruth.h>
#include <unik_search/MeasureReply.h>
#include <unik_search/MeasureRequest.h>
#include <unik_search/Measurement.h>

#include "../ros/ros_test_helpers.hpp"
#include "test_support.hpp"
#include "unik_search/core/mission_executive.hpp"
#include "unik_search/ros/conversions.hpp"

namespace {

using unik::perception::test::actionNextTo;
using unik_test::waitFor;

constexpr double kCameraX = 0.2;  // [m] base/camera/x (sim_base_node's default)

TEST(SimBaseCamera, RendersAtTheBasesPoseAndTheDetectorMeasuresOnArrival) {
  UNIK_REQUIRE_VIDEO();
  UNIK_REQUIRE_MODEL();
  ros::NodeHandle nh;
  unik_search::GroundTruth::ConstPtr truth;
  std::vector<ros::Time> frames;
  std::vector<unik_search::Measurement> measurements;
  unik_search::MeasureReply::ConstPtr reply;
  auto truth_sub = nh.subscribe<unik_search::GroundTruth>("/robot_0/ground_truth", 1,
                                                          [&](const auto& m) { truth = m; });
  auto image_sub = nh.subscribe<sensor_msgs::Image>("/robot_0/camera/color/image_raw", 10, [&](const auto& m) {
    EXPECT_EQ(m->header.frame_id, "robot_0/camera_optical_frame");
    frames.push_back(m->header.stamp);
  });
  auto measurement_sub = nh.subscribe<unik_search::Measurement>(
      "/robot_0/measurements", 10, [&](const auto& m) { measurements.push_back(*m); });
  auto reply_sub = nh.subscribe<unik_search::MeasureReply>("/robot_0/measure_reply", 10, [&](const auto& m) {
    if (m->request_id == 7) reply = m;
  });
  auto request_pub = nh.advertise<unik_search::MeasureRequest>("/robot_0/measure_request", 10);
  tf2_ros::Buffer tf(ros::Duration(120.0));
  tf2_ros::TransformListener listener(tf);
  actionlib::SimpleActionClient<move_base_msgs::MoveBaseAction> move_base("/robot_0/move_base", true);

  ASSERT_TRUE(waitFor([&] { return truth != nullptr; }, 60.0)) << "sim_base_node did not start (see its log)";
  ASSERT_TRUE(move_base.waitForServer(ros::Duration(30.0)));
  ASSERT_TRUE(unik_test::waitForSubscribers(request_pub, 2, 60.0)) << "sim base and detector on measure_request";
  ASSERT_TRUE(waitFor([&] { return measurement_sub.getNumPublishers() > 0 && image_sub.getNumPublishers() > 0; }, 60.0))
      << "no camera or no detector_node (see their logs)";
  unik::World world;
  std::vector<int> starts;
  ASSERT_TRUE(unik::node::fromMessage(*truth, &world, &starts));
  const unik::GridGeometry& grid = world.grid;
  // The action next to a target farthest from the start (cell 0), so the base drives a while.
  unik::SensingAction action;
  int target = -1;
  double farthest = -1.0;
  for (int t : world.targets) {
    unik::SensingAction a;
    if (!actionNextTo(grid, t, &a) || world.isTarget(a.cell)) continue;
    const double d = grid.cellCenterMeters(a.cell).norm();
    if (d > farthest) farthest = d, action = a, target = t;
  }
  ASSERT_GE(target, 0);
  ASSERT_GT(farthest, 30.0) << "the action is too close to the start to ask while driving";

  const unik::PlanarPose goal_pose = unik::actionPose(grid, action);
  move_base_msgs::MoveBaseGoal goal;
  goal.target_pose.header.frame_id = "map";
  goal.target_pose.header.stamp = ros::Time::now();
  goal.target_pose.pose = unik::node::planarPose(goal_pose.x_m, goal_pose.y_m, goal_pose.yaw_rad);
  move_base.sendGoal(goal);
  waitFor([] { return false; }, 0.5);  // driving
  unik_search::SensingAction wanted;
  ASSERT_TRUE(unik::node::toMessage(action, grid, &wanted));
  const unik_search::MeasureRequest request = unik_test::measureRequest(0, 7, wanted, 0.5, 0.2, 60.0);
  request_pub.publish(request);
  ASSERT_TRUE(move_base.waitForResult(ros::Duration(60.0)));
  EXPECT_EQ(move_base.getState(), actionlib::SimpleClientGoalState::SUCCEEDED);
  ASSERT_TRUE(waitFor([&] { return reply != nullptr; }, 60.0)) << "no reply from the detector";
  ASSERT_TRUE(reply->success) << reply->reason;
  ASSERT_EQ(measurements.size(), 1u);
  const unik_search::Measurement& m = measurements[0];
  EXPECT_EQ(m.sequence, reply->sequence);
  EXPECT_EQ(m.action.cell, action.cell);
  EXPECT_EQ(m.action.heading, static_cast<uint8_t>(action.heading));
  EXPECT_GE(m.header.stamp, request.header.stamp);

  // Every frame was drawn where tf had the camera at its stamp: on the way
  // (the first ones, not at the action) and at the action (the measured one).
  ASSERT_GE(frames.size(), 2u);
  int on_the_way = 0;
  bool measured_frame_seen = false;
  for (const ros::Time& stamp : frames) {
    geometry_msgs::TransformStamped base, optical;
    ASSERT_NO_THROW(base = tf.lookupTransform("map", "robot_0/base_link", stamp, ros::Duration(1.0)));
    ASSERT_NO_THROW(optical = tf.lookupTransform("map", "robot_0/camera_optical_frame", stamp, ros::Duration(1.0)));
    geometry_msgs::Pose p;
    p.orientation = base.transform.rotation;
    const double yaw = unik::node::yawOf(p);
    EXPECT_NEAR(optical.transform.translation.x, base.transform.translation.x + kCameraX * std::cos(yaw), 1e-6);
    EXPECT_NEAR(optical.transform.translation.y, base.transform.translation.y + kCameraX * std::sin(yaw), 1e-6);
    EXPECT_NEAR(optical.transform.translation.z, 1.8, 1e-9);
    const double off = std::hypot(base.transform.translation.x - goal_pose.x_m, base.transform.translation.y - goal_pose.y_m);
    if (off > 1.0) ++on_the_way;
    if (stamp == m.header.stamp) {
      measured_frame_seen = true;
      EXPECT_LT(off, 1e-6) << "measured from a frame taken at the action";
    }
  }
  EXPECT_GE(on_the_way, 1) << "the first frame is rendered where the base is when asked, on the way";
  EXPECT_TRUE(measured_frame_seen);
  for (size_t q = 0; q < m.cells.size(); ++q) {
    if (m.cells[q] == target) {
      EXPECT_GE(m.y[q], 0.5) << "the person in cell " << target << " one cell ahead";
    }
  }
}

}  // namespace
