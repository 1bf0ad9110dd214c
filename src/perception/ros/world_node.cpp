#include "unik_search/perception/ros/world_node.hpp"

#include <algorithm>
#include <cmath>
#include <limits>

#include <geometry_msgs/TransformStamped.h>
#include <unik_search/GroundTruth.h>
#include <unik_search/Measurement.h>
#include <unik_search/RobotState.h>
#include <visualization_msgs/MarkerArray.h>

#include "unik_search/perception/ros/camera_world.hpp"
#include "unik_search/ros/conversions.hpp"
#include "unik_search/ros/markers.hpp"
#include "unik_search/ros/node_util.hpp"

namespace unik::node {

namespace {

SimWorldParams simParams(const WorldParams& p) {
  SimWorldParams s;
  s.agents = p.agents;
  s.seed = static_cast<uint64_t>(p.seed);
  s.speed_mps = p.speed_mps;
  s.sensing_duration_s = p.sensing_duration_s;
  s.max_measurements = p.max_measurements;
  s.only_robot = p.robot_id;
  return s;
}

constexpr int kActionKey = 0;        // rate-limiter keys (+ robot id)
constexpr int kStallKey = 100000;
constexpr int kBeliefGridKey = 100001;

}  // namespace

WorldNode::WorldNode(ros::NodeHandle& private_nh)
    : private_nh_(private_nh),
      params_(loadNodeParams(private_nh, loadWorldParams, worldGroups())),
      sim_(SimWorld::worldFromSeed(params_.grid, params_.targets, static_cast<uint64_t>(params_.seed)),
           params_.sensor, simParams(params_)),
      boot_epoch_(ros::WallTime::now().toNSec() / 1000),
      limiter_(params_.warn_period_s) {
  if (sim_.actions().feasibleIds().empty()) {
    throw ParamError("grid/width and grid/height leave no feasible sensing action");
  }
  measurement_pubs_.resize(params_.agents);
  state_pubs_.resize(params_.agents);
  action_subs_.resize(params_.agents);
  for (int j = 0; j < params_.agents; ++j) {
    if (!sim_.serves(j)) continue;
    const std::string ns = robotNamespace(j) + "/";
    if (params_.sensor_mode != "camera") {  // in camera mode the robots' detectors publish them
      measurement_pubs_[j] = advertise<unik_search::Measurement>(nh_, {ns + params_.measurements.topic,
                                                                       params_.measurements.queue_size,
                                                                       params_.measurements.latch});
    }
    state_pubs_[j] = advertise<unik_search::RobotState>(nh_, {ns + params_.robot_state.topic,
                                                              params_.robot_state.queue_size,
                                                              params_.robot_state.latch});
    action_subs_[j] = nh_.subscribe<unik_search::SensingAction>(
        ns + params_.action.topic, static_cast<uint32_t>(params_.action.queue_size),
        [this, j](const unik_search::SensingAction::ConstPtr& msg) { onAction(j, msg); },
        ros::VoidConstPtr(), ros::TransportHints().tcpNoDelay());
  }
  if (params_.lockstep) {
    std::vector<std::string> topics;
    if (params_.wait_for_robot_beliefs) {
      for (int j = 0; j < params_.agents; ++j) {
        if (sim_.serves(j)) topics.push_back(robotNamespace(j) + "/" + params_.belief.topic);
      }
    }
    topics.insert(topics.end(), params_.extra_belief_topics.begin(), params_.extra_belief_topics.end());
    beliefs_.resize(topics.size());
    for (size_t i = 0; i < topics.size(); ++i) {
      beliefs_[i].topic = nh_.resolveName(topics[i]);
      beliefs_[i].subscriber = nh_.subscribe<unik_search::Belief>(
          topics[i], static_cast<uint32_t>(params_.belief.queue_size),
          [this, i](const unik_search::Belief::ConstPtr& msg) { onBelief(i, msg); }, ros::VoidConstPtr(),
          ros::TransportHints().tcpNoDelay());
    }
  }
  ground_truth_pub_ = advertise<unik_search::GroundTruth>(nh_, params_.ground_truth);
  ground_truth_markers_pub_ = advertise<visualization_msgs::MarkerArray>(nh_, params_.ground_truth_markers);
  robot_markers_pub_ = advertise<visualization_msgs::MarkerArray>(nh_, params_.robot_markers);
  if (params_.sensor_mode == "camera") {
    std::vector<std::string> namespaces;
    for (int j = 0; j < params_.agents; ++j) namespaces.push_back(robotNamespace(j));
    camera_ = std::make_unique<CameraWorld>(nh_, private_nh_, params_, namespaces);
  }

  publishGroundTruth();
  publishStaticTransforms();
  for (int j = 0; j < params_.agents; ++j) {
    if (sim_.serves(j)) publishState(j);
  }
  publishTransforms();

  start_at_ = ros::WallTime::now() + ros::WallDuration(params_.start_delay_s);
  step_timer_ = nh_.createWallTimer(ros::WallDuration(params_.time_scale > 0.0 ? 0.01 : 0.05),
                                    [this](const ros::WallTimerEvent&) { step(); });
  tf_timer_ = nh_.createWallTimer(ros::WallDuration(1.0 / params_.tf_rate_hz),
                                  [this](const ros::WallTimerEvent&) { publishTransforms(); });
  if (params_.marker_rate_hz > 0.0) {
    marker_timer_ = nh_.createWallTimer(ros::WallDuration(1.0 / params_.marker_rate_hz),
                                        [this](const ros::WallTimerEvent&) { publishRobotMarkers(); });
  }
  std::string targets;
  for (int t : sim_.world().targets) targets += (targets.empty() ? "" : " ") + std::to_string(t);
  ROS_INFO("world: %dx%d cells of %.3g m, %d robots, seed %d, targets at cells [%s], %s, time scale %g%s, "
           "%s sensor",
           params_.grid.width, params_.grid.height, params_.grid.cell_size_m, params_.agents,
           params_.seed, targets.c_str(), params_.lockstep ? "lockstep" : "free-running",
           params_.time_scale, params_.time_scale > 0.0 ? "" : " (as fast as possible)", params_.sensor_mode.c_str());
  if (params_.robot_id >= 0) ROS_INFO("world: simulating only %s", robotNamespace(params_.robot_id).c_str());
}

WorldNode::~WorldNode() = default;

std::string WorldNode::robotNamespace(int robot) const {
  return params_.robot_prefix + std::to_string(robot);
}

std::string WorldNode::robotFrame(int robot, const std::string& frame) const {
  return robotNamespace(robot) + "/" + frame;
}

void WorldNode::onAction(int robot, const unik_search::SensingAction::ConstPtr& msg) {
  unik::SensingAction action;
  fromMessage(*msg, &action);
  const std::string error = sim_.command(robot, action, sim_time_s_);
  uint64_t suppressed = 0;
  if (!error.empty()) {
    if (limiter_.allow(kActionKey + robot, ros::WallTime::now().toSec(), &suppressed)) {
      ROS_WARN("%s: ignored action (cell %d, heading %d): %s [%lu suppressed]",
               robotNamespace(robot).c_str(), msg->cell, static_cast<int>(msg->heading), error.c_str(),
               static_cast<unsigned long>(suppressed));
    }
    return;
  }
  publishState(robot);
  step();
}

void WorldNode::onBelief(size_t index, const unik_search::Belief::ConstPtr& msg) {
  if (msg->grid.width != params_.grid.width || msg->grid.height != params_.grid.height) {
    uint64_t suppressed = 0;
    if (limiter_.allow(kBeliefGridKey, ros::WallTime::now().toSec(), &suppressed)) {
      ROS_ERROR("%s is a belief over %dx%d cells but the world has %dx%d: the robots' grid "
                "parameters differ from the world's",
                beliefs_[index].topic.c_str(), msg->grid.width, msg->grid.height, params_.grid.width,
                params_.grid.height);
    }
  }
  // Serving one robot, lockstep waits only for that robot's own measurements
  // (its teammates' arrive whenever the network delivers them).
  if (params_.robot_id < 0) {
    beliefs_[index].integrated = msg->measurements_integrated;
  } else if (static_cast<size_t>(params_.robot_id) < msg->measurements_per_robot.size()) {
    beliefs_[index].integrated = msg->measurements_per_robot[static_cast<size_t>(params_.robot_id)];
  }
  step();
}

bool WorldNode::mayProceed(std::string* waiting_for) const {
  if (camera_ && !camera_->ready(waiting_for)) return false;
  if (params_.lockstep || params_.time_scale <= 0.0) {
    for (int j = 0; j < params_.agents; ++j) {
      if (sim_.serves(j) && sim_.robots()[j].phase == RobotPhase::kIdle) {
        *waiting_for = robotNamespace(j) + "'s next action on " + action_subs_[j].getTopic();
        return false;
      }
    }
  }
  if (params_.lockstep) {
    const int64_t taken = sim_.measurementsTaken();
    for (const WatchedBelief& b : beliefs_) {
      if (b.integrated < taken) {
        *waiting_for = b.topic + " to hold " + std::to_string(taken) + " measurements (" +
                       (b.integrated < 0 ? std::string("no belief received yet")
                                         : "has " + std::to_string(b.integrated)) +
                       ")";
        return false;
      }
    }
  }
  return true;
}

void WorldNode::step() {
  const ros::WallTime now = ros::WallTime::now();
  if (!started_) {
    if (now < start_at_) return;
    started_ = true;
    last_wall_ = now;
  }
  double target = sim_time_s_;
  if (params_.time_scale > 0.0) target += (now - last_wall_).toSec() * params_.time_scale;
  last_wall_ = now;
  std::string waiting_for;
  bool blocked = false;
  while (!sim_.budgetSpent()) {
    if (!mayProceed(&waiting_for)) {
      blocked = true;
      break;
    }
    const int next = sim_.nextRobot();
    if (next < 0) break;
    const double t = sim_.nextTime();
    if (params_.time_scale > 0.0 && t > target) break;
    sim_time_s_ = std::max(sim_time_s_, t);
    completeNextEvent();
  }
  if (params_.time_scale > 0.0) {
    // A blocked event holds the clock at its time.
    const double hold = blocked ? std::min(target, sim_.nextTime()) : target;
    sim_time_s_ = std::max(sim_time_s_, hold);
  }
  if (!blocked) {
    stalled_ = false;
    return;
  }
  if (!stalled_) {
    stalled_ = true;
    stalled_since_ = now;
    last_resend_ = now;
    return;
  }
  if (params_.lockstep && last_robot_ >= 0 && (now - last_resend_).toSec() >= params_.resend_period_s) {
    // In lockstep only the latest measurement can be missing anywhere.
    bool missing = false;
    for (const WatchedBelief& b : beliefs_) missing = missing || b.integrated < sim_.measurementsTaken();
    if (missing) {
      if (camera_) {
        camera_->resendLast();  // the robot's detector makes or repeats its measurement
      } else {
        measurement_pubs_[last_robot_].publish(last_measurement_);
      }
      last_resend_ = now;
      ++resends_;
      ROS_DEBUG("resent %s's measurement %lu (%lu resends so far)", robotNamespace(last_robot_).c_str(),
                static_cast<unsigned long>(last_measurement_.sequence), static_cast<unsigned long>(resends_));
    }
  }
  if ((now - stalled_since_).toSec() >= params_.stall_warning_s) {
    uint64_t suppressed = 0;
    if (limiter_.allow(kStallKey, now.toSec(), &suppressed)) {
      ROS_WARN("the simulation has waited %.0f s for %s", (now - stalled_since_).toSec(), waiting_for.c_str());
    }
  }
}

void WorldNode::completeNextEvent() {
  const int robot = sim_.nextRobot();
  const unik::Measurement m = sim_.completeNext();
  unik_search::Measurement msg;
  toMessage(m, params_.grid, &msg);
  msg.boot_epoch = boot_epoch_;
  msg.header.stamp = ros::Time::now();
  msg.header.frame_id = robotFrame(robot, params_.camera_optical_frame);
  if (camera_) {
    // The detector looks the camera up on tf at the frame's stamp: send the
    // pose at the action cell with that stamp first.
    publishTransforms(msg.header.stamp);
    camera_->publishFrame(robot, sim_.poseAt(robot, sim_time_s_), sim_.world().targets, msg.header.stamp,
                          msg.header.frame_id);
  } else {
    measurement_pubs_[robot].publish(msg);
  }
  last_robot_ = robot;
  last_measurement_ = msg;
  last_resend_ = ros::WallTime::now();  // a new measurement (or frame) restarts the resend clock
  if (sim_.budgetSpent()) {
    for (int j = 0; j < params_.agents; ++j) {
      if (sim_.serves(j)) publishState(j);
    }
    ROS_INFO("the team's budget of %d measurements is spent", params_.max_measurements);
  } else {
    publishState(robot);
  }
}

void WorldNode::publishState(int robot) {
  const SimRobot& r = sim_.robots()[robot];
  unik_search::RobotState msg;
  msg.header.stamp = ros::Time::now();
  msg.header.frame_id = params_.map_frame;
  msg.robot_id = robot;
  switch (r.phase) {
    case RobotPhase::kIdle: msg.state = unik_search::RobotState::IDLE; break;
    case RobotPhase::kMoving: msg.state = unik_search::RobotState::MOVING; break;
    case RobotPhase::kDone: msg.state = unik_search::RobotState::DONE; break;
  }
  msg.cell = r.cell;
  const Pose2D pose = sim_.poseAt(robot, sim_time_s_);
  msg.pose = planarPose(pose.x_m, pose.y_m, pose.yaw_rad);
  msg.actions_completed = r.actions_completed;
  if (params_.lockstep) {
    msg.required_measurements = sim_.measurementsPerRobot();
  } else {
    // Free-running: the next decision must at least include this robot's own last measurement.
    msg.required_measurements.assign(static_cast<size_t>(params_.agents), 0);
    msg.required_measurements[robot] = sim_.measurementsPerRobot()[robot];
  }
  state_pubs_[robot].publish(msg);
}

void WorldNode::publishTransforms(ros::Time stamp) {
  std::vector<geometry_msgs::TransformStamped> transforms;
  if (stamp.isZero()) stamp = ros::Time::now();
  for (int j = 0; j < params_.agents; ++j) {
    if (!sim_.serves(j)) continue;
    const Pose2D pose = sim_.poseAt(j, sim_time_s_);
    geometry_msgs::TransformStamped t;
    t.header.stamp = stamp;
    t.header.frame_id = params_.map_frame;
    t.child_frame_id = robotFrame(j, params_.base_frame);
    const geometry_msgs::Pose p = planarPose(pose.x_m, pose.y_m, pose.yaw_rad);
    t.transform.translation.x = p.position.x;
    t.transform.translation.y = p.position.y;
    t.transform.translation.z = 0.0;
    t.transform.rotation = p.orientation;
    transforms.push_back(t);
  }
  tf_.sendTransform(transforms);
}

void WorldNode::publishStaticTransforms() {
  std::vector<geometry_msgs::TransformStamped> transforms;
  const ros::Time stamp = ros::Time::now();
  for (int j = 0; j < params_.agents; ++j) {
    if (!sim_.serves(j)) continue;
    for (const geometry_msgs::TransformStamped& t :
         cameraMountTransforms(stamp, robotFrame(j, params_.base_frame), robotFrame(j, params_.camera_frame),
                               robotFrame(j, params_.camera_optical_frame), params_.camera_x_m, params_.camera_z_m)) {
      transforms.push_back(t);
    }
  }
  static_tf_.sendTransform(transforms);
}

void WorldNode::publishGroundTruth() {
  unik_search::GroundTruth truth;
  toMessage(sim_.world(), sim_.startCellList(), &truth);
  truth.header.stamp = ros::Time::now();
  truth.header.frame_id = params_.map_frame;
  ground_truth_pub_.publish(truth);

  const unik::GridGeometry& grid = params_.grid;
  const double cell = grid.cell_size_m;
  visualization_msgs::MarkerArray markers;
  visualization_msgs::Marker targets = marker(truth.header, "targets", 0, visualization_msgs::Marker::SPHERE_LIST);
  targets.scale.x = targets.scale.y = targets.scale.z = 0.5 * cell;
  targets.color = color(0.85, 0.1, 0.1, 1.0);
  for (int t : sim_.world().targets) targets.points.push_back(point(grid.cellCenterMeters(t), 0.25 * cell));
  markers.markers.push_back(targets);

  markers.markers.push_back(gridLinesMarker(grid, truth.header));
  ground_truth_markers_pub_.publish(markers);
}

void WorldNode::publishRobotMarkers() {
  if (robot_markers_pub_.getNumSubscribers() == 0) return;
  const unik::GridGeometry& grid = params_.grid;
  const double cell = grid.cell_size_m;
  visualization_msgs::MarkerArray markers;
  std_msgs::Header header;
  header.stamp = ros::Time::now();
  header.frame_id = params_.map_frame;
  for (int j = 0; j < params_.agents; ++j) {
    if (!sim_.serves(j)) continue;
    const SimRobot& r = sim_.robots()[j];
    const Pose2D pose = sim_.poseAt(j, sim_time_s_);
    visualization_msgs::Marker robot = marker(header, "robots", j, visualization_msgs::Marker::ARROW);
    robot.pose = planarPose(pose.x_m, pose.y_m, pose.yaw_rad);
    robot.scale.x = 0.8 * cell;
    robot.scale.y = robot.scale.z = 0.25 * cell;
    robot.color = robotColor(j, 1.0);
    markers.markers.push_back(robot);

    visualization_msgs::Marker path = marker(header, "paths", j, visualization_msgs::Marker::LINE_STRIP);
    path.scale.x = 0.05 * cell;
    path.color = robotColor(j, 0.8);
    for (int c : r.path) path.points.push_back(point(grid.cellCenterMeters(c), 0.05 * cell));
    if (path.points.size() == 1) path.points.push_back(path.points.front());
    markers.markers.push_back(path);

    visualization_msgs::Marker fov = marker(header, "fov", j, visualization_msgs::Marker::CUBE_LIST);
    fov.action = r.has_acted ? visualization_msgs::Marker::ADD : visualization_msgs::Marker::DELETE;
    fov.scale.x = fov.scale.y = 0.95 * cell;
    fov.scale.z = 0.02 * cell;
    fov.color = robotColor(j, 0.3);
    if (r.has_acted) {
      for (const unik::FovCell& c : sim_.actions().fov(r.action.id())) {
        fov.points.push_back(point(grid.cellCenterMeters(c.cell), 0.01 * cell));
      }
    }
    markers.markers.push_back(fov);
  }
  robot_markers_pub_.publish(markers);
}

}  // namespace unik::node
