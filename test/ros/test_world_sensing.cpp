// world_node as a planner sees it (rostest world_sensing.test, one robot on
// a 7x5 grid): for every heading at every edge cell, the measurement it
// serves equals unik_core's SimulatedSensor with the world's stream, the
// robot's tf pose is the action's cell centre and heading (REP-103/105), and
// actions that see no cell are refused with a warning.
#include <cmath>
#include <string>
#include <vector>

#include <geometry_msgs/TransformStamped.h>
#include <gtest/gtest.h>
#include <ros/ros.h>
#include <rosgraph_msgs/Log.h>
#include <tf2_ros/buffer.h>
#include <tf2_ros/transform_listener.h>
#include <unik_search/GroundTruth.h>
#include <unik_search/Measurement.h>
#include <unik_search/RobotState.h>
#include <unik_search/SensingAction.h>

#include "ros_test_helpers.hpp"
#include "unik_search/core/sensor.hpp"
#include "unik_search/ros/conversions.hpp"
#include "unik_search/ros/params.hpp"
#include "unik_search/core/sim_world.hpp"

namespace {

using unik_test::waitFor;

TEST(WorldSensing, AgreesWithTheCoreModelForEveryHeadingAtTheEdges) {
  ros::NodeHandle nh;
  unik::node::ParamReader reader(ros::NodeHandle("/world"));
  ASSERT_TRUE(waitFor([&] { return nh.hasParam("/world/agents"); }, 10.0));
  const unik::node::WorldParams params = unik::node::loadWorldParams(reader);
  ASSERT_EQ(params.agents, 1);
  ASSERT_FALSE(params.lockstep);

  unik_search::GroundTruth::ConstPtr truth;
  unik_search::RobotState::ConstPtr state;
  std::vector<unik_search::Measurement> measurements;
  std::vector<std::string> warnings;
  auto truth_sub = nh.subscribe<unik_search::GroundTruth>(
      "/ground_truth", 1, [&](const unik_search::GroundTruth::ConstPtr& m) { truth = m; });
  auto state_sub = nh.subscribe<unik_search::RobotState>(
      "/robot_0/robot_state", 10, [&](const unik_search::RobotState::ConstPtr& m) { state = m; });
  auto measurement_sub = nh.subscribe<unik_search::Measurement>(
      "/robot_0/measurements", 100, [&](const unik_search::Measurement::ConstPtr& m) { measurements.push_back(*m); });
  auto rosout_sub = nh.subscribe<rosgraph_msgs::Log>("/rosout", 100, [&](const rosgraph_msgs::Log::ConstPtr& m) {
    if (m->name == "/world" && m->level == rosgraph_msgs::Log::WARN) warnings.push_back(m->msg);
  });
  auto action_pub = nh.advertise<unik_search::SensingAction>("/robot_0/action", 10);
  tf2_ros::Buffer tf_buffer;
  tf2_ros::TransformListener tf_listener(tf_buffer);

  ASSERT_TRUE(waitFor([&] { return truth && state; }, 20.0)) << "no latched ground truth / robot state";
  ASSERT_TRUE(unik_test::waitForSubscribers(action_pub, 1, 20.0));
  ASSERT_TRUE(waitFor([&] { return measurement_sub.getNumPublishers() > 0; }, 20.0));

  unik::World world;
  std::vector<int> starts;
  ASSERT_TRUE(unik::node::fromMessage(*truth, &world, &starts));
  const unik::GridGeometry& grid = world.grid;
  EXPECT_EQ(grid, params.grid);
  EXPECT_EQ(world.targets, unik::SimWorld::worldFromSeed(params.grid, params.targets, params.seed).targets);
  EXPECT_EQ(starts, unik::SimWorld::startCells(params.grid, 1, params.seed));
  EXPECT_EQ(state->cell, starts[0]);
  EXPECT_EQ(state->state, unik_search::RobotState::IDLE);

  const unik::SimulatedSensor reference(world, params.sensor);
  unik::Rng reference_rng(unik::deriveSeed(static_cast<uint64_t>(params.seed), 1));
  const std::string base = params.robot_prefix + "0/" + params.base_frame;
  const std::string optical = params.robot_prefix + "0/" + params.camera_optical_frame;

  // An action that sees no grid cell is refused: the robot stays idle.
  const int corner = 0;
  unik_search::SensingAction out_of_grid;
  out_of_grid.cell = corner;
  out_of_grid.heading = unik_search::SensingAction::SOUTH;
  // Warnings are not latched: resend until one arrives.
  ASSERT_TRUE(waitFor([&] {
    action_pub.publish(out_of_grid);
    return waitFor([&] { return !warnings.empty(); }, 0.5);
  }, 15.0)) << "no warning for an action that sees nothing";
  EXPECT_NE(warnings.front().find("sees no grid cell"), std::string::npos) << warnings.front();
  EXPECT_EQ(state->state, unik_search::RobotState::IDLE);
  EXPECT_TRUE(measurements.empty());

  uint64_t sequence = 0;
  int checked = 0;
  for (int cell = 0; cell < grid.cellCount(); ++cell) {
    const unik::CellCoord c = grid.coord(cell);
    if (!(c.x == 0 || c.y == 0 || c.x == grid.width - 1 || c.y == grid.height - 1)) continue;
    for (int h = 0; h < unik::kHeadingCount; ++h) {
      const unik::SensingAction action{cell, static_cast<unik::Heading>(h)};
      if (unik::fieldOfView(grid, action, params.sensor.fov).empty()) continue;
      const uint32_t done = state->actions_completed;
      unik_search::SensingAction msg;
      ASSERT_TRUE(unik::node::toMessage(action, grid, &msg));
      action_pub.publish(msg);
      ASSERT_TRUE(waitFor([&] { return measurements.size() == sequence + 1; }, 10.0))
          << "no measurement for cell " << cell << " heading " << h;
      ASSERT_TRUE(waitFor([&] {
        return state->actions_completed == done + 1 && state->state == unik_search::RobotState::IDLE;
      }, 10.0));

      const unik_search::Measurement& got = measurements.back();
      const unik::Measurement expected = reference.sense(action, 0, sequence, reference_rng);
      unik::Measurement m;
      unik::node::fromMessage(got, &m);
      EXPECT_EQ(m.agent_id, 0);
      EXPECT_EQ(m.sequence, sequence);
      EXPECT_EQ(m.action, action);
      EXPECT_EQ(m.cells, expected.cells) << "cell " << cell << " heading " << h;
      EXPECT_EQ(m.ranges, expected.ranges);
      EXPECT_EQ(m.y, expected.y) << "cell " << cell << " heading " << h;
      EXPECT_EQ(got.header.frame_id, optical);
      EXPECT_GT(got.header.stamp.toSec(), 0.0);
      EXPECT_DOUBLE_EQ(got.action.pose.position.x, grid.cellCenterMeters(cell).x());
      EXPECT_EQ(state->cell, cell);
      EXPECT_EQ(state->required_measurements, (std::vector<uint32_t>{static_cast<uint32_t>(sequence + 1)}));

      // tf: map -> base_link at the cell centre facing the heading (REP-103),
      // the optical frame's z axis (REP-103 optical: z forward) along it too.
      geometry_msgs::TransformStamped t;
      ASSERT_TRUE(waitFor([&] {
        try {
          t = tf_buffer.lookupTransform(params.map_frame, base, ros::Time(0));
          const Eigen::Vector2d centre = grid.cellCenterMeters(cell);
          geometry_msgs::Pose p;
          p.orientation = t.transform.rotation;
          // The same cell may have been sensed just before with another heading.
          return std::abs(t.transform.translation.x - centre.x()) < 1e-9 &&
                 std::abs(t.transform.translation.y - centre.y()) < 1e-9 &&
                 std::abs(std::remainder(unik::node::yawOf(p) - unik::headingYaw(action.heading), 2 * M_PI)) < 1e-9;
        } catch (const tf2::TransformException&) {
          return false;
        }
      }, 5.0)) << "tf of " << base << " not at cell " << cell << " facing " << unik::toString(action.heading);
      // The optical frame hangs off base_link: look it up at the same time.
      const geometry_msgs::TransformStamped cam =
          tf_buffer.lookupTransform(params.map_frame, optical, t.header.stamp);
      const auto& q = cam.transform.rotation;
      // Third column of the rotation matrix: the optical z axis in the map frame.
      const Eigen::Vector3d z_axis(2 * (q.x * q.z + q.w * q.y), 2 * (q.y * q.z - q.w * q.x),
                                   1 - 2 * (q.x * q.x + q.y * q.y));
      const Eigen::Vector2d heading = unik::headingDirection(action.heading);
      EXPECT_NEAR(z_axis.x(), heading.x(), 1e-9);
      EXPECT_NEAR(z_axis.y(), heading.y(), 1e-9);
      EXPECT_NEAR(z_axis.z(), 0.0, 1e-9);
      EXPECT_NEAR(cam.transform.translation.z, params.camera_z_m, 1e-9);
      ++sequence;
      ++checked;
    }
  }
  EXPECT_EQ(checked, 56);  // 20 edge cells x 4 headings, less the 24 looking out of the grid
}

}  // namespace
