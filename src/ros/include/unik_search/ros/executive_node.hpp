#pragma once
// executive_node: one robot's mission on a real (or simulated) base. Wires
// unik_core's MissionExecutive to ROS: the planner's `action` becomes a
// move_base goal (actionlib) at the action's cell centre with the heading's
// yaw in `map`; arrival is SUCCEEDED plus the tf pose map -> base_link within
// tolerance plus settle_time; then one MeasureRequest goes to the robot's
// sensor (detector_node triggered, or sim_base_node) and the executive waits
// for its MeasureReply. It publishes `robot_state` for the planner (the role
// world_node plays in simulation), `mission_state`, /diagnostics, and serves
// ~pause, ~resume, ~abort (std_srvs/Trigger), which the operator's commands
// (operator_commands, from lcm_bridge_node) also call. Reference:
// docs/ros_executive.md, docs/operator.md.
#include <chrono>
#include <cstdint>
#include <memory>
#include <optional>
#include <string>

#include <actionlib/client/simple_action_client.h>
#include <diagnostic_updater/diagnostic_updater.h>
#include <move_base_msgs/MoveBaseAction.h>
#include <ros/ros.h>
#include <std_srvs/Trigger.h>
#include <tf2_ros/buffer.h>
#include <tf2_ros/transform_listener.h>
#include <unik_search/Belief.h>
#include <unik_search/MeasureReply.h>
#include <unik_search/OperatorCommand.h>
#include <unik_search/SensingAction.h>

#include "unik_search/core/mission_executive.hpp"
#include "unik_search/core/measurement_ledger.hpp"
#include "unik_search/ros/node_util.hpp"
#include "unik_search/ros/params.hpp"

namespace unik::node {

struct ExecutiveNodeParams {
  int robot_id = 0;
  int team_size = 1;
  unik::GridGeometry grid;
  unik::ExecutiveParams mission;
  std::string move_base_action = "move_base";  // actionlib server name (relative: in the robot's namespace)
  std::string map_frame = "map";
  std::string base_frame = "base_link";
  double rate_hz = 20.0;               // [Hz] tf lookups, timeouts, settling
  double tf_timeout_s = 1.0;           // [s] a pose older than this counts as missing
  double state_period_s = 1.0;         // [s] robot_state / mission_state republished at least this often
  double warn_period_s = 5.0;          // [s] rate limit of repeated warnings
  TopicParams action{"action", 10, false};
  TopicParams robot_state{"robot_state", 10, true};
  TopicParams mission_state{"mission_state", 10, true};
  TopicParams measure_request{"measure_request", 10, false};
  TopicParams measure_reply{"measure_reply", 10, false};
  TopicParams operator_commands{topics::kOperatorCommands, 100, false};
  // The robot's own belief (estimator_node): its declaration stops the
  // mission (DECLARED) unless stop_at_declaration is false (a run that
  // spends a fixed budget, as scripts/field_test's).
  TopicParams belief{topics::kBelief, 10, false};
  bool stop_at_declaration = true;
};
// robot_id, team_size, grid/*, executive/*.
ExecutiveNodeParams loadExecutiveParams(ParamReader& reader);
const std::vector<std::string>& executiveGroups();

class ExecutiveNode {
 public:
  explicit ExecutiveNode(ros::NodeHandle& private_nh);
  ~ExecutiveNode();

  const unik::MissionExecutive& mission() const { return mission_; }

 private:
  using MoveBaseClient = actionlib::SimpleActionClient<move_base_msgs::MoveBaseAction>;

  double now() const;  // [s] steady clock since start
  void onTimer();
  void onAction(const unik_search::SensingAction::ConstPtr& msg);
  void onReply(const unik_search::MeasureReply::ConstPtr& msg);
  // Pause, resume or abort for this robot or all; other commands are the planner's.
  void onOperatorCommand(const unik_search::OperatorCommand::ConstPtr& msg);
  void onBelief(const unik_search::Belief::ConstPtr& msg);
  void onGoalDone(uint64_t generation, const actionlib::SimpleClientGoalState& state,
                  const move_base_msgs::MoveBaseResultConstPtr& result);
  void handleGoalResult();
  void onFeedback(uint64_t generation, const move_base_msgs::MoveBaseFeedbackConstPtr& feedback);
  bool lookupPose(unik::PlanarPose* pose, std::string* error);
  void apply(const unik::Commands& commands);
  bool operatorCall(const char* what, std_srvs::Trigger::Response& response);
  void publishStates();
  void diagnose(diagnostic_updater::DiagnosticStatusWrapper& status);
  void warn(int key, const std::string& text);

  ros::NodeHandle nh_;
  ros::NodeHandle private_nh_;
  ExecutiveNodeParams params_;
  unik::MissionExecutive mission_;
  std::chrono::steady_clock::time_point t0_;
  RateLimiter limiter_;
  tf2_ros::Buffer tf_buffer_;
  tf2_ros::TransformListener tf_listener_;
  std::unique_ptr<MoveBaseClient> move_base_;
  uint64_t goal_generation_ = 0;  // results of older goals are ignored
  bool goal_active_ = false;
  struct GoalResult {
    unik::GoalOutcome outcome;
    std::string detail;
  };
  std::optional<GoalResult> goal_result_;  // received, not yet handled
  ros::WallTimer result_timer_;
  uint32_t request_id_ = 0;       // last MeasureRequest sent
  bool request_pending_ = false;
  double last_pose_s_ = -1.0;
  double last_state_pub_s_ = -1e9;
  uint64_t feedback_count_ = 0;
  unik::PlanarPose last_feedback_;
  std::string waiting_for_;       // why the mission has not started
  ros::Publisher robot_state_pub_;
  ros::Publisher mission_state_pub_;
  ros::Publisher request_pub_;
  ros::Subscriber action_sub_;
  ros::Subscriber reply_sub_;
  ros::Subscriber operator_sub_;
  ros::Subscriber belief_sub_;
  bool declaration_seen_ = false;  // the belief's declaration was acted on (once)
  ros::ServiceServer pause_srv_;
  ros::ServiceServer resume_srv_;
  ros::ServiceServer abort_srv_;
  ros::WallTimer timer_;
  diagnostic_updater::Updater diagnostics_;
  ros::WallTimer diagnostics_timer_;
};

}  // namespace unik::node
