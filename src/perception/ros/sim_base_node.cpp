#include "unik_search/perception/ros/sim_base_node.hpp"

#include <algorithm>
#include <cmath>
#include <limits>

#include <geometry_msgs/TransformStamped.h>
#include <nav_msgs/Odometry.h>
#include <unik_search/GroundTruth.h>
#include <unik_search/MeasureReply.h>
#include <unik_search/Measurement.h>

#include "unik_search/perception/ros/camera_world.hpp"
#include "unik_search/ros/conversions.hpp"
#include "unik_search/ros/node_util.hpp"
#include "unik_search/core/sim_world.hpp"

namespace unik::node {

namespace {

constexpr double kDegToRad = M_PI / 180.0;
constexpr int kBadGoalKey = 1;
constexpr int kBadRequestKey = 2;
constexpr int kBadMapKey = 3;
// The base's stream of random aborts (the sensor uses world_node's stream 1).
constexpr uint64_t kAbortStream = 0x62617365;  // "base"

unik::SensingAction actionAtPose(const unik::GridGeometry& grid, const unik::PlanarPose& pose) {
  unik::SensingAction a;
  a.cell = grid.cellAtMeters({pose.x_m, pose.y_m});
  // Nearest heading: yaw 0 = east (1), pi/2 = north (0), pi = west (3), -pi/2 = south (2).
  const int quadrant = static_cast<int>(std::lround(pose.yaw_rad / (M_PI / 2.0))) & 3;
  static const unik::Heading by_quadrant[4] = {unik::Heading::kEast, unik::Heading::kNorth, unik::Heading::kWest,
                                               unik::Heading::kSouth};
  a.heading = by_quadrant[quadrant];
  return a;
}

}  // namespace

const std::vector<std::string>& simBaseGroups() {
  static const std::vector<std::string> groups = {"grid", "sensor", "base"};
  return groups;
}

int simBaseStartCell(const unik::GridGeometry& grid, int team_size, int robot_id, uint64_t seed,
                     const std::vector<int>& blocked) {
  int cell = SimWorld::startCells(grid, team_size, seed)[static_cast<size_t>(robot_id)];
  for (int i = 0; i < grid.cellCount(); ++i) {
    const int c = (cell + i) % grid.cellCount();
    if (std::find(blocked.begin(), blocked.end(), c) == blocked.end()) return c;
  }
  return -1;
}

SimBaseNodeParams loadSimBaseParams(ParamReader& reader) {
  SimBaseNodeParams p;
  readRobotInTeam(reader, &p.robot_id, &p.team_size, 0, false);
  reader.getInRange("seed", &p.seed, 0, std::numeric_limits<int>::max());
  p.grid = readGrid(reader);
  p.sensor = readSensor(reader);
  reader.getInRange("base/targets", &p.targets, 0, p.grid.cellCount());
  reader.get("base/speed", &p.base.speed_mps);
  reader.checkRange("base/speed", p.base.speed_mps, 1e-3, 1e4);
  double turn_deg = p.base.turn_rate_rad_s / kDegToRad;
  reader.getInRange("base/turn_rate_deg", &turn_deg, 0.1, 1e5);
  p.base.turn_rate_rad_s = turn_deg * kDegToRad;
  reader.getInRange("base/abort_probability", &p.base.abort_probability, 0.0, 1.0);
  reader.getInRange("base/plan_delay", &p.base.plan_delay_s, 0.0, 600.0);
  reader.get("base/blocked_cells", &p.base.blocked_cells);
  reader.get("base/rejected_cells", &p.base.rejected_cells);
  reader.getInRange("base/time_scale", &p.time_scale, 1e-3, 1e4);
  reader.getInRange("base/rate", &p.rate_hz, 1.0, 1000.0);
  reader.getInRange("base/sensing_duration", &p.sensing_duration_s, 0.0, 600.0);
  reader.get("base/start_x", &p.start_x_m);
  reader.get("base/start_y", &p.start_y_m);
  double yaw_deg = 0.0;
  reader.getInRange("base/start_yaw_deg", &yaw_deg, -360.0, 360.0);
  p.start_yaw_rad = yaw_deg * kDegToRad;
  reader.get("base/publish_ground_truth", &p.publish_ground_truth);
  reader.getNonEmpty("base/action_name", &p.action_name);
  reader.getNonEmpty("base/frames/map", &p.map_frame);
  reader.getNonEmpty("base/frames/base_link", &p.base_frame);
  p.measurements = readTopic(reader, "base/publishers/measurements", p.measurements);
  p.measure_reply = readTopic(reader, "base/publishers/measure_reply", p.measure_reply);
  p.odometry = readTopic(reader, "base/publishers/odom", p.odometry);
  p.ground_truth = readTopic(reader, "base/publishers/ground_truth", p.ground_truth);
  p.measure_request = readTopic(reader, "base/subscribers/measure_request", p.measure_request);
  p.map = readTopic(reader, "base/subscribers/map", p.map);
  reader.getInRange("base/map/occupied_threshold", &p.map_blocking.occupied_threshold, 1, 100);
  reader.get("base/map/unknown_is_blocked", &p.map_blocking.unknown_blocks);
  reader.get("base/sensor", &p.sensor_mode);
  reader.checkOneOf("base/sensor", p.sensor_mode, {"simulated", "camera"});
  readSimCamera(reader, "base", &p.camera);
  reader.get("base/camera/x", &p.camera_x_m);
  reader.checkRange("base/camera/x", p.camera_x_m, -10.0, 10.0);
  reader.get("base/camera/z", &p.camera_z_m);
  reader.checkRange("base/camera/z", p.camera_z_m, 0.01, 99.0);
  reader.getInRange("base/camera/rate", &p.camera_rate_hz, 0.1, 100.0);
  reader.getNonEmpty("base/frames/camera", &p.camera_frame);
  reader.getNonEmpty("base/frames/camera_optical", &p.camera_optical_frame);
  p.detector_reply = readTopic(reader, "base/subscribers/measure_reply", p.detector_reply);
  p.base.seed = unik::deriveSeed(static_cast<uint64_t>(p.seed), kAbortStream, static_cast<uint64_t>(p.robot_id));
  const std::string error = p.base.validate(p.grid);
  if (!error.empty()) reader.fail("base", error);
  if (std::isfinite(p.start_x_m)) {
    const int cell = p.grid.cellAtMeters({p.start_x_m, p.start_y_m});
    if (cell >= 0 && std::find(p.base.blocked_cells.begin(), p.base.blocked_cells.end(), cell) != p.base.blocked_cells.end()) reader.fail("base/start_x", "the start pose is in blocked cell " +
                                                                          std::to_string(cell));
  } else if (simBaseStartCell(p.grid, p.team_size, p.robot_id, static_cast<uint64_t>(p.seed),
                              p.base.blocked_cells) < 0) {
    reader.fail("base/blocked_cells", "blocks every cell: the robot has nowhere to start");
  }
  return p;
}

SimBaseNode::SimBaseNode(ros::NodeHandle& private_nh)
    : private_nh_(private_nh),
      params_(loadNodeParams(private_nh, loadSimBaseParams, simBaseGroups())),
      sensor_(SimWorld::worldFromSeed(params_.grid, params_.targets, static_cast<uint64_t>(params_.seed)),
              params_.sensor),
      // world_node's stream for a robot simulated on its own (SimWorldParams::only_robot).
      sensor_rng_(unik::deriveSeed(static_cast<uint64_t>(params_.seed), 1, 1 + static_cast<uint64_t>(params_.robot_id))),
      boot_epoch_(ros::WallTime::now().toNSec() / 1000),
      start_wall_(ros::WallTime::now()),
      limiter_(5.0) {
  unik::PlanarPose start{params_.start_x_m, params_.start_y_m, params_.start_yaw_rad};
  if (!std::isfinite(params_.start_x_m)) {
    const int cell = simBaseStartCell(params_.grid, params_.team_size, params_.robot_id,
                                      static_cast<uint64_t>(params_.seed), params_.base.blocked_cells);
    const Eigen::Vector2d centre = params_.grid.cellCenterMeters(cell);
    start = {centre.x(), centre.y(), params_.start_yaw_rad};
  }
  base_ = std::make_unique<SimBase>(params_.grid, params_.base, start);
  if (params_.sensor_mode == "camera") {
    // Throws ParamError naming base/camera/* (main exits with status 2).
    camera_ = std::make_unique<CameraWorld>(nh_, private_nh_, params_.camera, params_.grid,
                                            static_cast<uint64_t>(params_.seed), params_.camera_x_m,
                                            params_.camera_z_m, std::vector<std::string>{""}, "base");
    static_tf_.sendTransform(cameraMountTransforms(ros::Time::now(), params_.base_frame, params_.camera_frame,
                                                   params_.camera_optical_frame, params_.camera_x_m,
                                                   params_.camera_z_m));
    detector_reply_sub_ = nh_.subscribe(params_.detector_reply.topic,
                                        static_cast<uint32_t>(params_.detector_reply.queue_size),
                                        &SimBaseNode::onDetectorReply, this);
  } else {
    measurement_pub_ = advertise<unik_search::Measurement>(nh_, params_.measurements);
    reply_pub_ = advertise<unik_search::MeasureReply>(nh_, params_.measure_reply);
  }
  odom_pub_ = advertise<nav_msgs::Odometry>(nh_, params_.odometry);
  request_sub_ = nh_.subscribe(params_.measure_request.topic,
                               static_cast<uint32_t>(params_.measure_request.queue_size), &SimBaseNode::onRequest,
                               this, ros::TransportHints().tcpNoDelay());
  map_sub_ = nh_.subscribe(params_.map.topic, static_cast<uint32_t>(params_.map.queue_size), &SimBaseNode::onMap, this);
  if (params_.publish_ground_truth) {
    truth_pub_ = advertise<unik_search::GroundTruth>(nh_, params_.ground_truth);
    unik_search::GroundTruth truth;
    std::vector<int> starts;
    for (int j = 0; j < params_.team_size; ++j) {
      starts.push_back(simBaseStartCell(params_.grid, params_.team_size, j, static_cast<uint64_t>(params_.seed),
                                        params_.base.blocked_cells));
    }
    toMessage(sensor_.world(), starts, &truth);
    truth.header.stamp = ros::Time::now();
    truth.header.frame_id = params_.map_frame;
    truth_pub_.publish(truth);
  }
  server_ = std::make_unique<Server>(nh_, params_.action_name, [this](Server::GoalHandle handle) { onGoal(handle); },
                                     [this](Server::GoalHandle handle) { onCancel(handle); }, false);
  server_->start();
  publishPose(ros::Time::now());
  timer_ = nh_.createWallTimer(ros::WallDuration(1.0 / params_.rate_hz), [this](const ros::WallTimerEvent&) { step(); });
  std::string blocked;
  for (int c : params_.base.blocked_cells) blocked += (blocked.empty() ? "" : ",") + std::to_string(c);
  ROS_INFO("sim base %d: start (%.2f, %.2f) m, speed %.3g m/s x time scale %.3g, abort probability %.3g, "
           "blocked cells [%s], action server %s",
           params_.robot_id, start.x_m, start.y_m, params_.base.speed_mps, params_.time_scale,
           params_.base.abort_probability, blocked.c_str(), nh_.resolveName(params_.action_name).c_str());
}

SimBaseNode::~SimBaseNode() = default;

double SimBaseNode::simNow() const { return (ros::WallTime::now() - start_wall_).toSec() * params_.time_scale; }

void SimBaseNode::onGoal(Server::GoalHandle handle) {
  const geometry_msgs::PoseStamped& target = handle.getGoal()->target_pose;
  const auto& q = target.pose.orientation;
  const double norm = std::sqrt(q.x * q.x + q.y * q.y + q.z * q.z + q.w * q.w);
  std::string why;
  if (target.header.frame_id != params_.map_frame && target.header.frame_id != "/" + params_.map_frame) {
    why = "goal frame '" + target.header.frame_id + "' is not the map frame '" + params_.map_frame + "'";
  } else if (!std::isfinite(target.pose.position.x) || !std::isfinite(target.pose.position.y) ||
             !std::isfinite(norm) || std::abs(norm - 1.0) > 1e-3) {
    why = "goal pose is not finite or its quaternion is not normalized";
  }
  const double now = simNow();
  if (why.empty()) {
    why = base_->setGoal({target.pose.position.x, target.pose.position.y, yawOf(target.pose)}, now);
  }
  if (has_goal_) {
    // A new goal preempts the active one (as move_base does).
    goal_.setCanceled(move_base_msgs::MoveBaseResult(), "preempted by a new goal");
    has_goal_ = false;
  }
  if (!why.empty()) {
    base_->cancel();
    uint64_t suppressed = 0;
    if (limiter_.allow(kBadGoalKey, ros::WallTime::now().toSec(), &suppressed)) {
      ROS_WARN("sim base %d: rejected a goal: %s", params_.robot_id, why.c_str());
    }
    handle.setRejected(move_base_msgs::MoveBaseResult(), why);
    return;
  }
  handle.setAccepted();
  goal_ = handle;
  has_goal_ = true;
}

void SimBaseNode::onCancel(Server::GoalHandle handle) {
  if (has_goal_ && handle == goal_) {
    base_->cancel();
    goal_.setCanceled(move_base_msgs::MoveBaseResult(), "cancelled");
    has_goal_ = false;
  }
}

void SimBaseNode::onRequest(const unik_search::MeasureRequest::ConstPtr& msg) {
  if (msg->robot_id != params_.robot_id) {
    uint64_t suppressed = 0;
    if (limiter_.allow(kBadRequestKey, ros::WallTime::now().toSec(), &suppressed)) {
      ROS_WARN("sim base %d: ignored a measure request for robot %d", params_.robot_id, msg->robot_id);
    }
    return;
  }
  if (camera_) {
    // The first frame now, at the pose the base has; more until the detector answers.
    const ros::WallTime now = ros::WallTime::now();
    capture_ = Capture{msg->request_id, now + ros::WallDuration(msg->timeout > 0.0 ? msg->timeout : 5.0), now};
    const ros::Time stamp = ros::Time::now();
    publishPose(stamp);
    capture(stamp);
    return;
  }
  pending_.push_back({*msg, simNow() + params_.sensing_duration_s, tf_pose_, tf_stamp_, base_->active()});
}

void SimBaseNode::onDetectorReply(const unik_search::MeasureReply::ConstPtr& msg) {
  if (capture_ && msg->robot_id == params_.robot_id && msg->request_id == capture_->request_id) capture_.reset();
}

void SimBaseNode::capture(const ros::Time& stamp) {
  const ros::WallTime now = ros::WallTime::now();
  if (!capture_ || now < capture_->next_frame) return;
  if (now > capture_->until) {
    capture_.reset();
    return;
  }
  capture_->next_frame = now + ros::WallDuration(1.0 / params_.camera_rate_hz);
  // tf holds this pose at `stamp` (published just before): the detector
  // finds the camera where the frame was rendered.
  const unik::PlanarPose& pose = tf_pose_;
  camera_->publishFrame(0, Pose2D{pose.x_m, pose.y_m, pose.yaw_rad}, sensor_.world().targets, stamp,
                        params_.camera_optical_frame);
}

void SimBaseNode::onMap(const nav_msgs::OccupancyGrid::ConstPtr& msg) {
  unik::OccupancyMap map;
  std::string why;
  if (msg->header.frame_id != params_.map_frame && msg->header.frame_id != "/" + params_.map_frame) {
    why = "frame '" + msg->header.frame_id + "' is not the map frame '" + params_.map_frame + "'";
  } else if (fromMessage(*msg, &map, &why)) {
    why = map.validate();
  }
  if (!why.empty()) {
    uint64_t suppressed = 0;
    if (limiter_.allow(kBadMapKey, ros::WallTime::now().toSec(), &suppressed)) {
      ROS_WARN("sim base %d: ignored the occupancy grid on %s (the previous one stays): %s [%lu more ignored since "
               "the last warning]",
               params_.robot_id, map_sub_.getTopic().c_str(), why.c_str(), static_cast<unsigned long>(suppressed));
    }
    return;
  }
  std::vector<int> cells = unik::blockedSearchCells(params_.grid, map, params_.map_blocking);
  std::string list;
  for (int c : cells) list += (list.empty() ? "" : ",") + std::to_string(c);
  ROS_INFO("sim base %d: occupancy grid %ux%u at %.3g m: %zu cells blocked [%s]", params_.robot_id, msg->info.width,
           msg->info.height, msg->info.resolution, cells.size(), list.c_str());
  const int here = params_.grid.cellAtMeters({base_->pose().x_m, base_->pose().y_m});
  if (here >= 0 && std::find(cells.begin(), cells.end(), here) != cells.end()) {
    ROS_WARN("sim base %d: the occupancy grid blocks cell %d, where the base stands", params_.robot_id, here);
  }
  base_->setMapBlocked(std::move(cells));
}

void SimBaseNode::sense(const PendingRequest& pending) {
  const unik_search::MeasureRequest& request = pending.request;
  unik::SensingAction wanted;
  if (!fromMessage(request.action, &wanted) || !params_.grid.containsIndex(wanted.cell)) {
    reply(request, false, "the requested action is not on the grid", 0);
    return;
  }
  if (pending.driving) {
    reply(request, false, "the base was driving when asked: no measurement while moving", 0);
    return;
  }
  const unik::PlanarPose& pose = pending.pose;
  const unik::SensingAction here = actionAtPose(params_.grid, pose);
  std::string off;
  if (!unik::poseMatchesAction(params_.grid, pose, wanted, request.position_tolerance, request.yaw_tolerance, &off) ||
      !(here == wanted)) {
    reply(request, false, "the base stands " + (off.empty() ? "in another cell" : off), 0);
    return;
  }
  // Senses what the base's pose at the request sees (= the requested action,
  // checked above), stamped with that pose's tf stamp.
  const unik::Measurement m = sensor_.sense(here, params_.robot_id, next_sequence_++, sensor_rng_);
  unik_search::Measurement msg;
  toMessage(m, params_.grid, &msg);
  msg.boot_epoch = boot_epoch_;
  msg.header.stamp = pending.stamp;
  msg.header.frame_id = params_.base_frame;
  measurement_pub_.publish(msg);
  reply(request, true, "", m.sequence);
}

void SimBaseNode::reply(const unik_search::MeasureRequest& request, bool success, const std::string& reason,
                        uint64_t sequence) {
  unik_search::MeasureReply r;
  r.header.stamp = ros::Time::now();
  r.header.frame_id = params_.map_frame;
  r.robot_id = params_.robot_id;
  r.request_id = request.request_id;
  r.success = success;
  r.reason = reason;
  r.sequence = sequence;
  reply_pub_.publish(r);
  if (!success) ROS_WARN("sim base %d: measure request %u failed: %s", params_.robot_id, request.request_id, reason.c_str());
}

void SimBaseNode::step() {
  const double now = simNow();
  std::string why;
  const BaseEvent event = base_->advance(now, &why);
  // The pose first: a client checks it on the result; a measurement carries
  // the stamp of the tf pose it was captured at, so tf at its stamp is the
  // pose it was taken from.
  const ros::Time stamp = ros::Time::now();
  publishPose(stamp);
  if (has_goal_) {
    if (event == BaseEvent::kSucceeded) {
      goal_.setSucceeded(move_base_msgs::MoveBaseResult(), "arrived");
      has_goal_ = false;
    } else if (event == BaseEvent::kAborted) {
      goal_.setAborted(move_base_msgs::MoveBaseResult(), why);
      has_goal_ = false;
    } else {
      move_base_msgs::MoveBaseFeedback feedback;
      feedback.base_position.header.stamp = ros::Time::now();
      feedback.base_position.header.frame_id = params_.map_frame;
      feedback.base_position.pose = planarPose(base_->pose().x_m, base_->pose().y_m, base_->pose().yaw_rad);
      goal_.publishFeedback(feedback);
    }
  }
  while (!pending_.empty() && pending_.front().due_s <= now) {
    const PendingRequest pending = pending_.front();
    pending_.pop_front();
    sense(pending);
  }
  if (camera_) capture(stamp);
}

void SimBaseNode::publishPose(const ros::Time& stamp) {
  const unik::PlanarPose& pose = base_->pose();
  geometry_msgs::TransformStamped t;
  t.header.stamp = stamp;
  t.header.frame_id = params_.map_frame;
  t.child_frame_id = params_.base_frame;
  const geometry_msgs::Pose p = planarPose(pose.x_m, pose.y_m, pose.yaw_rad);
  t.transform.translation.x = p.position.x;
  t.transform.translation.y = p.position.y;
  t.transform.rotation = p.orientation;
  tf_.sendTransform(t);
  tf_pose_ = pose;
  tf_stamp_ = stamp;
  nav_msgs::Odometry odom;
  odom.header = t.header;
  odom.child_frame_id = params_.base_frame;
  odom.pose.pose = p;
  // Twist in base_link [m/s, rad/s], simulated time.
  odom.twist.twist.linear.x = base_->linearSpeed() * params_.time_scale;
  odom.twist.twist.angular.z = base_->angularSpeed() * params_.time_scale;
  odom_pub_.publish(odom);
}

}  // namespace unik::node
