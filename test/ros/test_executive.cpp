// executive_node against sim_base_node (rostest executive.test): goals are
// reached, every measurement comes from an arrival (taken standing at the
// action's pose), blocked and rejected cells become unreachable and are never
// chosen again, a failed goal leads to a new decision within a second,
// pause/resume/abort behave as documented, and bad input (tf missing, a
// sensor that never answers, parameters out of range) gives a clear reason
// and no stuck robot. Tests run in file order on one set of nodes.
#include <array>
#include <cmath>
#include <cstdio>
#include <map>
#include <memory>
#include <mutex>
#include <set>
#include <string>
#include <vector>

#include <sys/wait.h>

#include <gtest/gtest.h>
#include <move_base_msgs/MoveBaseActionResult.h>
#include <nav_msgs/OccupancyGrid.h>
#include <ros/ros.h>
#include <std_srvs/Trigger.h>
#include <tf2_ros/buffer.h>
#include <tf2_ros/transform_listener.h>
#include <unik_search/Belief.h>
#include <unik_search/MeasureReply.h>
#include <unik_search/MeasureRequest.h>
#include <unik_search/Measurement.h>
#include <unik_search/MissionState.h>
#include <unik_search/OperatorCommand.h>
#include <unik_search/RobotState.h>
#include <unik_search/SensingAction.h>

#include "ros_test_helpers.hpp"
#include "unik_search/core/grid.hpp"
#include "unik_search/ros/conversions.hpp"

namespace {

using unik_test::waitFor;

const unik::GridGeometry kGrid{6, 6, 5.0};
const std::set<int> kBlocked{8, 14, 21};
const std::set<int> kRejected{27, 28, 33};

struct Observed {
  ros::WallTime at;
  unik_search::SensingAction action;
};

class Robot0 {
 public:
  explicit Robot0(ros::NodeHandle& nh) : tf_(ros::Duration(600.0)), listener_(tf_) {
    action_sub_ = nh.subscribe<unik_search::SensingAction>("/robot_0/action", 100, [this](const auto& msg) {
      actions.push_back({ros::WallTime::now(), *msg});
      unreachable_when_decided.push_back(unreachable_seen);
    });
    measurement_sub_ = nh.subscribe<unik_search::Measurement>(
        "/robot_0/measurements", 100, [this](const auto& msg) { measurements.push_back(*msg); });
    mission_sub_ = nh.subscribe<unik_search::MissionState>("/robot_0/mission_state", 100, [this](const auto& msg) {
      mission = msg;
      for (int c : msg->unreachable_cells) unreachable_seen.insert(c);
    });
    robot_sub_ = nh.subscribe<unik_search::RobotState>("/robot_0/robot_state", 100,
                                                       [this](const auto& msg) { robot = msg; });
    result_sub_ = nh.subscribe<move_base_msgs::MoveBaseActionResult>(
        "/robot_0/move_base/result", 100, [this](const auto& msg) {
          if (msg->status.status == actionlib_msgs::GoalStatus::ABORTED ||
              msg->status.status == actionlib_msgs::GoalStatus::REJECTED) {
            failures.push_back(ros::WallTime::now());
          }
        });
  }

  bool pose(const ros::Time& stamp, double* x, double* y, double* yaw) const {
    try {
      const geometry_msgs::TransformStamped t = tf_.lookupTransform("map", "robot_0/base_link", stamp);
      geometry_msgs::Pose p;
      p.orientation = t.transform.rotation;
      *x = t.transform.translation.x;
      *y = t.transform.translation.y;
      *yaw = unik::node::yawOf(p);
      return true;
    } catch (const tf2::TransformException&) {
      return false;
    }
  }

  std::vector<Observed> actions;
  std::vector<std::set<int>> unreachable_when_decided;
  std::set<int> unreachable_seen;
  std::vector<unik_search::Measurement> measurements;
  std::vector<ros::WallTime> failures;
  unik_search::MissionState::ConstPtr mission;
  unik_search::RobotState::ConstPtr robot;

 private:
  tf2_ros::Buffer tf_;
  tf2_ros::TransformListener listener_;
  ros::Subscriber action_sub_, measurement_sub_, mission_sub_, robot_sub_, result_sub_;
};

// Created by the first test (after rostest_main's ros::init), alive for all.
Robot0& robot0() {
  static ros::NodeHandle nh;
  static Robot0 robot(nh);
  return robot;
}

bool call(const std::string& service, std::string* message) {
  std_srvs::Trigger trigger;
  if (!ros::service::waitForService(service, ros::Duration(10.0))) {
    *message = service + " is not advertised";
    return false;
  }
  if (!ros::service::call(service, trigger)) {
    *message = service + " call failed";
    return false;
  }
  *message = trigger.response.message;
  return trigger.response.success;
}

TEST(Executive, ReachesGoalsAndSensesOnlyOnArrival) {
  Robot0& r = robot0();
  ASSERT_TRUE(waitFor(
      [&] {
        return r.mission && r.mission->measurements >= 20 && r.mission->goals_aborted >= 1 &&
               r.mission->goals_rejected >= 1 && r.failures.size() >= 3;
      },
      200.0))
      << "after " << (r.mission ? r.mission->measurements : 0) << " measurements, "
      << (r.mission ? r.mission->goals_aborted : 0) << " aborted and "
      << (r.mission ? r.mission->goals_rejected : 0) << " rejected goals, " << r.failures.size()
      << " failures seen on move_base/result";
  // Every measurement published has been counted (the reply follows it).
  ASSERT_TRUE(waitFor([&] { return r.measurements.size() == r.mission->measurements; }, 5.0))
      << r.measurements.size() << " measurements on the topic, the executive counts " << r.mission->measurements;
  const unik_search::MissionState m = *r.mission;
  EXPECT_EQ(m.arrivals, m.measurements) << "exactly one measurement per arrival";
  EXPECT_EQ(m.sensing_failures, 0u);
  ASSERT_EQ(m.sensed.size(), m.measurements);
  for (size_t i = 0; i < r.measurements.size(); ++i) {
    const unik_search::Measurement& meas = r.measurements[i];
    EXPECT_EQ(meas.action.cell, m.sensed[i].cell) << "measurement " << i;
    EXPECT_EQ(meas.action.heading, m.sensed[i].heading) << "measurement " << i;
    EXPECT_EQ(kBlocked.count(meas.action.cell) + kRejected.count(meas.action.cell), 0u)
        << "measurement " << i << " sensed from unreachable cell " << meas.action.cell;
    // Taken standing at the action's pose, not on the way there.
    double x = 0, y = 0, yaw = 0;
    ASSERT_TRUE(waitFor([&] { return r.pose(meas.header.stamp, &x, &y, &yaw); }, 2.0)) << "no tf at measurement " << i;
    const Eigen::Vector2d centre = kGrid.cellCenterMeters(meas.action.cell);
    EXPECT_LT(std::hypot(x - centre.x(), y - centre.y()), 1e-6) << "measurement " << i;
    EXPECT_NEAR(std::remainder(yaw - unik::headingYaw(static_cast<unik::Heading>(meas.action.heading)), 2 * M_PI),
                0.0, 1e-3)
        << "measurement " << i;
  }
  // Unreachable cells are exactly cells the base refused.
  EXPECT_FALSE(m.unreachable_cells.empty());
  for (int c : m.unreachable_cells) {
    EXPECT_TRUE(kBlocked.count(c) || kRejected.count(c)) << "cell " << c << " marked unreachable";
  }
  // No decision after a cell was reported unreachable stands in it.
  int checked = 0;
  for (size_t i = 0; i < r.actions.size(); ++i) {
    for (int c : r.unreachable_when_decided[i]) {
      EXPECT_NE(r.actions[i].action.cell, c) << "action " << i << " returns to unreachable cell " << c;
      ++checked;
    }
  }
  EXPECT_GT(checked, 0);
  // Each failed goal (goal_attempts 1) is followed by a new decision within a second.
  size_t next = 0;
  int timed = 0;
  for (const ros::WallTime& failed : r.failures) {
    while (next < r.actions.size() && r.actions[next].at < failed) ++next;
    if (next >= r.actions.size()) break;  // the latest failure's decision may still be on its way
    EXPECT_LT((r.actions[next].at - failed).toSec(), 1.0) << "failure " << timed;
    ++timed;
  }
  EXPECT_GE(timed, 2);
}

TEST(Executive, PauseStopsTheRobotAndResumeContinues) {
  Robot0& r = robot0();
  std::string message;
  ASSERT_TRUE(call("/robot_0/executive/pause", &message)) << message;
  ASSERT_TRUE(waitFor([&] { return r.mission->state == unik_search::MissionState::PAUSED; }, 5.0));
  EXPECT_FALSE(call("/robot_0/executive/pause", &message));
  EXPECT_EQ(message, "already paused");
  // A measurement requested just before the pause may still arrive; then nothing moves.
  waitFor([] { return false; }, 0.5);
  const size_t measured = r.measurements.size();
  double x0, y0, yaw0, x1, y1, yaw1;
  ASSERT_TRUE(r.pose(ros::Time(0), &x0, &y0, &yaw0));
  EXPECT_FALSE(waitFor([&] { return r.measurements.size() > measured; }, 1.5)) << "measured while paused";
  ASSERT_TRUE(r.pose(ros::Time(0), &x1, &y1, &yaw1));
  EXPECT_LT(std::hypot(x1 - x0, y1 - y0), 1e-9) << "the base moved while paused";
  EXPECT_EQ(r.mission->state, unik_search::MissionState::PAUSED);
  EXPECT_EQ(r.mission->reason, "paused by the operator");

  ASSERT_TRUE(call("/robot_0/executive/resume", &message)) << message;
  EXPECT_FALSE(call("/robot_0/executive/resume", &message));
  EXPECT_TRUE(waitFor([&] { return r.measurements.size() >= measured + 3; }, 30.0)) << "no progress after resume";
  EXPECT_NE(r.mission->state, unik_search::MissionState::PAUSED);
}

// The operator's commands as lcm_bridge_node hands them over
// (operator_commands): the planner never again chooses an action standing
// in a no-go cell after the one under way; a pause for this robot stops it
// within the action under way (at most one measurement after the command),
// a pause for another robot changes nothing, and resume continues.
TEST(Executive, OperatorCommandsPauseResumeAndNoGo) {
  Robot0& r = robot0();
  static ros::NodeHandle nh;
  ros::Publisher commands = nh.advertise<unik_search::OperatorCommand>("/robot_0/operator_commands", 10);
  ASSERT_TRUE(waitFor([&] { return commands.getNumSubscribers() >= 2; }, 10.0)) << "executive and planner";
  int64_t sequence = 100;
  auto send = [&](uint8_t kind, int robot, std::vector<int> cells) {
    unik_search::OperatorCommand c;
    c.header.stamp = ros::Time::now();
    c.command = kind;
    c.sequence = ++sequence;
    c.robot_id = robot;
    c.cells = std::move(cells);
    commands.publish(c);
  };
  // The first and last columns and the bottom row: 16 of the 36 cells.
  std::set<int> no_go;
  for (int i = 0; i < 6; ++i) no_go.insert({i, 6 * i, 6 * i + 5});
  const size_t actions_before = r.actions.size();
  send(unik_search::OperatorCommand::NOGO_ADD, unik_search::OperatorCommand::ALL_ROBOTS,
       std::vector<int>(no_go.begin(), no_go.end()));
  ASSERT_TRUE(waitFor([&] { return r.actions.size() >= actions_before + 8; }, 60.0)) << "no progress";
  // The action decided before the command arrived may stand in one; none after.
  for (size_t i = actions_before + 1; i < r.actions.size(); ++i) {
    EXPECT_EQ(no_go.count(r.actions[i].action.cell), 0u) << "action " << i << " stands in no-go cell "
                                                        << r.actions[i].action.cell;
  }
  const size_t measured_at_nogo = r.measurements.size();

  send(unik_search::OperatorCommand::PAUSE, 1, {});  // another robot: ignored
  EXPECT_FALSE(waitFor([&] { return r.mission->state == unik_search::MissionState::PAUSED; }, 1.0));
  const size_t measured_before_pause = r.measurements.size();
  send(unik_search::OperatorCommand::PAUSE, 0, {});
  ASSERT_TRUE(waitFor([&] { return r.mission->state == unik_search::MissionState::PAUSED; }, 5.0));
  EXPECT_EQ(r.mission->reason, "paused by the operator");
  waitFor([] { return false; }, 1.5);
  EXPECT_LE(r.measurements.size(), measured_before_pause + 1) << "more than the action under way after pause";
  const size_t paused_count = r.measurements.size();
  EXPECT_FALSE(waitFor([&] { return r.measurements.size() > paused_count; }, 1.5)) << "measured while paused";

  send(unik_search::OperatorCommand::RESUME, unik_search::OperatorCommand::ALL_ROBOTS, {});
  EXPECT_TRUE(waitFor([&] { return r.measurements.size() >= paused_count + 3; }, 30.0)) << "no progress after resume";
  EXPECT_NE(r.mission->state, unik_search::MissionState::PAUSED);
  // No measurement after the no-go command was taken standing in a no-go cell
  // (the first may belong to the action under way when it came).
  for (size_t i = measured_at_nogo; i < r.measurements.size(); ++i) {
    EXPECT_EQ(no_go.count(r.measurements[i].action.cell), 0u) << "measurement " << i;
  }
  send(unik_search::OperatorCommand::NOGO_CLEAR, unik_search::OperatorCommand::ALL_ROBOTS, {});
}

TEST(Executive, AbortStopsTheMissionForGood) {
  Robot0& r = robot0();
  std::string message;
  ASSERT_TRUE(call("/robot_0/executive/abort", &message)) << message;
  ASSERT_TRUE(waitFor([&] { return r.mission->state == unik_search::MissionState::FAILED; }, 5.0));
  EXPECT_EQ(r.mission->reason, "aborted by the operator");
  ASSERT_TRUE(waitFor([&] { return r.robot && r.robot->state == unik_search::RobotState::DONE; }, 5.0));
  waitFor([] { return false; }, 0.3);  // the cancel reaches the base
  const size_t actions = r.actions.size();
  double x0, y0, yaw0, x1, y1, yaw1;
  ASSERT_TRUE(r.pose(ros::Time(0), &x0, &y0, &yaw0));
  EXPECT_FALSE(waitFor([&] { return r.actions.size() > actions; }, 1.5)) << "the planner decided after abort";
  ASSERT_TRUE(r.pose(ros::Time(0), &x1, &y1, &yaw1));
  EXPECT_LT(std::hypot(x1 - x0, y1 - y0), 1e-9) << "the base moved after abort";
  EXPECT_FALSE(call("/robot_0/executive/resume", &message));
  EXPECT_NE(message.find("failed"), std::string::npos) << message;
}

TEST(Executive, MissingTfIsReportedAndNoGoalIsSent) {
  ros::NodeHandle nh;
  unik_search::MissionState::ConstPtr mission;
  ros::Subscriber sub = nh.subscribe<unik_search::MissionState>(
      "/robot_1/mission_state", 10, [&](const auto& msg) { mission = msg; });
  ASSERT_TRUE(waitFor([&] { return mission != nullptr; }, 10.0));
  EXPECT_NE(mission->reason.find("tf map -> robot_1/no_such_frame"), std::string::npos) << mission->reason;
  EXPECT_EQ(mission->goals_sent, 0u);
  EXPECT_EQ(mission->state, unik_search::MissionState::IDLE);
}

TEST(Executive, SensorThatNeverAnswersFailsWithAReasonAndTheRobotGoesOn) {
  ros::NodeHandle nh;
  unik_search::MissionState::ConstPtr mission;
  int requests = 0;
  int timeouts = 0;
  ros::Subscriber sub = nh.subscribe<unik_search::MissionState>("/robot_2/mission_state", 10, [&](const auto& msg) {
    mission = msg;
    if (msg->reason.find("no measurement within the sensing timeout") != std::string::npos) ++timeouts;
  });
  // Listens like a detector and never answers.
  ros::Subscriber silent = nh.subscribe<unik_search::MeasureRequest>(
      "/robot_2/measure_request", 10, [&](const auto&) { ++requests; });
  ASSERT_TRUE(waitFor([&] { return mission && silent.getNumPublishers() > 0; }, 10.0));
  // Before this test listened, requests failed at once ("no sensor subscribes").
  const uint32_t before = mission->sensing_failures;
  ASSERT_TRUE(waitFor([&] { return mission->sensing_failures >= before + 3; }, 60.0)) << mission->reason;
  EXPECT_EQ(mission->measurements, 0u);
  EXPECT_GE(requests, 3);
  EXPECT_EQ(mission->arrivals, mission->sensing_failures + (mission->state == unik_search::MissionState::SENSING));
  EXPECT_NE(mission->state, unik_search::MissionState::FAILED) << mission->reason;
  EXPECT_TRUE(mission->unreachable_cells.empty()) << "a sensing failure does not make a cell unreachable";
  EXPECT_GE(timeouts, 1) << "the failure's reason names the timeout";
}

// A cell blocked only by the navigation map (nav_msgs/OccupancyGrid on
// robot_3/map, 2 m cells from (1, 0) m, its own resolution and origin):
// the goal into it is aborted and the cell marked unreachable; a free
// neighbour is reached and sensed; maps in another frame or with bad values
// are ignored.
TEST(Executive, ACellTheOccupancyGridBlocksIsAbortedAndMarkedUnreachable) {
  ros::NodeHandle nh;
  unik_search::MissionState::ConstPtr mission;
  std::vector<std::string> aborted;
  ros::Subscriber mission_sub = nh.subscribe<unik_search::MissionState>(
      "/robot_3/mission_state", 10, [&](const auto& msg) { mission = msg; });
  ros::Subscriber result_sub = nh.subscribe<move_base_msgs::MoveBaseActionResult>(
      "/robot_3/move_base/result", 10, [&](const auto& msg) {
        if (msg->status.status == actionlib_msgs::GoalStatus::ABORTED) aborted.push_back(msg->status.text);
      });
  ros::Publisher map_pub = nh.advertise<nav_msgs::OccupancyGrid>("/robot_3/map", 1, true);
  ros::Publisher action_pub = nh.advertise<unik_search::SensingAction>("/robot_3/action", 10);
  ASSERT_TRUE(unik_test::waitForSubscribers(map_pub, 1, 10.0)) << "sim base on /robot_3/map";
  ASSERT_TRUE(unik_test::waitForSubscribers(action_pub, 1, 10.0)) << "executive on /robot_3/action";
  nav_msgs::OccupancyGrid map;
  map.header.frame_id = "map";
  map.info.resolution = 2.0f;
  map.info.width = 12;
  map.info.height = 10;
  map.info.origin = unik::node::planarPose(1.0, 0.0, 0.0);
  map.data.assign(120, 0);
  map.data[6 * 12 + 7] = 100;  // x [15, 17), y [12, 14) m: inside cell 15 = (3, 2) only
  map.data[0] = -1;            // unknown: not blocking by default (cell 0, where the base starts)
  map_pub.publish(map);
  ASSERT_TRUE(waitFor([&] { return mission && mission->state == unik_search::MissionState::IDLE; }, 10.0))
      << (mission ? mission->reason : "no mission_state");
  waitFor([] { return false; }, 0.5);  // the map reaches the base before the goals
  auto send = [&](int cell) {
    unik_search::SensingAction a;
    ASSERT_TRUE(unik::node::toMessage(unik::SensingAction{cell, unik::Heading::kEast}, kGrid, &a));
    action_pub.publish(a);
  };
  send(14);  // (2, 2): free, its east edge touches the occupied map cell
  ASSERT_TRUE(waitFor([&] { return mission->measurements >= 1 && mission->state == unik_search::MissionState::IDLE; },
                      20.0))
      << mission->reason;
  EXPECT_TRUE(mission->unreachable_cells.empty());
  send(15);
  ASSERT_TRUE(waitFor([&] { return !mission->unreachable_cells.empty(); }, 20.0)) << mission->reason;
  EXPECT_EQ(std::vector<int>(mission->unreachable_cells.begin(), mission->unreachable_cells.end()),
            std::vector<int>{15});
  EXPECT_EQ(mission->measurements, 1u) << "nothing sensed from the blocked cell";
  ASSERT_FALSE(aborted.empty());
  EXPECT_NE(aborted.back().find("no path to cell 15: it is blocked in the map"), std::string::npos) << aborted.back();
  // Maps the base must refuse (another frame; values outside -1..100) change
  // nothing: cell 21, which both would block, is still reached and sensed.
  nav_msgs::OccupancyGrid other_frame = map;
  other_frame.header.frame_id = "odom";
  other_frame.data.assign(120, 100);
  map_pub.publish(other_frame);
  waitFor([] { return false; }, 0.5);  // the base's map queue holds one message
  nav_msgs::OccupancyGrid bad_values = map;
  bad_values.data.assign(120, 101);
  map_pub.publish(bad_values);
  waitFor([] { return false; }, 0.5);
  const size_t aborts = aborted.size();
  send(21);
  ASSERT_TRUE(waitFor([&] { return mission->measurements >= 2 && mission->state == unik_search::MissionState::IDLE; },
                      20.0))
      << mission->reason;
  EXPECT_EQ(aborted.size(), aborts) << aborted.back();
}

// The simulated sensor measures from the pose tf gave when the request came,
// like a camera frame taken then: a goal that starts while the measurement
// is being made (sensing takes 1 s) changes neither its action nor its stamp.
TEST(Executive, TheSimulatedSensorMeasuresAtThePoseOfTheRequest) {
  ros::NodeHandle nh;
  tf2_ros::Buffer tf(ros::Duration(60.0));
  tf2_ros::TransformListener listener(tf);
  unik_search::MissionState::ConstPtr mission;
  unik_search::MeasureReply::ConstPtr reply;
  std::vector<unik_search::Measurement> measurements;
  ros::Subscriber mission_sub = nh.subscribe<unik_search::MissionState>(
      "/robot_3/mission_state", 10, [&](const auto& msg) { mission = msg; });
  ros::Subscriber reply_sub = nh.subscribe<unik_search::MeasureReply>("/robot_3/measure_reply", 10, [&](const auto& msg) {
    if (msg->request_id == 9999) reply = msg;
  });
  ros::Subscriber measurement_sub = nh.subscribe<unik_search::Measurement>(
      "/robot_3/measurements", 10, [&](const auto& msg) { measurements.push_back(*msg); });
  ros::Publisher request_pub = nh.advertise<unik_search::MeasureRequest>("/robot_3/measure_request", 10);
  ros::Publisher action_pub = nh.advertise<unik_search::SensingAction>("/robot_3/action", 10);
  ASSERT_TRUE(unik_test::waitForSubscribers(request_pub, 1, 10.0));
  ASSERT_TRUE(unik_test::waitForSubscribers(action_pub, 1, 10.0));
  ASSERT_TRUE(waitFor([&] { return mission && mission->state == unik_search::MissionState::IDLE; }, 10.0));
  ASSERT_TRUE(waitFor([&] { return measurement_sub.getNumPublishers() > 0 && reply_sub.getNumPublishers() > 0; }, 10.0));
  const unik::SensingAction here{21, unik::Heading::kEast};  // where the previous test left the base
  unik_search::SensingAction here_msg;
  ASSERT_TRUE(unik::node::toMessage(here, kGrid, &here_msg));
  request_pub.publish(unik_test::measureRequest(0, 9999, here_msg, 0.5, 0.2, 5.0));
  unik_search::SensingAction away;
  ASSERT_TRUE(unik::node::toMessage(unik::SensingAction{20, unik::Heading::kNorth}, kGrid, &away));
  action_pub.publish(away);
  const ros::Time asked = ros::Time::now();
  ASSERT_TRUE(waitFor([&] { return reply != nullptr; }, 5.0));
  EXPECT_TRUE(reply->success) << reply->reason;
  const Eigen::Vector2d centre = kGrid.cellCenterMeters(here.cell);
  const geometry_msgs::TransformStamped now_tf = tf.lookupTransform("map", "robot_3/base_link", ros::Time(0));
  EXPECT_GT(std::hypot(now_tf.transform.translation.x - centre.x(), now_tf.transform.translation.y - centre.y()), 1.0)
      << "the base left while the measurement was made";
  ASSERT_FALSE(measurements.empty());
  const unik_search::Measurement& m = measurements.back();
  EXPECT_EQ(m.sequence, reply->sequence);
  EXPECT_EQ(m.action.cell, here.cell);
  EXPECT_EQ(m.action.heading, static_cast<uint8_t>(here.heading));
  EXPECT_LE(m.header.stamp, asked) << "stamped at the capture, not when the measurement went out";
  const geometry_msgs::TransformStamped then = tf.lookupTransform("map", "robot_3/base_link", m.header.stamp);
  EXPECT_LT(std::hypot(then.transform.translation.x - centre.x(), then.transform.translation.y - centre.y()), 1e-6);
}

std::string runNode(const std::string& command, int* exit_code) {
  std::string output;
  FILE* pipe = popen((command + " 2>&1").c_str(), "r");
  if (!pipe) return "popen failed";
  std::array<char, 512> buffer{};
  while (fgets(buffer.data(), buffer.size(), pipe)) output += buffer.data();
  const int status = pclose(pipe);
  *exit_code = WIFEXITED(status) ? WEXITSTATUS(status) : -1;
  return output;
}

// Issue 18: robot_3's executive (stop_at_declaration, the default) holds in
// DECLARED on its belief's first declaration, robot_state DONE; the
// operator's resume searches on, and a repeated declaration changes nothing.
// Runs after robot_3's other tests (gtest keeps the file's order).
TEST(Executive, ADeclaredBeliefStopsTheMissionUntilTheOperatorResumes) {
  ros::NodeHandle nh;
  unik_search::MissionState::ConstPtr mission;
  unik_search::RobotState::ConstPtr robot;
  ros::Subscriber mission_sub = nh.subscribe<unik_search::MissionState>(
      "/robot_3/mission_state", 10, [&](const auto& msg) { mission = msg; });
  ros::Subscriber robot_sub = nh.subscribe<unik_search::RobotState>(
      "/robot_3/robot_state", 10, [&](const auto& msg) { robot = msg; });
  ros::Publisher belief_pub = nh.advertise<unik_search::Belief>("/robot_3/belief", 10);
  ASSERT_TRUE(unik_test::waitForSubscribers(belief_pub, 1, 10.0)) << "executive on /robot_3/belief";
  ASSERT_TRUE(waitFor([&] { return mission && mission->state != unik_search::MissionState::DECLARED; }, 10.0));
  unik_search::Belief belief;
  belief.robot_id = 0;
  belief.probability_done = 0.97;
  belief.declared = false;
  belief_pub.publish(belief);  // not declared: nothing happens
  EXPECT_FALSE(waitFor([&] { return mission->state == unik_search::MissionState::DECLARED; }, 1.0));
  belief.declared = true;
  belief.measurements_at_declaration = 12;
  belief_pub.publish(belief);
  ASSERT_TRUE(waitFor([&] { return mission->state == unik_search::MissionState::DECLARED; }, 10.0))
      << mission->state_name << ": " << mission->reason;
  EXPECT_EQ(mission->state_name, "declared");
  ASSERT_TRUE(waitFor([&] { return robot && robot->state == unik_search::RobotState::DONE; }, 5.0));
  std::string message;
  EXPECT_FALSE(call("/robot_3/executive/pause", &message));
  EXPECT_NE(message.find("declared complete"), std::string::npos) << message;
  ASSERT_TRUE(call("/robot_3/executive/resume", &message)) << message;
  ASSERT_TRUE(waitFor([&] { return mission->state == unik_search::MissionState::IDLE; }, 10.0)) << mission->state_name;
  belief_pub.publish(belief);  // the operator overrode the rule
  EXPECT_FALSE(waitFor([&] { return mission->state == unik_search::MissionState::DECLARED; }, 1.5));
}

TEST(Executive, ParametersOutOfRangeStopTheNodesNamingTheParameter) {
  const std::string dir = UNIK_NODE_DIR;
  const std::vector<std::array<std::string, 3>> cases = {
      {"executive_node", "_robot_id:=0 _executive/goal_attempts:=0", "executive/goal_attempts"},
      {"executive_node", "_robot_id:=0 _executive/yaw_tolerance_deg:=-5.0", "executive/yaw_tolerance_deg"},
      {"executive_node", "_robot_id:=3 _team_size:=2", "robot_id"},
      {"sim_base_node", "_robot_id:=0 _base/abort_probability:=1.5", "base/abort_probability"},
      {"sim_base_node", "_robot_id:=0 _base/blocked_cells:=4,x", "base/blocked_cells"},
      {"sim_base_node", "_robot_id:=0 _base/blocked_cells:=400", "off the 16x16 grid"},
      {"sim_base_node", "_robot_id:=0 _base/map/occupied_threshold:=0", "base/map/occupied_threshold"},
  };
  int index = 0;
  for (const auto& [node, args, expected] : cases) {
    int code = 0;
    const std::string output =
        runNode(dir + "/" + node + " __name:=bad_params_" + std::to_string(index++) + " " + args, &code);
    EXPECT_EQ(code, 2) << node << " " << args << ":\n" << output;
    EXPECT_NE(output.find(expected), std::string::npos) << node << " " << args << ":\n" << output;
  }
}

}  // namespace

