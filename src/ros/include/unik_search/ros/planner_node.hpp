#pragma once
// planner_node: when its robot is ready, picks the next sensing action from
// the latest belief (TS-UnIK for unik/lu inference, NATS-TS for nats, or
// uniformly random) and publishes it.
//
// The belief it plans from is a replica of its estimator_node's: it follows
// the estimator's integration stream (integrated_measurements) in index
// order, so it holds exactly the estimator's posterior without shipping the
// full covariance, and fills gaps from the estimator's integrated_log service.
// No action stands in a cell the base found unreachable or the operator
// marked no-go (operator_commands), from the next decision on.
#include <cstdint>
#include <memory>
#include <string>

#include <diagnostic_updater/diagnostic_updater.h>
#include <ros/ros.h>
#include <unik_search/IntegratedMeasurement.h>
#include <unik_search/OperatorCommand.h>
#include <unik_search/RobotState.h>

#include "unik_search/core/operator_observation.hpp"
#include "unik_search/core/belief_tracker.hpp"
#include "unik_search/ros/node_util.hpp"
#include "unik_search/ros/params.hpp"
#include "unik_search/core/robot_planner.hpp"

namespace unik::node {

class PlannerNode {
 public:
  explicit PlannerNode(ros::NodeHandle& private_nh);

  const PlannerParams& params() const { return params_; }
  uint64_t decisions() const { return decisions_; }

 private:
  void onIntegrated(const unik_search::IntegratedMeasurement::ConstPtr& msg);
  void onRobotState(const unik_search::RobotState::ConstPtr& msg);
  void onOperatorCommand(const unik_search::OperatorCommand::ConstPtr& msg);
  // Unreachable and no-go cells to the planner.
  void updateExcludedCells();
  void onWaitTimer();
  void resetReplica(uint64_t epoch);
  void apply(const unik_search::Measurement& msg);
  // Fetches the estimator's measurements [next_index_, up_to) (up_to 0: all).
  bool catchUp(uint32_t up_to);
  void tryDecide(bool timed_out);
  void diagnose(diagnostic_updater::DiagnosticStatusWrapper& status);

  ros::NodeHandle nh_;
  ros::NodeHandle private_nh_;
  PlannerParams params_;
  unik::RobotPlanner planner_;
  std::unique_ptr<BeliefTracker> replica_;
  bool have_epoch_ = false;
  uint64_t epoch_ = 0;
  uint32_t next_index_ = 0;  // stream index the replica expects next
  RateLimiter limiter_;
  unik_search::RobotState::ConstPtr state_;
  unik::NoGoCells no_go_;
  uint32_t awaiting_completion_ = 0;  // state.actions_completed that frees the next decision
  bool waiting_ = false;
  ros::WallTime waiting_since_;
  uint64_t decisions_ = 0;
  double decide_seconds_ = 0.0;
  double decide_max_seconds_ = 0.0;
  ros::Publisher action_pub_;
  ros::Publisher goal_pub_;
  ros::Subscriber state_sub_;
  ros::Subscriber operator_sub_;
  ros::Subscriber integrated_sub_;
  ros::ServiceClient log_client_;
  ros::WallTimer wait_timer_;
  diagnostic_updater::Updater diagnostics_;
  ros::WallTimer diagnostics_timer_;
  PublisherWatch watch_;
};

}  // namespace unik::node
