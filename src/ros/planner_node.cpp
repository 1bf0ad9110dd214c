#include "unik_search/ros/planner_node.hpp"

#include <geometry_msgs/PoseStamped.h>
#include <unik_search/GetIntegrated.h>
#include <unik_search/SensingAction.h>

#include "unik_search/ros/conversions.hpp"


namespace unik::node {

namespace {

constexpr int kReplicaRejectKey = 1;
constexpr int kWrongRobotKey = 2;
constexpr int kCatchUpKey = 3;
constexpr int kNoActionKey = 4;

}  // namespace

PlannerNode::PlannerNode(ros::NodeHandle& private_nh)
    : private_nh_(private_nh),
      params_(loadNodeParams(private_nh, loadPlannerParams, plannerGroups())),
      planner_(params_.robot_id, static_cast<uint64_t>(params_.seed), params_.grid, params_.sensor.fov,
               params_.inference, params_.policy),
      limiter_(5.0),
      diagnostics_(nh_, private_nh_),
      watch_(nh_, params_.no_publisher_warning_s) {
  resetReplica(0);
  // Decide only once the robot base listens; the action is latched
  // (planner/publishers/action/latch) because the first subscriber may be a
  // recorder, not the base, and an unlatched message would be lost to it.
  action_pub_ = nh_.advertise<unik_search::SensingAction>(
      params_.action.topic, static_cast<uint32_t>(params_.action.queue_size),
      [this](const ros::SingleSubscriberPublisher&) { tryDecide(false); }, ros::SubscriberStatusCallback(),
      ros::VoidConstPtr(), params_.action.latch);
  goal_pub_ = advertise<geometry_msgs::PoseStamped>(nh_, params_.goal);
  log_client_ = nh_.serviceClient<unik_search::GetIntegrated>(params_.integrated_log_service);
  integrated_sub_ = nh_.subscribe(params_.integrated.topic, static_cast<uint32_t>(params_.integrated.queue_size),
                                  &PlannerNode::onIntegrated, this, ros::TransportHints().tcpNoDelay());
  state_sub_ = nh_.subscribe(params_.robot_state.topic, static_cast<uint32_t>(params_.robot_state.queue_size),
                             &PlannerNode::onRobotState, this, ros::TransportHints().tcpNoDelay());
  operator_sub_ = nh_.subscribe(params_.operator_commands.topic,
                                static_cast<uint32_t>(params_.operator_commands.queue_size),
                                &PlannerNode::onOperatorCommand, this, ros::TransportHints().tcpNoDelay());
  watch_.watch(integrated_sub_, "this robot's estimator_node");
  watch_.watch(state_sub_, "the robot base (world_node in simulation)");
  wait_timer_ = nh_.createWallTimer(ros::WallDuration(0.1), [this](const ros::WallTimerEvent&) { onWaitTimer(); });
  diagnostics_.setHardwareID("robot_" + std::to_string(params_.robot_id));
  diagnostics_.add("planning", this, &PlannerNode::diagnose);
  diagnostics_timer_ = nh_.createWallTimer(ros::WallDuration(1.0),
                                           [this](const ros::WallTimerEvent&) { diagnostics_.update(); });
  ROS_INFO("planner for robot %d: %s over %s, travel penalty %.3g, %zu feasible actions",
           params_.robot_id, planner_.algorithm(), unik::toString(params_.inference.method),
           params_.inference.params.planning.travel_penalty, planner_.actions().feasibleIds().size());
}

void PlannerNode::resetReplica(uint64_t epoch) {
  replica_ = std::make_unique<BeliefTracker>(params_.robot_id, params_.team_size, params_.grid,
                                             params_.sensor.fov, params_.inference);
  replica_->attachPlanner(planner_);
  epoch_ = epoch;
  next_index_ = 0;
}

void PlannerNode::apply(const unik_search::Measurement& msg) {
  unik::Measurement m;
  fromMessage(msg, &m);
  const Admission admission = replica_->offer(m, msg.boot_epoch);
  ++next_index_;
  uint64_t suppressed = 0;
  if (admission.verdict != Verdict::kAccepted &&
      limiter_.allow(kReplicaRejectKey, ros::WallTime::now().toSec(), &suppressed)) {
    ROS_ERROR("the estimator integrated robot %d's measurement %lu but this planner's replica finds "
              "it %s%s%s: do the planner's grid/sensor/inference parameters differ from the "
              "estimator's? [%lu suppressed]",
              msg.robot_id, static_cast<unsigned long>(msg.sequence), toString(admission.verdict),
              admission.verdict == Verdict::kRejected ? ": " : "",
              admission.validation.detail.c_str(), static_cast<unsigned long>(suppressed));
  }
}

void PlannerNode::onIntegrated(const unik_search::IntegratedMeasurement::ConstPtr& msg) {
  if (!have_epoch_ || msg->estimator_epoch != epoch_) {
    if (have_epoch_) ROS_WARN("the estimator restarted: rebuilding the planner's replica of its belief");
    have_epoch_ = true;
    resetReplica(msg->estimator_epoch);
  }
  if (msg->index < next_index_) return;  // already fetched through the service
  if (msg->index > next_index_ && !catchUp(msg->index)) return;
  if (msg->index != next_index_) return;
  apply(msg->measurement);
  tryDecide(false);
}

bool PlannerNode::catchUp(uint32_t up_to) {
  unik_search::GetIntegrated srv;
  srv.request.from_index = next_index_;
  srv.request.max_count = up_to > next_index_ ? up_to - next_index_ : 0;
  uint64_t suppressed = 0;
  const bool available = log_client_.waitForExistence(ros::Duration(params_.service_timeout_s));
  if (!available || !log_client_.call(srv)) {
    if (limiter_.allow(kCatchUpKey, ros::WallTime::now().toSec(), &suppressed)) {
      ROS_WARN("missed integrated measurements from index %u and the estimator's %s service did "
               "not answer; the planner waits [%lu suppressed]",
               next_index_, log_client_.getService().c_str(), static_cast<unsigned long>(suppressed));
    }
    return false;
  }
  if (!have_epoch_ || srv.response.estimator_epoch != epoch_) {
    have_epoch_ = true;
    resetReplica(srv.response.estimator_epoch);
    return catchUp(up_to);
  }
  if (srv.response.first_index != next_index_) return false;
  for (const unik_search::Measurement& m : srv.response.measurements) apply(m);
  ROS_DEBUG("caught up %zu measurements through %s", srv.response.measurements.size(),
            log_client_.getService().c_str());
  return true;
}

void PlannerNode::onRobotState(const unik_search::RobotState::ConstPtr& msg) {
  uint64_t suppressed = 0;
  if (msg->robot_id != params_.robot_id) {
    if (limiter_.allow(kWrongRobotKey, ros::WallTime::now().toSec(), &suppressed)) {
      ROS_WARN("ignoring the state of robot %d on %s: this planner is robot %d's", msg->robot_id,
               state_sub_.getTopic().c_str(), params_.robot_id);
    }
    return;
  }
  state_ = msg;
  updateExcludedCells();
  tryDecide(false);
}

void PlannerNode::onOperatorCommand(const unik_search::OperatorCommand::ConstPtr& msg) {
  const std::vector<int> cells(msg->cells.begin(), msg->cells.end());
  bool changed = false;
  if (msg->command == unik_search::OperatorCommand::NOGO_ADD) changed = no_go_.add(cells);
  if (msg->command == unik_search::OperatorCommand::NOGO_CLEAR) changed = no_go_.clear(cells);
  if (!changed) return;
  ROS_INFO("robot %d: %zu no-go cells from the operator", params_.robot_id, no_go_.cells().size());
  updateExcludedCells();
}

void PlannerNode::updateExcludedCells() {
  const std::vector<int> unreachable =
      state_ ? std::vector<int>(state_->unreachable_cells.begin(), state_->unreachable_cells.end())
             : std::vector<int>();
  if (planner_.setExcludedCells(no_go_.unionWith(unreachable)) && !unreachable.empty()) {
    ROS_INFO("robot %d: %zu cells unreachable, no action will stand in them", params_.robot_id, unreachable.size());
  }
}

void PlannerNode::onWaitTimer() {
  if (!waiting_) return;
  const double waited = (ros::WallTime::now() - waiting_since_).toSec();
  // Measurements may predate this node's subscription: ask the estimator.
  if (waited > 0.3) catchUp(0);
  tryDecide(waited >= params_.belief_wait_timeout_s);
}

void PlannerNode::tryDecide(bool timed_out) {
  if (!state_ || state_->state != unik_search::RobotState::IDLE) return;
  if (action_pub_.getNumSubscribers() == 0) return;  // the connect callback retries
  // The base restarted (its count went back): our pending action is gone.
  if (state_->actions_completed + 1 < awaiting_completion_) awaiting_completion_ = 0;
  if (state_->actions_completed < awaiting_completion_) return;  // our action is still under way
  const std::vector<uint32_t>& required = state_->required_measurements;
  if (!replica_->holds(required)) {
    if (!waiting_) {
      waiting_ = true;
      waiting_since_ = ros::WallTime::now();
    }
    if (!timed_out) return;
    const int missing = replica_->firstMissing(required);
    ROS_WARN("deciding without all required measurements: robot %d's count is %u, %u required, "
             "after waiting %.1f s (planner/belief_wait_timeout)",
             missing, replica_->measurementsPerRobot()[static_cast<size_t>(missing)],
             required[static_cast<size_t>(missing)], params_.belief_wait_timeout_s);
  }
  waiting_ = false;
  const ros::WallTime start = ros::WallTime::now();
  unik::SensingAction action;
  try {
    action = planner_.decide(replica_->estimator(), state_->cell);
  } catch (const std::runtime_error& e) {
    uint64_t suppressed = 0;
    if (limiter_.allow(kNoActionKey, ros::WallTime::now().toSec(), &suppressed)) {
      ROS_ERROR("robot %d: no decision: %s (%zu cells unreachable) [%lu suppressed]", params_.robot_id, e.what(),
                state_->unreachable_cells.size(), static_cast<unsigned long>(suppressed));
    }
    return;
  }
  const double seconds = (ros::WallTime::now() - start).toSec();
  ++decisions_;
  decide_seconds_ += seconds;
  decide_max_seconds_ = std::max(decide_max_seconds_, seconds);

  unik_search::SensingAction msg;
  if (!toMessage(action, params_.grid, &msg)) {
    ROS_ERROR("the planner chose an invalid action (cell %d, heading %d)", action.cell,
              static_cast<int>(action.heading));
    return;
  }
  awaiting_completion_ = state_->actions_completed + 1;
  action_pub_.publish(msg);
  geometry_msgs::PoseStamped goal;
  goal.header.stamp = ros::Time::now();
  goal.header.frame_id = params_.frame_id;
  goal.pose = msg.pose;
  goal_pub_.publish(goal);
  ROS_DEBUG("decision %lu: cell %d looking %s (%.1f ms, belief of %u measurements)",
            static_cast<unsigned long>(decisions_), action.cell, unik::toString(action.heading),
            1e3 * seconds, replica_->integrated());
}

void PlannerNode::diagnose(diagnostic_updater::DiagnosticStatusWrapper& status) {
  if (waiting_) {
    status.summary(diagnostic_msgs::DiagnosticStatus::WARN, "waiting for required measurements");
  } else {
    status.summary(diagnostic_msgs::DiagnosticStatus::OK, "planning");
  }
  status.add("decisions", decisions_);
  status.add("mean decision time [ms]", decisions_ ? 1e3 * decide_seconds_ / decisions_ : 0.0);
  status.add("max decision time [ms]", 1e3 * decide_max_seconds_);
  status.add("replica measurements", replica_->integrated());
  status.add("no-go cells", no_go_.cells().size());
}

}  // namespace unik::node
