#pragma once
// sim_base_node: one simulated robot base for executive_node, in place of a
// real base with move_base and a camera. Serves the move_base action
// (move_base_msgs/MoveBaseAction) with SimBase's motion and failures,
// publishes tf map -> base_link and nav_msgs/Odometry, and answers
// MeasureRequests with unik_core's SimulatedSensor at the base's current pose
// (the ground truth of `seed`, as world_node builds it). Runs free on the
// wall clock, time_scale simulated seconds per wall second.
// Reference: docs/ros_executive.md.
#include <cstdint>
#include <deque>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include <actionlib/server/action_server.h>
#include <move_base_msgs/MoveBaseAction.h>
#include <nav_msgs/OccupancyGrid.h>
#include <ros/ros.h>
#include <tf2_ros/static_transform_broadcaster.h>
#include <tf2_ros/transform_broadcaster.h>
#include <unik_search/MeasureReply.h>
#include <unik_search/MeasureRequest.h>

#include "unik_search/core/map_blocking.hpp"
#include "unik_search/core/rng.hpp"
#include "unik_search/core/sensor.hpp"
#include "unik_search/core/measurement_ledger.hpp"
#include "unik_search/ros/params.hpp"
#include "unik_search/core/sim_base.hpp"

namespace unik::node {

class CameraWorld;

struct SimBaseNodeParams {
  int robot_id = 0;
  int team_size = 1;
  int seed = 0;
  int targets = 5;
  unik::GridGeometry grid;
  unik::SensorModel sensor;
  SimBaseParams base;
  // A nav_msgs/OccupancyGrid on `map` also blocks cells (base/map/*).
  unik::MapBlockingParams map_blocking;
  double time_scale = 1.0;          // simulated s per wall s
  double rate_hz = 20.0;            // [Hz] motion steps, tf, odometry, feedback
  double sensing_duration_s = 0.5;  // [s] simulated, from request to measurement
  // Start pose: the robot's start cell of `seed` (as world_node draws it;
  // the next free cell when that one is blocked), unless start_x is set.
  double start_x_m = std::nan("");
  double start_y_m = 0.0;
  double start_yaw_rad = 0.0;
  bool publish_ground_truth = false;  // one base of a team publishes it (latched)
  // "simulated": answer measure_request with unik_core's SimulatedSensor;
  // "camera": on a request, render the camera's RGB-D view at the base's
  // current pose (camera_rate frames per second until the robot's
  // triggered detector_node replies or the request times out).
  std::string sensor_mode = "simulated";
  SimCameraParams camera;
  double camera_x_m = 0.2;      // [m] camera ahead of base_link
  double camera_z_m = 1.5;      // [m] camera above base_link
  double camera_rate_hz = 5.0;  // [Hz] wall, frames while a capture is open
  std::string camera_frame = "camera_link";
  std::string camera_optical_frame = "camera_optical_frame";
  std::string action_name = "move_base";
  std::string map_frame = "map";
  std::string base_frame = "base_link";
  TopicParams measurements{"measurements", 100, false};
  TopicParams measure_reply{"measure_reply", 10, false};
  TopicParams measure_request{"measure_request", 10, false};
  TopicParams map{"map", 1, false};
  TopicParams detector_reply{"measure_reply", 10, false};  // camera mode: the detector's replies
  TopicParams odometry{"odom", 10, false};
  TopicParams ground_truth{"ground_truth", 1, true};
};
// robot_id, team_size, seed, grid/*, sensor/*, base/*.
SimBaseNodeParams loadSimBaseParams(ParamReader& reader);
const std::vector<std::string>& simBaseGroups();
// The start cell of robot_id for `seed`, moved to the next unblocked cell.
int simBaseStartCell(const unik::GridGeometry& grid, int team_size, int robot_id, uint64_t seed,
                     const std::vector<int>& blocked);

class SimBaseNode {
 public:
  explicit SimBaseNode(ros::NodeHandle& private_nh);
  ~SimBaseNode();

 private:
  using Server = actionlib::ActionServer<move_base_msgs::MoveBaseAction>;
  // A request captures the pose the base last broadcast on tf when it
  // arrives (what a camera frame right after the request would see); the
  // measurement of that capture goes out sensing_duration later.
  struct PendingRequest {
    unik_search::MeasureRequest request;
    double due_s;  // simulated
    unik::PlanarPose pose;
    ros::Time stamp;  // of that tf pose: the measurement's stamp
    bool driving = false;
  };

  void onGoal(Server::GoalHandle handle);
  void onCancel(Server::GoalHandle handle);
  void onRequest(const unik_search::MeasureRequest::ConstPtr& msg);
  void onMap(const nav_msgs::OccupancyGrid::ConstPtr& msg);
  void onDetectorReply(const unik_search::MeasureReply::ConstPtr& msg);
  void capture(const ros::Time& stamp);
  void step();
  void sense(const PendingRequest& pending);
  void reply(const unik_search::MeasureRequest& request, bool success, const std::string& reason,
             uint64_t sequence);
  void publishPose(const ros::Time& stamp);
  double simNow() const;

  ros::NodeHandle nh_;
  ros::NodeHandle private_nh_;
  SimBaseNodeParams params_;
  std::unique_ptr<SimBase> base_;
  unik::SimulatedSensor sensor_;
  unik::Rng sensor_rng_;
  uint64_t boot_epoch_;
  uint64_t next_sequence_ = 0;
  ros::WallTime start_wall_;
  std::deque<PendingRequest> pending_;
  unik::PlanarPose tf_pose_;  // last broadcast map -> base_link
  ros::Time tf_stamp_;
  bool has_goal_ = false;
  Server::GoalHandle goal_;
  RateLimiter limiter_;
  std::unique_ptr<Server> server_;
  tf2_ros::TransformBroadcaster tf_;
  ros::Publisher measurement_pub_;
  ros::Publisher reply_pub_;
  ros::Publisher odom_pub_;
  ros::Publisher truth_pub_;
  ros::Subscriber request_sub_;
  ros::Subscriber map_sub_;
  // Camera mode: the renderer, and the open capture request.
  std::unique_ptr<CameraWorld> camera_;
  struct Capture {
    uint32_t request_id = 0;
    ros::WallTime until;
    ros::WallTime next_frame;
  };
  std::optional<Capture> capture_;
  tf2_ros::StaticTransformBroadcaster static_tf_;
  ros::Subscriber detector_reply_sub_;
  ros::WallTimer timer_;
};

}  // namespace unik::node
