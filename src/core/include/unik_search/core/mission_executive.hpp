#pragma once
// The mission executive of one robot (ROS-free; executive_node wires it to
// move_base, tf and the sensor). It turns the planner's sensing actions into
// navigation goals, decides when the robot has arrived, asks for exactly one
// measurement there, and handles failures: retries, cells it marks
// unreachable, a give-up rule, a budget, the belief's declaration that the
// search is complete, and operator pause/resume/abort.
//
// Time is injected: every call carries now_s [s] of one monotonic clock, so
// the state machine is tested without a clock, a master or a base. Each call
// returns what the node must do next (Commands).
#include <cstdint>
#include <optional>
#include <string>
#include <vector>

#include "unik_search/core/action.hpp"
#include "unik_search/core/grid.hpp"

namespace unik {

enum class MissionState {
  kIdle,     // waiting for the planner's next action
  kDriving,  // a goal is out (or arrived and settling)
  kSensing,  // standing at the action's pose, waiting for its one measurement
  kPaused,   // operator pause: goal cancelled, robot stopped
  kDone,     // budget spent (and back at the start pose when asked)
  kFailed,   // gave up or aborted; reason() says why
  // The robot's belief declared the search complete (docs/declaration.md):
  // it holds, or drives back to its start pose (return_home), until the
  // operator resumes the search. Not terminal.
  kDeclared,
};
const char* toString(MissionState state);

// A planar pose in the map frame: [m], yaw [rad] REP-103 (0 = east, CCW).
struct PlanarPose {
  double x_m = 0.0;
  double y_m = 0.0;
  double yaw_rad = 0.0;
};

// The pose a sensing action asks for: the cell centre, yaw of the heading.
PlanarPose actionPose(const GridGeometry& grid, const SensingAction& action);
// |a - b| wrapped to [0, pi].
double yawDifference(double a_rad, double b_rad);
// Whether `pose` stands for `action`: within position_tolerance [m] of the
// cell centre and yaw_tolerance [rad] of the heading's yaw. When not, *why
// (if given) says how far off it is. Arrival checks and the sensors' "measure
// this action" checks share it.
bool poseMatchesAction(const GridGeometry& grid, const PlanarPose& pose, const SensingAction& action,
                       double position_tolerance_m, double yaw_tolerance_rad, std::string* why = nullptr);

// How a navigation goal ended (actionlib's terminal states, collapsed).
enum class GoalOutcome { kSucceeded, kAborted, kRejected, kLost };

struct ExecutiveParams {
  double position_tolerance_m = 1.0;   // [m] arrival: distance of base_link to the cell centre
  double yaw_tolerance_rad = 0.35;     // [rad] arrival: |yaw - heading yaw| (20 deg)
  double settle_time_s = 0.5;          // [s] wait after arrival before sensing (camera stops shaking)
  double expected_speed_mps = 1.0;     // [m/s] the base's typical speed, for the goal timeout
  double timeout_factor = 2.0;         // goal timeout = margin + factor * distance / expected speed
  double timeout_margin_s = 10.0;      // [s]
  double progress_window_s = 15.0;     // [s] no progress: distance to goal fell less than
  double progress_min_m = 0.5;         // [m]   this over the window -> the goal failed
  int goal_attempts = 2;               // goals sent per action before its cell is unreachable
  int max_consecutive_failures = 8;    // failed actions in a row -> kFailed (the give-up rule)
  double sensing_timeout_s = 5.0;      // [s] wait for the requested measurement
  double decision_timeout_s = 60.0;    // [s] idle without an action from the planner -> kFailed; 0: wait forever
  int max_measurements = 0;            // budget: own measurements; 0 unlimited
  double max_duration_s = 0.0;         // [s] budget: mission time from start(); 0 unlimited
  bool return_home = false;            // drive back to the start pose when the budget is spent
  // Empty when valid, else a message naming the bad field.
  std::string validate() const;
};

// What the node must do after an event. At most one goal goes out per call.
struct Commands {
  bool cancel_goal = false;                 // cancel the goal that is out
  std::optional<PlanarPose> send_goal;      // send this goal (preempts any previous one)
  std::optional<SensingAction> measure;     // request one measurement of this action
  bool state_changed = false;               // publish robot_state / mission_state
};

struct ExecutiveCounters {
  uint32_t actions_received = 0;
  uint32_t goals_sent = 0;
  uint32_t goals_succeeded = 0;   // base reported SUCCEEDED
  uint32_t goals_aborted = 0;     // ABORTED, or lost (preempted or cancelled by someone else)
  uint32_t goals_rejected = 0;
  uint32_t goals_timed_out = 0;   // timeout from distance and speed, or no progress
  uint32_t arrivals = 0;          // SUCCEEDED and within tolerance: a measurement is asked for
  uint32_t arrival_misses = 0;    // SUCCEEDED but the pose is outside the tolerance
  uint32_t measurements = 0;      // measurements the sensor delivered
  uint32_t sensing_failures = 0;  // no measurement within the timeout, or the sensor refused
  uint32_t actions_finished = 0;  // sensed or given up: each frees the planner's next decision
  double travel_s = 0.0;          // [s] summed over goals SUCCEEDED: goal sent -> result
  double sensing_s = 0.0;         // [s] summed over measurements: request -> measurement
};

// Where a measurement was taken, for the record (final_state.json).
struct SensedAction {
  SensingAction action;
  double at_s = 0.0;
};

class MissionExecutive {
 public:
  // Throws std::invalid_argument when params or grid are invalid.
  MissionExecutive(const GridGeometry& grid, const ExecutiveParams& params);

  // Starts the mission from `pose` (the start pose return_home drives back to).
  Commands start(const PlanarPose& pose, double now_s);
  // The planner's next action. Accepted only while idle (or paused, kept for
  // resume); else ignored and *why (if given) says why.
  Commands onAction(const SensingAction& action, double now_s, std::string* why = nullptr);
  // The latest pose of base_link in map (tf), and the base's own progress
  // report (move_base feedback): progress detection uses whichever is newer.
  Commands onPose(const PlanarPose& pose, double now_s);
  // The pose is no longer known (tf lost): arrival cannot be confirmed.
  void clearPose() { pose_.reset(); }
  // The outgoing goal ended; `detail` is the base's text.
  Commands onGoalResult(GoalOutcome outcome, const std::string& detail, double now_s);
  // The sensor answered the request: a measurement (ok) or a failure.
  Commands onMeasurement(bool ok, const std::string& detail, double now_s);
  // Timeouts, settling and the duration budget. Call it often (>= 10 Hz).
  Commands tick(double now_s);
  // Operator control: *why says why a request was refused (returns false).
  // pause cancels the goal (a measurement already requested still counts);
  // resume drives to the interrupted action again; abort is final (kFailed).
  bool pause(double now_s, Commands* out, std::string* why);
  bool resume(double now_s, Commands* out, std::string* why);
  bool abort(double now_s, Commands* out, std::string* why);
  // The robot's belief declared the search complete: cancels the goal and
  // holds (kDeclared), or drives back to the start pose when return_home;
  // while sensing, the requested measurement finishes first. resume() then
  // searches on, and later declarations are ignored (the operator overrode
  // the rule). False (and *why) when not started, terminal, already declared
  // or overridden.
  bool declare(double now_s, Commands* out, std::string* why);
  bool declared() const { return declared_; }

  MissionState state() const { return state_; }
  // Why the mission is in its state (failure, pause, retry, ...); may be empty.
  const std::string& reason() const { return reason_; }
  const ExecutiveCounters& counters() const { return counters_; }
  const std::vector<int>& unreachableCells() const { return unreachable_; }  // sorted
  const std::vector<SensedAction>& sensed() const { return sensed_; }
  std::optional<SensingAction> currentAction() const { return current_; }
  std::optional<PlanarPose> pose() const { return pose_; }
  // The cell the robot is in, -1 when off the grid or the pose is unknown.
  int currentCell() const;
  bool goalOut() const { return goal_out_; }
  bool returningHome() const { return returning_home_; }
  bool awaitingDecision() const { return state_ == MissionState::kIdle && started_; }
  const ExecutiveParams& params() const { return params_; }

 private:
  Commands sendGoal(double now_s, bool retry);
  Commands failAction(const std::string& why, bool mark_unreachable, double now_s);
  Commands finishAction(double now_s);  // back to idle (or done), next decision
  Commands toTerminal(MissionState state, const std::string& why);
  bool budgetSpent(double now_s) const;
  Commands settle(double now_s);
  // The declaration that came while sensing, now the measurement is in (or
  // failed); so_far: the commands of that event.
  Commands declareAfterSensing(double now_s, Commands so_far);

  GridGeometry grid_;
  ExecutiveParams params_;
  MissionState state_ = MissionState::kIdle;
  MissionState paused_from_ = MissionState::kIdle;
  std::string reason_;
  bool started_ = false;
  double start_s_ = 0.0;
  std::optional<PlanarPose> start_pose_;
  std::optional<PlanarPose> pose_;
  double pose_s_ = -1.0;
  std::optional<SensingAction> current_;
  std::optional<SensingAction> pending_;  // arrived while paused
  PlanarPose goal_;
  bool goal_out_ = false;
  bool returning_home_ = false;
  bool declared_ = false;             // kDeclared, or driving home after the declaration
  bool declare_after_sensing_ = false;  // declared while sensing: applies once the measurement is in
  bool declaration_overridden_ = false;  // the operator resumed after a declaration
  int attempts_ = 0;             // goals sent for current_
  int consecutive_failures_ = 0;
  double goal_sent_s_ = 0.0;
  double goal_deadline_s_ = 0.0;
  double best_distance_m_ = 0.0;  // closest to the goal within the progress window
  double progress_since_s_ = 0.0;
  bool settling_ = false;
  double settle_until_s_ = 0.0;
  double sensing_since_s_ = 0.0;
  double idle_since_s_ = 0.0;
  ExecutiveCounters counters_;
  std::vector<int> unreachable_;
  std::vector<SensedAction> sensed_;
};

}  // namespace unik
