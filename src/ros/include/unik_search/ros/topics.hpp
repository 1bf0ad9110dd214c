#pragma once
// Default names of every topic and service of the ROS stack. All are relative,
// so a robot's launch file can put its nodes under <group ns="robot_1">; each
// is a parameter of the node that uses it (see config/), these are defaults.
namespace unik::node {
namespace topics {

// unik_search/Measurement: this robot's own measurements (world_node in
// simulation, a detector on a robot).
constexpr const char* kMeasurements = "measurements";
// unik_search/Measurement: teammates' measurements (lcm_bridge_node between
// robots; a topic_tools relay in a single-master simulation).
constexpr const char* kTeamMeasurements = "team_measurements";
// unik_search/Belief: the estimator's posterior after each integration.
constexpr const char* kBelief = "belief";
// nav_msgs/OccupancyGrid: the posterior mean as a heat map (0..100).
constexpr const char* kBeliefHeatmap = "belief_heatmap";
// unik_search/IntegratedMeasurement: each measurement the estimator integrated, in order.
constexpr const char* kIntegratedMeasurements = "integrated_measurements";
// unik_search/GetIntegrated (service): the estimator's integration history.
constexpr const char* kIntegratedLog = "integrated_log";
// unik_search/SensingAction: the planner's next action for this robot.
constexpr const char* kAction = "action";
// geometry_msgs/PoseStamped: the pose that action implies, for a navigation stack.
constexpr const char* kGoal = "goal";
// unik_search/OperatorCommand: operator commands the robot's lcm_bridge_node accepted.
constexpr const char* kOperatorCommands = "operator_commands";
// unik_search/Measurement: operator observations (confirm/reject) for the estimator.
constexpr const char* kOperatorObservations = "operator_observations";
// unik_search/RobotState: the robot's progress (world_node in simulation).
constexpr const char* kRobotState = "robot_state";
// unik_search/GroundTruth (world_node, latched): targets and start cells.
constexpr const char* kGroundTruth = "ground_truth";
// visualization_msgs/MarkerArray (world_node): true targets and grid outline.
constexpr const char* kGroundTruthMarkers = "ground_truth_markers";
// visualization_msgs/MarkerArray (world_node): robots, their paths and FOVs.
constexpr const char* kRobotMarkers = "robot_markers";
// unik_search/TeamStatus (lcm_bridge_node, 1 Hz): what the bridge knows of each teammate.
constexpr const char* kTeamStatus = "team_status";
// visualization_msgs/MarkerArray (team_view_node, ground station): robots from
// heartbeats and measurements, likely targets with their probability.
constexpr const char* kTeamMarkers = "team_markers";
// nav_msgs/OccupancyGrid (team_view_node): the team belief on the full colour
// ramp of RViz's costmap scheme (1 = blue: 0, 98 = red: 1).
constexpr const char* kTeamHeatmap = "team_heatmap";
// Camera (RealSense names; world_node's camera mode publishes them, detector_node reads them):
// sensor_msgs/Image, rectified colour (bgr8, rgb8, bgra8, rgba8 or mono8).
constexpr const char* kCameraImage = "camera/color/image_raw";
// sensor_msgs/Image, depth registered to the colour image (32FC1 [m] or 16UC1 [mm]).
constexpr const char* kCameraDepth = "camera/aligned_depth_to_color/image_raw";
// sensor_msgs/CameraInfo of the colour image.
constexpr const char* kCameraInfo = "camera/color/camera_info";

}  // namespace topics
}  // namespace unik::node
