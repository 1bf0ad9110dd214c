#include "unik_search/ros/team_view.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <cstdio>

#include <nav_msgs/OccupancyGrid.h>

#include "unik_search/ros/conversions.hpp"
#include "unik_search/ros/markers.hpp"

namespace unik::node {

TeamViewParams loadTeamViewParams(ParamReader& reader) {
  TeamViewParams p;
  reader.require("team_size", &p.team_size);
  reader.checkRange("team_size", p.team_size, 1, 1024);
  p.grid = readGrid(reader);
  p.fov = readSensor(reader).fov;
  reader.getNonEmpty("view/frame_id", &p.frame_id);
  reader.getInRange("view/max_path", &p.max_path, 1, 1000000);
  reader.getInRange("view/max_targets", &p.max_targets, 0, 10000);
  reader.getInRange("view/period", &p.period_s, 0.05, 60.0);
  reader.getInRange("view/stale_after", &p.stale_without_status_s, 0.1, 86400.0);
  reader.getAtLeast("no_publisher_warning", &p.no_publisher_warning_s, 0.0);
  p.belief = readTopic(reader, "subscribers/belief", p.belief);
  p.integrated = readTopic(reader, "subscribers/integrated_measurements", p.integrated);
  p.team_status = readTopic(reader, "subscribers/team_status", p.team_status);
  p.markers = readTopic(reader, "publishers/team_markers", p.markers);
  p.heatmap = readTopic(reader, "publishers/team_heatmap", p.heatmap);
  return p;
}

const std::vector<std::string>& teamViewGroups() {
  static const std::vector<std::string> groups{"view", "subscribers", "publishers"};
  return groups;
}

namespace {

const std_msgs::ColorRGBA kStaleGrey = color(0.62, 0.62, 0.62, 0.7);

std::string robotLabel(const RobotView& r) {
  char text[160];
  if (!r.heard) {
    std::snprintf(text, sizeof(text), "robot %d: never heard", r.robot_id);
  } else if (r.stale) {
    // Its own line, so the longer stale label keeps the width of a live one.
    std::snprintf(text, sizeof(text), "robot %d:\nnot heard for %.0f s", r.robot_id, r.heard_ago_s);
  } else {
    std::snprintf(text, sizeof(text), "robot %d: %s, %lu meas", r.robot_id, r.state.c_str(),
                  static_cast<unsigned long>(r.track.measurements));
  }
  return text;
}

}  // namespace

void markHeardByMeasurements(double last_measurement_s, double now_s, double stale_after_s, RobotView* robot) {
  robot->heard = std::isfinite(last_measurement_s);
  robot->heard_ago_s = robot->heard ? std::max(0.0, now_s - last_measurement_s) : 0.0;
  robot->stale = !robot->heard || robot->heard_ago_s > stale_after_s;
}

visualization_msgs::MarkerArray teamMarkers(const unik::GridGeometry& grid, const std_msgs::Header& header,
                                            const std::vector<RobotView>& robots,
                                            const std::vector<unik::LikelyTarget>& targets,
                                            const std::string& method) {
  const double cell = grid.cell_size_m;
  visualization_msgs::MarkerArray out;
  visualization_msgs::Marker clear;
  clear.header = header;
  clear.action = visualization_msgs::Marker::DELETEALL;
  out.markers.push_back(clear);
  out.markers.push_back(gridLinesMarker(grid, header));

  for (const RobotView& r : robots) {
    const std_msgs::ColorRGBA solid = r.stale ? kStaleGrey : robotColor(r.robot_id, 1.0);
    if (r.pose) {
      visualization_msgs::Marker arrow = marker(header, "robots", r.robot_id, visualization_msgs::Marker::ARROW);
      arrow.pose = planarPose(r.pose->x_m, r.pose->y_m, r.pose->yaw_rad);
      arrow.pose.position.z = 0.3 * cell;
      arrow.scale.x = 1.2 * cell;
      arrow.scale.y = arrow.scale.z = 0.4 * cell;
      arrow.color = solid;
      out.markers.push_back(arrow);

    }
    if (!r.track.path.empty()) {
      visualization_msgs::Marker path = marker(header, "paths", r.robot_id, visualization_msgs::Marker::LINE_STRIP);
      path.scale.x = 0.1 * cell;
      path.color = r.stale ? kStaleGrey : robotColor(r.robot_id, 0.9);
      for (int c : r.track.path) path.points.push_back(point(grid.cellCenterMeters(c), 0.2 * cell));
      if (path.points.size() == 1) path.points.push_back(path.points.front());
      out.markers.push_back(path);
    }
    if (!r.fov.empty()) {
      visualization_msgs::Marker fov = marker(header, "fov", r.robot_id, visualization_msgs::Marker::CUBE_LIST);
      fov.scale.x = fov.scale.y = 0.9 * cell;
      fov.scale.z = 0.02 * cell;
      std_msgs::ColorRGBA c = solid;
      c.a = 0.35f;
      fov.color = c;
      for (int f : r.fov) fov.points.push_back(point(grid.cellCenterMeters(f), 0.1 * cell));
      out.markers.push_back(fov);
    }
  }

  // Labels above their robots, moved up where they would overlap another
  // (robots in one cell or side by side), with a leader line to the robot.
  const double line_height = 0.45 * cell;  // [m]
  std::vector<const RobotView*> labelled;
  std::vector<LabelBox> wanted;
  for (const RobotView& r : robots) {
    if (!r.pose) continue;
    labelled.push_back(&r);
    const std::string text = robotLabel(r);
    LabelBox box = textBox(text, {r.pose->x_m, 0.0}, line_height);
    box.centre.y() = r.pose->y_m + 0.4 * cell + 0.5 * box.height_m;
    wanted.push_back(box);
  }
  const std::vector<LabelBox> placed = placeLabels(wanted);
  for (size_t i = 0; i < labelled.size(); ++i) {
    const RobotView& r = *labelled[i];
    using visualization_msgs::Marker;
    Marker label = marker(header, "labels", r.robot_id, Marker::TEXT_VIEW_FACING);
    label.pose.position = point(placed[i].centre, 0.6 * cell);
    label.scale.z = line_height;
    label.color = r.stale ? kStaleGrey : color(1.0, 1.0, 1.0, 1.0);
    label.text = robotLabel(r);
    out.markers.push_back(label);
    if (placed[i].centre.y() != wanted[i].centre.y()) {
      Marker leader = marker(header, "label_leaders", r.robot_id, Marker::LINE_LIST);
      leader.scale.x = 0.04 * cell;
      leader.color = r.stale ? kStaleGrey : robotColor(r.robot_id, 0.8);
      leader.points.push_back(point({r.pose->x_m, r.pose->y_m}, 0.55 * cell));
      const Eigen::Vector2d label_bottom{placed[i].centre.x(), placed[i].centre.y() - 0.5 * placed[i].height_m};
      leader.points.push_back(point(label_bottom, 0.55 * cell));
      out.markers.push_back(leader);
    }
  }

  const bool occupancy = method == "occupancy";
  for (size_t k = 0; k < targets.size(); ++k) {
    const Eigen::Vector2d c = grid.cellCenterMeters(targets[k].cell);
    visualization_msgs::Marker ring = marker(header, "targets", static_cast<int>(k), visualization_msgs::Marker::LINE_STRIP);
    ring.scale.x = 0.06 * cell;
    ring.color = color(1.0, 1.0, 0.2, 1.0);
    const double h = 0.45 * cell;
    for (const auto& [dx, dy] : {std::pair<double, double>{-h, -h}, {h, -h}, {h, h}, {-h, h}, {-h, -h}}) {
      ring.points.push_back(point({c.x() + dx, c.y() + dy}, 0.15 * cell));
    }
    out.markers.push_back(ring);
    visualization_msgs::Marker label =
        marker(header, "target_labels", static_cast<int>(k), visualization_msgs::Marker::TEXT_VIEW_FACING);
    label.pose.position = point(c, 0.5 * cell);
    label.scale.z = 0.4 * cell;
    label.color = color(1.0, 1.0, 0.2, 1.0);
    char text[64];
    std::snprintf(text, sizeof(text), occupancy ? "p %.2f" : "mean %.2f", targets[k].probability);
    label.text = text;
    out.markers.push_back(label);
  }
  return out;
}

TeamViewNode::TeamViewNode(ros::NodeHandle& private_nh)
    : params_(loadNodeParams(private_nh, loadTeamViewParams, teamViewGroups())),
      actions_(params_.grid, params_.fov),
      tracks_(params_.grid, params_.team_size, static_cast<size_t>(params_.max_path)),
      limiter_(5.0),
      last_measurement_s_(static_cast<size_t>(params_.team_size), std::numeric_limits<double>::quiet_NaN()),
      watch_(nh_, params_.no_publisher_warning_s) {
  markers_pub_ = advertise<visualization_msgs::MarkerArray>(nh_, params_.markers);
  heatmap_pub_ = advertise<nav_msgs::OccupancyGrid>(nh_, params_.heatmap);
  belief_sub_ = nh_.subscribe(params_.belief.topic, static_cast<uint32_t>(params_.belief.queue_size),
                              &TeamViewNode::onBelief, this);
  integrated_sub_ = nh_.subscribe(params_.integrated.topic, static_cast<uint32_t>(params_.integrated.queue_size),
                                  &TeamViewNode::onIntegrated, this);
  status_sub_ = nh_.subscribe(params_.team_status.topic, static_cast<uint32_t>(params_.team_status.queue_size),
                              &TeamViewNode::onStatus, this);
  watch_.watch(belief_sub_, "the team's (observer) estimator_node");
  watch_.watch(integrated_sub_, "the team's (observer) estimator_node");
  watch_.watch(status_sub_, "the observer lcm_bridge_node");
  timer_ = nh_.createWallTimer(ros::WallDuration(params_.period_s),
                               [this](const ros::WallTimerEvent&) { publishMarkers(); });
  ROS_INFO("team view of %d robots on a %dx%d grid: %s, %s", params_.team_size, params_.grid.width,
           params_.grid.height, markers_pub_.getTopic().c_str(), heatmap_pub_.getTopic().c_str());
}

void TeamViewNode::onBelief(const unik_search::Belief::ConstPtr& msg) {
  BeliefState belief;
  std::string error;
  uint64_t suppressed = 0;
  const double now = ros::WallTime::now().toSec();
  if (!fromMessage(*msg, &belief, &error)) {
    if (limiter_.allow(0, now, &suppressed)) {
      ROS_WARN("ignoring a belief on %s: %s [%lu suppressed]", belief_sub_.getTopic().c_str(), error.c_str(),
               static_cast<unsigned long>(suppressed));
    }
    return;
  }
  if (belief.grid.width != params_.grid.width || belief.grid.height != params_.grid.height) {
    if (limiter_.allow(1, now, &suppressed)) {
      ROS_WARN("ignoring a belief on a %dx%d grid: this view draws %dx%d (grid/*) [%lu suppressed]",
               belief.grid.width, belief.grid.height, params_.grid.width, params_.grid.height,
               static_cast<unsigned long>(suppressed));
    }
    return;
  }
  nav_msgs::OccupancyGrid grid;
  toOccupancyGrid(belief, &grid, 1, 98);  // checked above: the mean matches the grid
  grid.header.stamp = msg->header.stamp;
  grid.header.frame_id = params_.frame_id;
  heatmap_pub_.publish(grid);
  targets_ = unik::likelyTargets(belief.mean, belief.support, static_cast<size_t>(params_.max_targets));
  method_ = belief.method;
}

void TeamViewNode::onIntegrated(const unik_search::IntegratedMeasurement::ConstPtr& msg) {
  const unik_search::Measurement& m = msg->measurement;
  unik::SensingAction action;
  fromMessage(m.action, &action);
  std::string error;
  uint64_t suppressed = 0;
  const double now_s = ros::WallTime::now().toSec();
  if (!tracks_.add(m.robot_id, m.boot_epoch, m.sequence, action, &error)) {
    if (limiter_.allow(2, now_s, &suppressed)) {
      ROS_WARN("not drawing a measurement on %s: %s [%lu suppressed]", integrated_sub_.getTopic().c_str(),
               error.c_str(), static_cast<unsigned long>(suppressed));
    }
    return;
  }
  // tracks_ accepted it, so robot_id is one of the team's.
  last_measurement_s_[static_cast<size_t>(m.robot_id)] = now_s;
}

void TeamViewNode::onStatus(const unik_search::TeamStatus::ConstPtr& msg) {
  uint64_t suppressed = 0;
  if (msg->team_size != params_.team_size) {
    if (limiter_.allow(3, ros::WallTime::now().toSec(), &suppressed)) {
      ROS_WARN("ignoring team_status of a team of %d: this view draws %d (team_size) [%lu suppressed]",
               msg->team_size, params_.team_size, static_cast<unsigned long>(suppressed));
    }
    return;
  }
  status_ = *msg;
}

void TeamViewNode::publishMarkers() {
  std::vector<RobotView> robots;
  for (int j = 0; j < params_.team_size; ++j) {
    RobotView r;
    r.robot_id = j;
    r.track = tracks_.track(j);
    std::optional<unik::PlanarPose> reported;
    if (!status_) {
      markHeardByMeasurements(last_measurement_s_[static_cast<size_t>(j)], ros::WallTime::now().toSec(),
                              params_.stale_without_status_s, &r);
    } else {
      for (const unik_search::PeerStatus& p : status_->peers) {
        if (p.robot_id != j) continue;
        r.heard = p.heard;
        r.stale = p.stale;
        r.heard_ago_s = p.heard_ago;
        r.state = p.mission_state_name.empty() ? "unknown" : p.mission_state_name;
        if (p.pose_valid) reported = unik::PlanarPose{p.x, p.y, p.yaw};
      }
    }
    r.pose = tracks_.pose(j, reported);
    if (r.track.last) {
      const int id = r.track.last->id();
      if (actions_.feasible(id)) {
        for (const unik::FovCell& c : actions_.fov(id)) r.fov.push_back(c.cell);
      }
    }
    robots.push_back(std::move(r));
  }
  std_msgs::Header header;
  header.stamp = ros::Time::now();
  header.frame_id = params_.frame_id;
  markers_pub_.publish(teamMarkers(params_.grid, header, robots, targets_, method_));
}

}  // namespace unik::node
