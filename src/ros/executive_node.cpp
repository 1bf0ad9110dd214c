#include "unik_search/ros/executive_node.hpp"

#include <cmath>
#include <limits>

#include <diagnostic_msgs/DiagnosticStatus.h>
#include <unik_search/MeasureRequest.h>
#include <unik_search/MissionState.h>
#include <unik_search/RobotState.h>

#include "unik_search/ros/conversions.hpp"

namespace unik::node {

namespace {

constexpr double kDegToRad = M_PI / 180.0;

constexpr int kRefusedActionKey = 1;
constexpr int kNoTfKey = 2;
constexpr int kNoServerKey = 3;
constexpr int kBadReplyKey = 4;

uint8_t toMessageState(unik::MissionState s) {
  switch (s) {
    case unik::MissionState::kIdle: return unik_search::MissionState::IDLE;
    case unik::MissionState::kDriving: return unik_search::MissionState::DRIVING;
    case unik::MissionState::kSensing: return unik_search::MissionState::SENSING;
    case unik::MissionState::kPaused: return unik_search::MissionState::PAUSED;
    case unik::MissionState::kDone: return unik_search::MissionState::DONE;
    case unik::MissionState::kFailed: return unik_search::MissionState::FAILED;
    case unik::MissionState::kDeclared: return unik_search::MissionState::DECLARED;
  }
  return unik_search::MissionState::FAILED;
}

}  // namespace

const std::vector<std::string>& executiveGroups() {
  static const std::vector<std::string> groups = {"grid", "executive"};
  return groups;
}

ExecutiveNodeParams loadExecutiveParams(ParamReader& reader) {
  ExecutiveNodeParams p;
  readRobotInTeam(reader, &p.robot_id, &p.team_size, 0, false);
  p.grid = readGrid(reader);
  unik::ExecutiveParams& m = p.mission;
  reader.getInRange("executive/position_tolerance", &m.position_tolerance_m, 1e-3, 1e6);
  double yaw_deg = m.yaw_tolerance_rad / kDegToRad;
  reader.getInRange("executive/yaw_tolerance_deg", &yaw_deg, 0.1, 180.0);
  m.yaw_tolerance_rad = yaw_deg * kDegToRad;
  reader.getInRange("executive/settle_time", &m.settle_time_s, 0.0, 600.0);
  reader.getInRange("executive/expected_speed", &m.expected_speed_mps, 1e-3, 1e4);
  reader.getInRange("executive/timeout_factor", &m.timeout_factor, 1.0, 1000.0);
  reader.getInRange("executive/timeout_margin", &m.timeout_margin_s, 0.0, 1e5);
  reader.getInRange("executive/progress_window", &m.progress_window_s, 0.1, 1e5);
  reader.getInRange("executive/progress_min", &m.progress_min_m, 0.0, 1e4);
  reader.getInRange("executive/goal_attempts", &m.goal_attempts, 1, 100);
  reader.getInRange("executive/max_consecutive_failures", &m.max_consecutive_failures, 1, 100000);
  reader.getInRange("executive/sensing_timeout", &m.sensing_timeout_s, 0.01, 3600.0);
  reader.getInRange("executive/decision_timeout", &m.decision_timeout_s, 0.0, 1e6);
  reader.getInRange("executive/max_measurements", &m.max_measurements, 0, std::numeric_limits<int>::max());
  reader.getInRange("executive/max_duration", &m.max_duration_s, 0.0, 1e7);
  reader.get("executive/return_home", &m.return_home);
  reader.get("executive/stop_at_declaration", &p.stop_at_declaration);
  reader.getNonEmpty("executive/move_base_action", &p.move_base_action);
  reader.getNonEmpty("executive/frames/map", &p.map_frame);
  reader.getNonEmpty("executive/frames/base_link", &p.base_frame);
  reader.getInRange("executive/rate", &p.rate_hz, 1.0, 1000.0);
  reader.getInRange("executive/tf_timeout", &p.tf_timeout_s, 0.01, 60.0);
  reader.getInRange("executive/state_period", &p.state_period_s, 0.05, 60.0);
  reader.getAtLeast("executive/warn_period", &p.warn_period_s, 0.0);
  p.action = readTopic(reader, "executive/subscribers/action", p.action);
  p.measure_reply = readTopic(reader, "executive/subscribers/measure_reply", p.measure_reply);
  p.operator_commands = readTopic(reader, "executive/subscribers/operator_commands", p.operator_commands);
  p.belief = readTopic(reader, "executive/subscribers/belief", p.belief);
  p.robot_state = readTopic(reader, "executive/publishers/robot_state", p.robot_state);
  p.mission_state = readTopic(reader, "executive/publishers/mission_state", p.mission_state);
  p.measure_request = readTopic(reader, "executive/publishers/measure_request", p.measure_request);
  const std::string error = m.validate();
  if (!error.empty()) reader.fail("executive", error);
  return p;
}

ExecutiveNode::ExecutiveNode(ros::NodeHandle& private_nh)
    : private_nh_(private_nh),
      params_(loadNodeParams(private_nh, loadExecutiveParams, executiveGroups())),
      mission_(params_.grid, params_.mission),
      t0_(std::chrono::steady_clock::now()),
      limiter_(params_.warn_period_s),
      tf_listener_(tf_buffer_),
      diagnostics_(nh_, private_nh_) {
  // No spin thread: goal callbacks come through the node's callback queue.
  move_base_ = std::make_unique<MoveBaseClient>(nh_, params_.move_base_action, false);
  robot_state_pub_ = advertise<unik_search::RobotState>(nh_, params_.robot_state);
  mission_state_pub_ = advertise<unik_search::MissionState>(nh_, params_.mission_state);
  request_pub_ = advertise<unik_search::MeasureRequest>(nh_, params_.measure_request);
  action_sub_ = nh_.subscribe(params_.action.topic, static_cast<uint32_t>(params_.action.queue_size),
                              &ExecutiveNode::onAction, this, ros::TransportHints().tcpNoDelay());
  reply_sub_ = nh_.subscribe(params_.measure_reply.topic, static_cast<uint32_t>(params_.measure_reply.queue_size),
                             &ExecutiveNode::onReply, this, ros::TransportHints().tcpNoDelay());
  belief_sub_ = nh_.subscribe(params_.belief.topic, static_cast<uint32_t>(params_.belief.queue_size),
                              &ExecutiveNode::onBelief, this);
  operator_sub_ = nh_.subscribe(params_.operator_commands.topic,
                                static_cast<uint32_t>(params_.operator_commands.queue_size),
                                &ExecutiveNode::onOperatorCommand, this, ros::TransportHints().tcpNoDelay());
  pause_srv_ = private_nh_.advertiseService<std_srvs::Trigger::Request, std_srvs::Trigger::Response>(
      "pause", [this](std_srvs::Trigger::Request&, std_srvs::Trigger::Response& res) {
        return operatorCall("pause", res);
      });
  resume_srv_ = private_nh_.advertiseService<std_srvs::Trigger::Request, std_srvs::Trigger::Response>(
      "resume", [this](std_srvs::Trigger::Request&, std_srvs::Trigger::Response& res) {
        return operatorCall("resume", res);
      });
  abort_srv_ = private_nh_.advertiseService<std_srvs::Trigger::Request, std_srvs::Trigger::Response>(
      "abort", [this](std_srvs::Trigger::Request&, std_srvs::Trigger::Response& res) {
        return operatorCall("abort", res);
      });
  result_timer_ = nh_.createWallTimer(ros::WallDuration(0.001), [this](const ros::WallTimerEvent&) { handleGoalResult(); },
                                      /*oneshot=*/true, /*autostart=*/false);
  timer_ = nh_.createWallTimer(ros::WallDuration(1.0 / params_.rate_hz),
                               [this](const ros::WallTimerEvent&) { onTimer(); });
  diagnostics_.setHardwareID("robot_" + std::to_string(params_.robot_id));
  diagnostics_.add("executive", this, &ExecutiveNode::diagnose);
  diagnostics_timer_ = nh_.createWallTimer(ros::WallDuration(1.0),
                                           [this](const ros::WallTimerEvent&) { diagnostics_.update(); });
  ROS_INFO("executive for robot %d: move_base action '%s', tf %s -> %s, tolerance %.3g m / %.3g deg, "
           "settle %.3g s, %d goal attempts per action",
           params_.robot_id, nh_.resolveName(params_.move_base_action).c_str(), params_.map_frame.c_str(),
           params_.base_frame.c_str(), params_.mission.position_tolerance_m,
           params_.mission.yaw_tolerance_rad / kDegToRad, params_.mission.settle_time_s,
           params_.mission.goal_attempts);
}

ExecutiveNode::~ExecutiveNode() {
  // Never leave the base driving to a goal nobody watches.
  if (goal_active_ && move_base_) move_base_->cancelGoal();
}

double ExecutiveNode::now() const {
  return std::chrono::duration<double>(std::chrono::steady_clock::now() - t0_).count();
}

void ExecutiveNode::warn(int key, const std::string& text) {
  uint64_t suppressed = 0;
  if (limiter_.allow(key, now(), &suppressed)) {
    ROS_WARN("robot %d: %s [%lu suppressed]", params_.robot_id, text.c_str(), static_cast<unsigned long>(suppressed));
  }
}

bool ExecutiveNode::lookupPose(unik::PlanarPose* pose, std::string* error) {
  geometry_msgs::TransformStamped t;
  try {
    t = tf_buffer_.lookupTransform(params_.map_frame, params_.base_frame, ros::Time(0));
  } catch (const tf2::TransformException& e) {
    *error = e.what();
    return false;
  }
  const double age = (ros::Time::now() - t.header.stamp).toSec();
  if (age > params_.tf_timeout_s) {
    *error = "the latest transform is " + std::to_string(age) + " s old (executive/tf_timeout " +
             std::to_string(params_.tf_timeout_s) + " s)";
    return false;
  }
  geometry_msgs::Pose p;
  p.orientation = t.transform.rotation;
  pose->x_m = t.transform.translation.x;
  pose->y_m = t.transform.translation.y;
  pose->yaw_rad = yawOf(p);
  return true;
}

void ExecutiveNode::onTimer() {
  const double t = now();
  unik::PlanarPose pose;
  std::string tf_error;
  const bool have_pose = lookupPose(&pose, &tf_error);
  if (have_pose) {
    last_pose_s_ = t;
    mission_.onPose(pose, t);
  } else {
    if (last_pose_s_ >= 0.0 && t - last_pose_s_ > params_.tf_timeout_s) mission_.clearPose();
    if (mission_.state() == unik::MissionState::kDriving || mission_.state() == unik::MissionState::kSensing ||
        !mission_.awaitingDecision()) {
      warn(kNoTfKey, "no pose from tf " + params_.map_frame + " -> " + params_.base_frame + ": " + tf_error);
    }
  }
  if (!mission_.awaitingDecision() && mission_.state() == unik::MissionState::kIdle) {
    // Not started: wait for the robot's pose and for move_base.
    std::string waiting;
    if (!have_pose) {
      waiting = "the robot's pose (tf " + params_.map_frame + " -> " + params_.base_frame + ")";
    } else if (!move_base_->isServerConnected()) {
      waiting = "the move_base action server " + nh_.resolveName(params_.move_base_action);
      warn(kNoServerKey, "waiting for " + waiting);
    }
    if (waiting != waiting_for_) {
      waiting_for_ = waiting;
      publishStates();
    }
    if (!waiting.empty()) return;
    apply(mission_.start(pose, t));
    ROS_INFO("robot %d: mission started at (%.2f, %.2f) m, cell %d", params_.robot_id, pose.x_m, pose.y_m,
             mission_.currentCell());
  }
  apply(mission_.tick(t));
  if (t - last_state_pub_s_ >= params_.state_period_s) publishStates();
}

void ExecutiveNode::onAction(const unik_search::SensingAction::ConstPtr& msg) {
  unik::SensingAction action;
  if (!fromMessage(*msg, &action)) {
    warn(kRefusedActionKey, "ignored an action with cell " + std::to_string(msg->cell) + ", heading " +
                                std::to_string(static_cast<int>(msg->heading)) + ": not a valid action");
    return;
  }
  std::string why;
  const unik::Commands commands = mission_.onAction(action, now(), &why);
  if (!why.empty()) {
    warn(kRefusedActionKey, "ignored the action at cell " + std::to_string(action.cell) + ": " + why);
    return;
  }
  ROS_DEBUG("robot %d: action cell %d looking %s", params_.robot_id, action.cell, unik::toString(action.heading));
  apply(commands);
}

void ExecutiveNode::onReply(const unik_search::MeasureReply::ConstPtr& msg) {
  if (msg->robot_id != params_.robot_id) {
    warn(kBadReplyKey, "ignored a measure reply for robot " + std::to_string(msg->robot_id));
    return;
  }
  if (!request_pending_ || msg->request_id != request_id_) return;  // late, or another executive's
  request_pending_ = false;
  apply(mission_.onMeasurement(msg->success, msg->reason, now()));
}

void ExecutiveNode::onGoalDone(uint64_t generation, const actionlib::SimpleClientGoalState& state,
                               const move_base_msgs::MoveBaseResultConstPtr&) {
  if (generation != goal_generation_) return;
  goal_active_ = false;
  unik::GoalOutcome outcome = unik::GoalOutcome::kLost;
  switch (state.state_) {
    case actionlib::SimpleClientGoalState::SUCCEEDED: outcome = unik::GoalOutcome::kSucceeded; break;
    case actionlib::SimpleClientGoalState::ABORTED: outcome = unik::GoalOutcome::kAborted; break;
    case actionlib::SimpleClientGoalState::REJECTED: outcome = unik::GoalOutcome::kRejected; break;
    default: outcome = unik::GoalOutcome::kLost; break;
  }
  std::string detail = state.getText();
  if (detail.empty()) detail = state.toString();
  // Handled from the timer: a goal sent (a retry) from inside actionlib's
  // done callback replaces the callback that is running.
  goal_result_ = GoalResult{outcome, detail};
  result_timer_.stop();
  result_timer_.start();
}

void ExecutiveNode::handleGoalResult() {
  if (!goal_result_) return;
  const GoalResult result = *goal_result_;
  goal_result_.reset();
  const double t = now();
  if (result.outcome == unik::GoalOutcome::kSucceeded) {
    // Arrival is judged on tf (after settle_time), not on the base's word.
    unik::PlanarPose pose;
    std::string error;
    if (lookupPose(&pose, &error)) {
      mission_.onPose(pose, t);
    } else {
      mission_.clearPose();
    }
  }
  apply(mission_.onGoalResult(result.outcome, result.detail, t));
}

void ExecutiveNode::onFeedback(uint64_t generation, const move_base_msgs::MoveBaseFeedbackConstPtr& feedback) {
  if (generation != goal_generation_) return;
  ++feedback_count_;
  last_feedback_ = {feedback->base_position.pose.position.x, feedback->base_position.pose.position.y,
                    yawOf(feedback->base_position.pose)};
}

void ExecutiveNode::apply(const unik::Commands& commands) {
  if (commands.cancel_goal && (goal_active_ || goal_result_)) {
    goal_result_.reset();  // the executive has moved on from that goal
    ++goal_generation_;  // its result no longer matters
    goal_active_ = false;
    move_base_->cancelGoal();
  }
  if (commands.send_goal) {
    move_base_msgs::MoveBaseGoal goal;
    goal.target_pose.header.stamp = ros::Time::now();
    goal.target_pose.header.frame_id = params_.map_frame;
    goal.target_pose.pose = planarPose(commands.send_goal->x_m, commands.send_goal->y_m, commands.send_goal->yaw_rad);
    const uint64_t generation = ++goal_generation_;
    goal_result_.reset();  // of the goal this one replaces
    goal_active_ = true;
    move_base_->sendGoal(
        goal,
        [this, generation](const actionlib::SimpleClientGoalState& state,
                           const move_base_msgs::MoveBaseResultConstPtr& result) {
          onGoalDone(generation, state, result);
        },
        MoveBaseClient::SimpleActiveCallback(),
        [this, generation](const move_base_msgs::MoveBaseFeedbackConstPtr& feedback) {
          onFeedback(generation, feedback);
        });
    if (!move_base_->isServerConnected()) {
      warn(kNoServerKey, "sent a goal but the move_base action server " +
                             nh_.resolveName(params_.move_base_action) +
                             " is not connected: the goal timeout will end it");
    }
  }
  if (commands.measure) {
    unik_search::MeasureRequest request;
    request.header.stamp = ros::Time::now();
    request.header.frame_id = params_.map_frame;
    request.robot_id = params_.robot_id;
    request.request_id = ++request_id_;
    toMessage(*commands.measure, params_.grid, &request.action);
    request.position_tolerance = params_.mission.position_tolerance_m;
    request.yaw_tolerance = params_.mission.yaw_tolerance_rad;
    request.timeout = params_.mission.sensing_timeout_s;
    if (request_pub_.getNumSubscribers() == 0) {
      // Nobody would answer: fail now, with the reason, rather than after the timeout.
      const unik::Commands next =
          mission_.onMeasurement(false, "no sensor subscribes to " + request_pub_.getTopic() +
                                            " (detector_node in triggered mode, or sim_base_node)",
                                 now());
      ROS_WARN("robot %d: %s", params_.robot_id, mission_.reason().c_str());
      apply(next);
      return;
    }
    request_pending_ = true;
    request_pub_.publish(request);
  }
  if (commands.state_changed) {
    if (mission_.state() == unik::MissionState::kFailed || mission_.state() == unik::MissionState::kDone) {
      ROS_INFO("robot %d: mission %s: %s", params_.robot_id, unik::toString(mission_.state()),
               mission_.reason().c_str());
    } else if (!mission_.reason().empty()) {
      ROS_INFO("robot %d: %s: %s", params_.robot_id, unik::toString(mission_.state()), mission_.reason().c_str());
    }
    publishStates();
  }
}

bool ExecutiveNode::operatorCall(const char* what, std_srvs::Trigger::Response& response) {
  unik::Commands commands;
  std::string why;
  const std::string name(what);
  const double t = now();
  bool ok = false;
  if (name == "pause") ok = mission_.pause(t, &commands, &why);
  if (name == "resume") ok = mission_.resume(t, &commands, &why);
  if (name == "abort") ok = mission_.abort(t, &commands, &why);
  response.success = ok;
  response.message = ok ? std::string("mission ") + unik::toString(mission_.state()) : why;
  ROS_INFO("robot %d: operator %s: %s", params_.robot_id, what, response.message.c_str());
  apply(commands);
  if (ok && name == "abort" && goal_active_) move_base_->cancelGoal();
  return true;
}

void ExecutiveNode::onBelief(const unik_search::Belief::ConstPtr& msg) {
  // The estimator applies the stopping rule (mission/declare_delta); the
  // executive acts on its verdict once.
  if (!params_.stop_at_declaration || !msg->declared || mission_.declared() || declaration_seen_) return;
  unik::Commands commands;
  std::string why;
  if (mission_.declare(now(), &commands, &why)) {
    declaration_seen_ = true;
    ROS_INFO("robot %d: the belief declared the search complete after %u measurements (P(done) %.4f): %s",
             params_.robot_id, msg->measurements_at_declaration, msg->probability_done, mission_.reason().c_str());
  } else if (mission_.state() != unik::MissionState::kSensing) {
    declaration_seen_ = true;  // not started, terminal, or the operator overrode an earlier one
    ROS_INFO("robot %d: the belief declared the search complete; the mission goes on: %s", params_.robot_id,
             why.c_str());
  }
  apply(commands);
}

void ExecutiveNode::onOperatorCommand(const unik_search::OperatorCommand::ConstPtr& msg) {
  if (msg->robot_id != unik_search::OperatorCommand::ALL_ROBOTS && msg->robot_id != params_.robot_id) return;
  const char* what = msg->command == unik_search::OperatorCommand::PAUSE    ? "pause"
                     : msg->command == unik_search::OperatorCommand::RESUME ? "resume"
                     : msg->command == unik_search::OperatorCommand::ABORT  ? "abort"
                                                                            : nullptr;
  if (!what) return;
  std_srvs::Trigger::Response response;
  operatorCall(what, response);
}

void ExecutiveNode::publishStates() {
  last_state_pub_s_ = now();
  const unik::ExecutiveCounters& c = mission_.counters();
  const std::optional<unik::PlanarPose> pose = mission_.pose();
  unik_search::RobotState state;
  state.header.stamp = ros::Time::now();
  state.header.frame_id = params_.map_frame;
  state.robot_id = params_.robot_id;
  const unik::MissionState s = mission_.state();
  const bool started = mission_.awaitingDecision() || s != unik::MissionState::kIdle;
  if (s == unik::MissionState::kDone || s == unik::MissionState::kFailed || s == unik::MissionState::kDeclared) {
    state.state = unik_search::RobotState::DONE;  // the planner decides no more for it
  } else if (s == unik::MissionState::kIdle && started) {
    state.state = unik_search::RobotState::IDLE;
  } else {
    state.state = unik_search::RobotState::MOVING;  // busy, paused, or not started yet
  }
  state.cell = mission_.currentCell();
  if (pose) state.pose = planarPose(pose->x_m, pose->y_m, pose->yaw_rad);
  state.actions_completed = c.actions_finished;
  // The next decision must at least include this robot's own measurements.
  state.required_measurements.assign(static_cast<size_t>(params_.team_size), 0);
  state.required_measurements[static_cast<size_t>(params_.robot_id)] = c.measurements;
  state.unreachable_cells = mission_.unreachableCells();
  robot_state_pub_.publish(state);

  unik_search::MissionState m;
  m.header = state.header;
  m.robot_id = params_.robot_id;
  m.state = toMessageState(s);
  m.state_name = unik::toString(s);
  m.reason = started ? mission_.reason() : "waiting for " + waiting_for_;
  if (const std::optional<unik::SensingAction> a = mission_.currentAction()) {
    m.has_action = true;
    toMessage(*a, params_.grid, &m.action);
  }
  m.actions_received = c.actions_received;
  m.goals_sent = c.goals_sent;
  m.goals_succeeded = c.goals_succeeded;
  m.goals_aborted = c.goals_aborted;
  m.goals_rejected = c.goals_rejected;
  m.goals_timed_out = c.goals_timed_out;
  m.arrivals = c.arrivals;
  m.measurements = c.measurements;
  m.sensing_failures = c.sensing_failures;
  m.unreachable_cells = mission_.unreachableCells();
  for (const unik::SensedAction& sensed : mission_.sensed()) {
    unik_search::SensingAction a;
    toMessage(sensed.action, params_.grid, &a);
    m.sensed.push_back(a);
  }
  mission_state_pub_.publish(m);
}

void ExecutiveNode::diagnose(diagnostic_updater::DiagnosticStatusWrapper& status) {
  const unik::MissionState s = mission_.state();
  const uint8_t level = s == unik::MissionState::kFailed ? diagnostic_msgs::DiagnosticStatus::ERROR
                        : s == unik::MissionState::kPaused || !mission_.unreachableCells().empty()
                            ? diagnostic_msgs::DiagnosticStatus::WARN
                            : diagnostic_msgs::DiagnosticStatus::OK;
  status.summary(level, std::string(unik::toString(s)) + (mission_.reason().empty() ? "" : ": " + mission_.reason()));
  const unik::ExecutiveCounters& c = mission_.counters();
  status.add("goals sent", c.goals_sent);
  status.add("goals succeeded", c.goals_succeeded);
  status.add("goals aborted", c.goals_aborted);
  status.add("goals rejected", c.goals_rejected);
  status.add("goals timed out", c.goals_timed_out);
  status.add("arrivals", c.arrivals);
  status.add("measurements", c.measurements);
  status.add("sensing failures", c.sensing_failures);
  status.add("unreachable cells", mission_.unreachableCells().size());
  status.add("mean travel time [s]", c.goals_succeeded ? c.travel_s / c.goals_succeeded : 0.0);
  status.add("mean sensing time [s]", c.measurements ? c.sensing_s / c.measurements : 0.0);
  status.add("move_base feedback messages", feedback_count_);
}

}  // namespace unik::node
