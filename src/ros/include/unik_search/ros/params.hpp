#pragma once
// Node parameters: plain structs with defaults, loaded from a node's private
// namespace and validated. A missing parameter keeps its default; a wrong
// type or a bad value throws ParamError naming the parameter.
#include <set>
#include <stdexcept>
#include <string>
#include <vector>

#include <ros/node_handle.h>

#include "unik_search/core/declaration.hpp"
#include "unik_search/core/grid.hpp"
#include "unik_search/core/sensor.hpp"
#include "unik_search/core/search_method.hpp"
#include "unik_search/ros/topics.hpp"

namespace unik::node {

class ParamError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

// Typed access to one namespace's parameters that names the offending
// parameter (fully resolved) in every error and remembers what it read.
class ParamReader {
 public:
  explicit ParamReader(const ros::NodeHandle& nh);

  // Optional parameters: *value keeps its default when `key` is not set.
  void get(const std::string& key, int* value);
  void get(const std::string& key, double* value);  // accepts integers too
  void get(const std::string& key, bool* value);
  void get(const std::string& key, std::string* value);
  void get(const std::string& key, std::vector<std::string>* value);
  // A list of integers, or a string of comma-separated integers ("3,17,40").
  void get(const std::string& key, std::vector<int>* value);
  // Required parameters: throw when `key` is not set.
  void require(const std::string& key, int* value);

  // Range checks on values already read.
  void checkRange(const std::string& key, int value, int lo, int hi) const;
  void checkAtLeast(const std::string& key, double value, double lo) const;
  void checkPositive(const std::string& key, double value) const;
  void checkRange(const std::string& key, double value, double lo, double hi) const;
  void checkOneOf(const std::string& key, const std::string& value,
                  const std::vector<std::string>& allowed) const;
  // get, then the check.
  void getAtLeast(const std::string& key, double* value, double lo);
  void getInRange(const std::string& key, int* value, int lo, int hi);
  void getInRange(const std::string& key, double* value, double lo, double hi);
  void getNonEmpty(const std::string& key, std::string* value);

  [[noreturn]] void fail(const std::string& key, const std::string& why) const;
  std::string resolve(const std::string& key) const;
  // Parameters set under any of `groups` (relative keys such as "grid") that
  // were never read: most likely typos. Sorted, fully resolved.
  std::vector<std::string> unreadParameters(const std::vector<std::string>& groups) const;

 private:
  bool fetch(const std::string& key, XmlRpc::XmlRpcValue* value);
  ros::NodeHandle nh_;
  std::set<std::string> read_;  // resolved names
};

// A topic of a node: name, queue size and (for publishers) latching.
struct TopicParams {
  std::string topic;
  int queue_size = 10;
  bool latch = false;
};
// Reads <group>/topic, <group>/queue_size and <group>/latch.
TopicParams readTopic(ParamReader& reader, const std::string& group, TopicParams defaults);

// grid/width, grid/height [cells], grid/cell_size [m].
unik::GridGeometry readGrid(ParamReader& reader);
// robot_id in [min_robot_id, team_size) and team_size in [1, 1024]; team_size
// keeps *team_size as its default unless team_size_required.
void readRobotInTeam(ParamReader& reader, int* robot_id, int* team_size, int min_robot_id,
                     bool team_size_required);
// sensor/fov_half_angle_deg, sensor/max_range_cells, sensor/detection_coefficient,
// sensor/detection_exponent, sensor/location_sigma_cells.
unik::SensorModel readSensor(ParamReader& reader);

// What estimators and planner replicas run: inference/method and its
// parameters. The filters model the noise as `sensor` describes it.
using unik::InferenceParams;
// keep_square_root defaults to keepSquareRootByDefault(grid), as in unik_sim.
InferenceParams readInference(ParamReader& reader, const unik::GridGeometry& grid, const unik::SensorModel& sensor);

// The stopping rule: mission/declare_delta in (0, 0.5) [0.05] and
// mission/declare_persist in [1, 100000] [1] (docs/declaration.md).
unik::DeclarationParams readDeclaration(ParamReader& reader);

struct EstimatorParams {
  int robot_id = -1;  // -1: an observer that only listens to the team
  int team_size = 1;
  unik::GridGeometry grid;
  unik::SensorModel sensor;
  InferenceParams inference;
  unik::DeclarationParams declaration;  // mission/declare_delta, mission/declare_persist
  std::string frame_id = "map";        // frame of the published grid
  double warn_period_s = 5.0;          // [s] at most one warning per rejection reason per period
  double no_publisher_warning_s = 5.0; // [s] after start, warn for inputs without publisher
  bool publish_heatmap = true;
  // Durable measurement log (LCM log format; see lcm/ros/durable_log_journal.hpp):
  // "" keeps none. A respawned estimator reloads it and continues.
  std::string durable_log;
  bool durable_log_sync = true;      // fdatasync each measurement (off: flushed only)
  std::string durable_log_key_file;  // team key: sign the log (lcm-logplayer can feed it to a bridge)
  std::string durable_log_mission_file;  // the mission the log is signed for (required with the key)
  std::string durable_log_robot_key_file;  // this robot's own key: signs its own measurements (with the key)
  std::string durable_log_roster_file;     // the mission's roster: verifies the log (with the key)
  std::string final_belief_csv;      // "" : none; cell,mean,variance written when the node stops
  TopicParams measurements{topics::kMeasurements, 100, false};
  TopicParams team_measurements{topics::kTeamMeasurements, 1000, false};
  // Operator observations (lcm_bridge_node: confirm/reject), integrated like measurements.
  TopicParams operator_observations{topics::kOperatorObservations, 100, false};
  TopicParams belief{topics::kBelief, 10, true};
  TopicParams heatmap{topics::kBeliefHeatmap, 2, true};
  TopicParams integrated{topics::kIntegratedMeasurements, 1000, false};
  std::string integrated_log_service = topics::kIntegratedLog;
};
// robot_id, team_size, grid/*, sensor/*, inference/*, estimator/*.
EstimatorParams loadEstimatorParams(ParamReader& reader);

struct PlannerParams {
  int robot_id = 0;
  int team_size = 1;
  int seed = 0;  // team seed; the planner draws from stream (seed, robot_id)
  unik::GridGeometry grid;
  unik::SensorModel sensor;
  InferenceParams inference;
  unik::Policy policy = unik::Policy::kThompson;  // TS-UnIK (unik, lu) or NATS-TS (nats); or random
  double belief_wait_timeout_s = 10.0;  // [s] decide anyway when required measurements do not arrive
  std::string frame_id = "map";
  double no_publisher_warning_s = 5.0;  // [s]
  TopicParams robot_state{topics::kRobotState, 10, false};
  // No-go cells from the operator (lcm_bridge_node), excluded at the next decision.
  TopicParams operator_commands{topics::kOperatorCommands, 100, false};
  TopicParams integrated{topics::kIntegratedMeasurements, 1000, false};
  // Latched: a base that connects late still gets the pending action.
  TopicParams action{topics::kAction, 10, true};
  TopicParams goal{topics::kGoal, 10, true};
  std::string integrated_log_service = topics::kIntegratedLog;
  double service_timeout_s = 5.0;  // [s] wait for the estimator's integrated_log service
};
// robot_id, team_size, seed, grid/*, sensor/*, inference/*, planner/*.
PlannerParams loadPlannerParams(ParamReader& reader);

// The rendered camera world (world_node's camera mode, sim_base_node's
// camera sensor): the image, the people and the scenery, and its topics.
struct SimCameraParams {
  int width_px = 1280;        // [px]
  int height_px = 720;        // [px]
  double hfov_deg = 90.0;     // [deg] horizontal field of view (AirSim's default)
  std::string video;          // pedestrian video to cut people from; "": opencv-doc's vtest.avi
  std::string model_dir;      // YOLO files for check_sprites; "": the build's .deps/models
  bool check_sprites = true;  // keep only the cut-outs YOLO sees as a person at 15 m
  double trees_per_ha = 0.0;  // scenery (trees, bushes, rocks, posts) placed by the world's seed; 0: bare lawn
  double lighting_variation = 0.0;  // 0: fixed light; 1: brightness 0.8-1.2 and tint by the seed
  double terrain_m = 0.0;  // [m] ground undulation amplitude by the world's seed (below half the camera's z); 0: flat
  TopicParams image{topics::kCameraImage, 1, false};
  TopicParams depth{topics::kCameraDepth, 1, false};
  TopicParams info{topics::kCameraInfo, 1, false};
};
// NS/camera/{width,height,hfov,video,model_dir,check_sprites,trees,
// lighting_variation,terrain} and NS/publishers/camera_{image,depth,info},
// checked.
void readSimCamera(ParamReader& reader, const std::string& ns, SimCameraParams* camera);

struct WorldParams {
  int agents = 1;
  // -1: simulate all `agents` robots. Else only robot robot_id of the team
  // (one robot per ROS master, as in scripts/field_test): same ground truth
  // for the same seed, its own sensor stream, its own measurement budget.
  int robot_id = -1;
  int seed = 0;
  int targets = 5;
  unik::GridGeometry grid;
  unik::SensorModel sensor;
  double speed_mps = 2.0;           // [m/s] robot travel speed
  double sensing_duration_s = 1.0;  // [s] time to sense once at the action cell
  double time_scale = 0.0;          // simulated seconds per wall second; 0: as fast as possible
  bool lockstep = true;             // process events only once every belief caught up
  bool wait_for_robot_beliefs = true;            // lockstep waits on robot_<i>/<belief topic>
  std::vector<std::string> extra_belief_topics;  // lockstep also waits on these
  int max_measurements = 0;         // team budget; 0: unlimited
  double start_delay_s = 0.0;       // [s] wall time before the first event
  double tf_rate_hz = 20.0;
  double marker_rate_hz = 2.0;
  double stall_warning_s = 10.0;    // [s] warn when lockstep waits this long
  double resend_period_s = 0.5;     // [s] lockstep: resend a measurement a belief still misses
  double warn_period_s = 5.0;       // [s] rate limit of repeated warnings
  std::string map_frame = "map";
  std::string robot_prefix = "robot_";  // robot i lives in namespace <prefix><i>, frames <prefix><i>/...
  std::string base_frame = "base_link";
  std::string camera_frame = "camera_link";
  std::string camera_optical_frame = "camera_optical_frame";
  double camera_x_m = 0.2;  // [m] camera ahead of base_link
  double camera_z_m = 1.5;  // [m] camera above base_link
  TopicParams action{topics::kAction, 10, false};
  TopicParams belief{topics::kBelief, 10, false};
  TopicParams measurements{topics::kMeasurements, 100, false};
  TopicParams robot_state{topics::kRobotState, 10, true};
  TopicParams ground_truth{topics::kGroundTruth, 1, true};
  TopicParams ground_truth_markers{topics::kGroundTruthMarkers, 1, true};
  TopicParams robot_markers{topics::kRobotMarkers, 2, false};
  // world/sensor: "simulated" senses with unik_core's SimulatedSensor and
  // publishes the measurement; "camera" renders each robot's RGB-D view at
  // the action cell for its detector_node, which publishes the measurement.
  std::string sensor_mode = "simulated";
  SimCameraParams camera;  // world/camera/*, world/publishers/camera_*
};
// agents, seed, grid/*, sensor/*, world/*.
WorldParams loadWorldParams(ParamReader& reader);

// The parameter groups each node reads (for ParamReader::unreadParameters).
const std::vector<std::string>& estimatorGroups();
const std::vector<std::string>& plannerGroups();
const std::vector<std::string>& worldGroups();

}  // namespace unik::node
