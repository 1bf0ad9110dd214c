#pragma once
// world_node: the stub world of a single-master simulation. Serves all J
// robots (or, with world/robot_id, only one robot on its own master, as in
// scripts/field_test): takes each robot's action, moves it there at the
// configured speed (on tf2: map -> robot_<i>/base_link -> camera frames), senses with
// unik_core's SimulatedSensor and publishes the measurement, its state and
// the ground truth (typed and as RViz markers).
//
// Time is simulated and advances at time_scale x wall time (0: as fast as
// the team computes). In lockstep mode an event is processed only once every
// robot has its next action and every watched belief holds every measurement
// taken so far, so a run is the same for a seed however fast the machine is.
// A measurement a belief still misses after resend_period (lost while a
// connection came up) is published again; estimators drop the duplicates.
//
// Camera mode (world/sensor: camera): instead of sensing itself, the world
// renders the robot's RGB-D view at the action cell (CameraWorld) for the
// robot's detector_node, whose measurement lockstep then waits for.
#include <cstdint>
#include <memory>
#include <string>
#include <vector>

#include <ros/ros.h>
#include <tf2_ros/static_transform_broadcaster.h>
#include <tf2_ros/transform_broadcaster.h>
#include <unik_search/Belief.h>
#include <unik_search/Measurement.h>
#include <unik_search/SensingAction.h>

#include "unik_search/core/measurement_ledger.hpp"
#include "unik_search/ros/params.hpp"
#include "unik_search/core/sim_world.hpp"

namespace unik::node {

class CameraWorld;

class WorldNode {
 public:
  explicit WorldNode(ros::NodeHandle& private_nh);
  ~WorldNode();

  const SimWorld& sim() const { return sim_; }

 private:
  struct WatchedBelief {
    std::string topic;
    ros::Subscriber subscriber;
    int64_t integrated = -1;  // -1: no belief received yet
  };

  void onAction(int robot, const unik_search::SensingAction::ConstPtr& msg);
  void onBelief(size_t index, const unik_search::Belief::ConstPtr& msg);
  // Advances simulated time and processes every event that is due.
  void step();
  // Whether the next event may be processed; else names what it waits for.
  bool mayProceed(std::string* waiting_for) const;
  void completeNextEvent();
  void publishState(int robot);
  void publishTransforms(ros::Time stamp = ros::Time());  // zero stamp: now
  void publishStaticTransforms();
  void publishGroundTruth();
  void publishRobotMarkers();
  std::string robotNamespace(int robot) const;
  std::string robotFrame(int robot, const std::string& frame) const;

  ros::NodeHandle nh_;
  ros::NodeHandle private_nh_;
  WorldParams params_;
  SimWorld sim_;
  // [us since 1970] this run's start: the boot epoch of its measurements, so
  // that a restarted world's sequence numbers never collide with the last run's.
  uint64_t boot_epoch_;
  double sim_time_s_ = 0.0;
  ros::WallTime last_wall_;
  ros::WallTime start_at_;
  bool started_ = false;
  bool stalled_ = false;
  ros::WallTime stalled_since_;
  ros::WallTime last_resend_;
  int last_robot_ = -1;                      // robot of the latest measurement
  unik_search::Measurement last_measurement_;  // resent while a belief misses it
  uint64_t resends_ = 0;
  RateLimiter limiter_;
  std::vector<ros::Publisher> measurement_pubs_;
  std::vector<ros::Publisher> state_pubs_;
  std::vector<ros::Subscriber> action_subs_;
  std::vector<WatchedBelief> beliefs_;
  ros::Publisher ground_truth_pub_;
  ros::Publisher ground_truth_markers_pub_;
  ros::Publisher robot_markers_pub_;
  std::unique_ptr<CameraWorld> camera_;  // camera mode only
  tf2_ros::TransformBroadcaster tf_;
  tf2_ros::StaticTransformBroadcaster static_tf_;
  ros::WallTimer step_timer_;
  ros::WallTimer tf_timer_;
  ros::WallTimer marker_timer_;
};

}  // namespace unik::node
