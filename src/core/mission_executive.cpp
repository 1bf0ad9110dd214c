#include "unik_search/core/mission_executive.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <sstream>
#include <stdexcept>

namespace unik {

namespace {

constexpr double kPi = 3.14159265358979323846;

double distance(const PlanarPose& a, const PlanarPose& b) { return std::hypot(a.x_m - b.x_m, a.y_m - b.y_m); }

std::string format(double value, int precision = 3) {
  std::ostringstream out;
  out.precision(precision);
  out << value;
  return out.str();
}

bool terminal(MissionState s) { return s == MissionState::kDone || s == MissionState::kFailed; }

}  // namespace

const char* toString(MissionState state) {
  switch (state) {
    case MissionState::kIdle: return "idle";
    case MissionState::kDriving: return "driving";
    case MissionState::kSensing: return "sensing";
    case MissionState::kPaused: return "paused";
    case MissionState::kDone: return "done";
    case MissionState::kFailed: return "failed";
    case MissionState::kDeclared: return "declared";
  }
  return "?";
}

PlanarPose actionPose(const GridGeometry& grid, const SensingAction& action) {
  const Eigen::Vector2d centre = grid.cellCenterMeters(action.cell);
  return {centre.x(), centre.y(), headingYaw(action.heading)};
}

double yawDifference(double a_rad, double b_rad) {
  const double d = std::remainder(a_rad - b_rad, 2.0 * kPi);
  return std::abs(d);
}

bool poseMatchesAction(const GridGeometry& grid, const PlanarPose& pose, const SensingAction& action,
                       double position_tolerance_m, double yaw_tolerance_rad, std::string* why) {
  const PlanarPose target = actionPose(grid, action);
  const double d = distance(pose, target);
  const double yaw = yawDifference(pose.yaw_rad, target.yaw_rad);
  if (d <= position_tolerance_m && yaw <= yaw_tolerance_rad) return true;
  if (why) {
    *why = format(d) + " m and " + format(yaw * 180.0 / kPi) + " deg from cell " + std::to_string(action.cell) +
           " looking " + toString(action.heading) + " (tolerance " + format(position_tolerance_m) + " m, " +
           format(yaw_tolerance_rad * 180.0 / kPi) + " deg)";
  }
  return false;
}

std::string ExecutiveParams::validate() const {
  auto positive = [](double v) { return std::isfinite(v) && v > 0.0; };
  auto non_negative = [](double v) { return std::isfinite(v) && v >= 0.0; };
  if (!positive(position_tolerance_m)) return "position_tolerance must be > 0 [m]";
  if (!positive(yaw_tolerance_rad) || yaw_tolerance_rad > kPi) return "yaw_tolerance must be in (0, pi] [rad]";
  if (!non_negative(settle_time_s)) return "settle_time must be >= 0 [s]";
  if (!positive(expected_speed_mps)) return "expected_speed must be > 0 [m/s]";
  if (!std::isfinite(timeout_factor) || timeout_factor < 1.0) return "timeout_factor must be >= 1";
  if (!non_negative(timeout_margin_s)) return "timeout_margin must be >= 0 [s]";
  if (!positive(progress_window_s)) return "progress_window must be > 0 [s]";
  if (!non_negative(progress_min_m)) return "progress_min must be >= 0 [m]";
  if (goal_attempts < 1) return "goal_attempts must be >= 1";
  if (max_consecutive_failures < 1) return "max_consecutive_failures must be >= 1";
  if (!positive(sensing_timeout_s)) return "sensing_timeout must be > 0 [s]";
  if (!non_negative(decision_timeout_s)) return "decision_timeout must be >= 0 [s]";
  if (max_measurements < 0) return "max_measurements must be >= 0";
  if (!non_negative(max_duration_s)) return "max_duration must be >= 0 [s]";
  return {};
}

MissionExecutive::MissionExecutive(const GridGeometry& grid, const ExecutiveParams& params)
    : grid_(grid), params_(params) {
  const std::string grid_error = grid.validate();
  if (!grid_error.empty()) throw std::invalid_argument(grid_error);
  const std::string error = params.validate();
  if (!error.empty()) throw std::invalid_argument(error);
}

int MissionExecutive::currentCell() const {
  if (!pose_) return -1;
  return grid_.cellAtMeters({pose_->x_m, pose_->y_m});
}

Commands MissionExecutive::start(const PlanarPose& pose, double now_s) {
  Commands out;
  if (started_) return out;
  started_ = true;
  start_s_ = now_s;
  start_pose_ = pose;
  pose_ = pose;
  pose_s_ = now_s;
  idle_since_s_ = now_s;
  state_ = MissionState::kIdle;
  reason_ = grid_.cellAtMeters({pose.x_m, pose.y_m}) < 0 ? "starting outside the grid: the first action drives in"
                                                         : "waiting for the planner's first action";
  out.state_changed = true;
  if (budgetSpent(now_s)) return toTerminal(MissionState::kDone, "the budget is zero");
  return out;
}

Commands MissionExecutive::onAction(const SensingAction& action, double now_s, std::string* why) {
  auto refuse = [&](const std::string& text) {
    if (why) *why = text;
    return Commands{};
  };
  if (!started_) return refuse("the mission has not started (no pose of the robot yet)");
  if (!grid_.containsIndex(action.cell)) return refuse("cell " + std::to_string(action.cell) + " is off the grid");
  if (!headingFromInt(static_cast<int>(action.heading))) return refuse("the heading is not one of 0..3");
  if (state_ == MissionState::kPaused && paused_from_ == MissionState::kIdle) {
    pending_ = action;
    ++counters_.actions_received;
    return Commands{};
  }
  if (state_ != MissionState::kIdle) {
    return refuse(std::string("the robot is ") + toString(state_) +
                  (current_ ? " (action at cell " + std::to_string(current_->cell) + ")" : std::string()));
  }
  ++counters_.actions_received;
  current_ = action;
  attempts_ = 0;
  reason_.clear();
  return sendGoal(now_s, true);
}

Commands MissionExecutive::sendGoal(double now_s, bool count_attempt) {
  Commands out;
  goal_ = returning_home_ ? *start_pose_ : actionPose(grid_, *current_);
  if (count_attempt) ++attempts_;
  ++counters_.goals_sent;
  goal_out_ = true;
  settling_ = false;
  state_ = declared_ ? MissionState::kDeclared : MissionState::kDriving;  // declared: driving home
  const double d = pose_ ? distance(*pose_, goal_) : 0.0;
  goal_sent_s_ = now_s;
  goal_deadline_s_ = now_s + params_.timeout_margin_s + params_.timeout_factor * d / params_.expected_speed_mps;
  best_distance_m_ = pose_ ? d : std::numeric_limits<double>::infinity();
  progress_since_s_ = now_s;
  out.send_goal = goal_;
  out.state_changed = true;
  return out;
}

Commands MissionExecutive::onPose(const PlanarPose& pose, double now_s) {
  pose_ = pose;
  pose_s_ = now_s;
  if (state_ == MissionState::kDriving && goal_out_) {
    const double d = distance(pose, goal_);
    // Progress: the distance fell by progress_min since the last mark.
    if (!std::isfinite(best_distance_m_) || d <= best_distance_m_ - params_.progress_min_m) {
      best_distance_m_ = d;
      progress_since_s_ = now_s;
    }
  }
  return Commands{};
}

Commands MissionExecutive::onGoalResult(GoalOutcome outcome, const std::string& detail, double now_s) {
  if (!goal_out_) return Commands{};  // a goal we cancelled ourselves, or a stale one
  goal_out_ = false;
  const std::string text = detail.empty() ? std::string() : " (" + detail + ")";
  if (returning_home_ && declared_) {
    returning_home_ = false;
    reason_ = outcome == GoalOutcome::kSucceeded ? "declared the search complete; back at the start pose, holding"
                                                 : "declared the search complete; the goal back to the start pose "
                                                   "failed" + text + ", holding";
    Commands out;
    out.state_changed = true;
    return out;
  }
  if (returning_home_) {
    returning_home_ = false;
    return toTerminal(MissionState::kDone, outcome == GoalOutcome::kSucceeded
                                               ? "budget spent; back at the start pose"
                                               : "budget spent; the goal back to the start pose failed" + text);
  }
  if (state_ != MissionState::kDriving) return Commands{};
  auto failed = [&](const std::string& why) {
    if (attempts_ < params_.goal_attempts) {
      reason_ = why + "; retrying";
      return sendGoal(now_s, true);
    }
    return failAction(why, true, now_s);
  };
  switch (outcome) {
    case GoalOutcome::kSucceeded:
      // The pose is judged after settle_time: tf may lag the base's result.
      ++counters_.goals_succeeded;
      counters_.travel_s += now_s - goal_sent_s_;
      settling_ = true;
      settle_until_s_ = now_s + params_.settle_time_s;
      return settle(now_s);
    case GoalOutcome::kAborted:
      ++counters_.goals_aborted;
      return failed("the base aborted the goal" + text);
    case GoalOutcome::kRejected:
      ++counters_.goals_rejected;
      return failed("the base rejected the goal" + text);
    case GoalOutcome::kLost:
      ++counters_.goals_aborted;
      return failed("the goal was preempted or cancelled by another client" + text);
  }
  return Commands{};
}

// After settle_time: within tolerance, sense; outside, a miss (retried, or
// the cell is given up).
Commands MissionExecutive::settle(double now_s) {
  if (now_s < settle_until_s_) return Commands{};
  settling_ = false;
  std::string miss;
  std::string off;
  if (!pose_) {
    miss = "the base reported success but the robot's pose (tf map -> base_link) is unknown";
  } else if (!returning_home_ && !poseMatchesAction(grid_, *pose_, *current_, params_.position_tolerance_m,
                                                    params_.yaw_tolerance_rad, &off)) {
    miss = "the base reported success but base_link is " + off;
  }
  if (!miss.empty()) {
    ++counters_.arrival_misses;
    if (attempts_ < params_.goal_attempts) {
      reason_ = miss + "; retrying";
      return sendGoal(now_s, true);
    }
    return failAction(miss, true, now_s);
  }
  ++counters_.arrivals;
  state_ = MissionState::kSensing;
  sensing_since_s_ = now_s;
  Commands out;
  out.measure = *current_;
  out.state_changed = true;
  return out;
}

Commands MissionExecutive::failAction(const std::string& why, bool mark_unreachable, double now_s) {
  Commands out;
  if (goal_out_) {
    out.cancel_goal = true;
    goal_out_ = false;
  }
  if (mark_unreachable && current_) {
    auto it = std::lower_bound(unreachable_.begin(), unreachable_.end(), current_->cell);
    if (it == unreachable_.end() || *it != current_->cell) unreachable_.insert(it, current_->cell);
  }
  ++consecutive_failures_;
  ++counters_.actions_finished;
  const std::string cell = current_ ? "cell " + std::to_string(current_->cell) + ": " : std::string();
  current_.reset();
  settling_ = false;
  if (consecutive_failures_ >= params_.max_consecutive_failures) {
    Commands t = toTerminal(MissionState::kFailed, "gave up after " + std::to_string(consecutive_failures_) +
                                                       " failed actions in a row; last: " + cell + why);
    t.cancel_goal = t.cancel_goal || out.cancel_goal;
    return t;
  }
  reason_ = cell + why + (mark_unreachable ? " -> marked unreachable" : "");
  state_ = MissionState::kIdle;
  idle_since_s_ = now_s;
  out.state_changed = true;
  if (declare_after_sensing_) return declareAfterSensing(now_s, out);
  return out;
}

Commands MissionExecutive::finishAction(double now_s) {
  consecutive_failures_ = 0;
  ++counters_.actions_finished;
  current_.reset();
  state_ = MissionState::kIdle;
  idle_since_s_ = now_s;
  reason_.clear();
  if (declare_after_sensing_) return declareAfterSensing(now_s, Commands{});
  if (budgetSpent(now_s)) {
    if (params_.return_home && start_pose_) {
      returning_home_ = true;
      reason_ = "budget spent: returning to the start pose";
      return sendGoal(now_s, false);
    }
    return toTerminal(MissionState::kDone, "the measurement budget is spent");
  }
  Commands out;
  out.state_changed = true;
  return out;
}

Commands MissionExecutive::toTerminal(MissionState state, const std::string& why) {
  Commands out;
  if (goal_out_) {
    out.cancel_goal = true;
    goal_out_ = false;
  }
  state_ = state;
  reason_ = why;
  current_.reset();
  pending_.reset();
  settling_ = false;
  returning_home_ = false;
  out.state_changed = true;
  return out;
}

bool MissionExecutive::budgetSpent(double now_s) const {
  if (params_.max_measurements > 0 && counters_.measurements >= static_cast<uint32_t>(params_.max_measurements)) {
    return true;
  }
  return params_.max_duration_s > 0.0 && now_s - start_s_ >= params_.max_duration_s;
}

Commands MissionExecutive::onMeasurement(bool ok, const std::string& detail, double now_s) {
  // A pause while sensing lets the requested measurement finish (it may be
  // on its way to the estimator already): it is counted, the robot stays paused.
  const bool paused_sensing = state_ == MissionState::kPaused && paused_from_ == MissionState::kSensing;
  if ((state_ != MissionState::kSensing && !paused_sensing) || !current_) return Commands{};  // late or unasked
  if (ok) {
    ++counters_.measurements;
    counters_.sensing_s += now_s - sensing_since_s_;
    sensed_.push_back({*current_, now_s});
  } else {
    ++counters_.sensing_failures;
  }
  if (paused_sensing) {
    ++counters_.actions_finished;
    if (ok) consecutive_failures_ = 0; else ++consecutive_failures_;
    current_.reset();
    paused_from_ = MissionState::kIdle;
    Commands out;
    out.state_changed = true;
    return out;
  }
  if (!ok) return failAction("no measurement: " + detail, false, now_s);
  return finishAction(now_s);
}

Commands MissionExecutive::tick(double now_s) {
  if (!started_ || terminal(state_)) return Commands{};
  if (params_.max_duration_s > 0.0 && now_s - start_s_ >= params_.max_duration_s && !returning_home_ &&
      state_ != MissionState::kPaused && !declared_) {
    const bool had_goal = goal_out_;
    goal_out_ = false;
    current_.reset();
    Commands out;
    if (params_.return_home && start_pose_) {
      returning_home_ = true;
      reason_ = "mission time spent: returning to the start pose";
      out = sendGoal(now_s, false);
    } else {
      out = toTerminal(MissionState::kDone, "the mission time of " + format(params_.max_duration_s) +
                                                " s is spent");
    }
    out.cancel_goal = out.cancel_goal || had_goal;
    return out;
  }
  if (returning_home_) {
    if (goal_out_ && now_s > goal_deadline_s_) {
      if (declared_) {
        Commands out;
        out.cancel_goal = true;
        goal_out_ = false;
        returning_home_ = false;
        reason_ = "declared the search complete; the goal back to the start pose timed out, holding";
        out.state_changed = true;
        return out;
      }
      return toTerminal(MissionState::kDone, "budget spent; the goal back to the start pose timed out");
    }
    return Commands{};
  }
  switch (state_) {
    case MissionState::kIdle:
      if (params_.decision_timeout_s > 0.0 && now_s - idle_since_s_ > params_.decision_timeout_s) {
        return toTerminal(MissionState::kFailed, "no action from the planner for " +
                                                     format(params_.decision_timeout_s) +
                                                     " s (is planner_node running? every cell unreachable?)");
      }
      return Commands{};
    case MissionState::kDriving: {
      if (settling_) return settle(now_s);
      if (!goal_out_) return Commands{};
      std::string why;
      if (now_s > goal_deadline_s_) {
        why = "no arrival within the goal timeout of " + format(goal_deadline_s_ - goal_sent_s_) + " s";
      } else if (pose_ && distance(*pose_, goal_) > params_.position_tolerance_m &&
                 now_s - progress_since_s_ > params_.progress_window_s) {
        why = "no progress: less than " + format(params_.progress_min_m) + " m closer in " +
              format(params_.progress_window_s) + " s";
      } else if (!pose_ && now_s - progress_since_s_ > params_.progress_window_s) {
        why = "no pose of the robot (tf map -> base_link) for " + format(params_.progress_window_s) + " s";
      }
      if (why.empty()) return Commands{};
      ++counters_.goals_timed_out;
      goal_out_ = false;
      Commands out;
      if (attempts_ < params_.goal_attempts) {
        reason_ = why + "; retrying";
        out = sendGoal(now_s, true);
      } else {
        out = failAction(why, true, now_s);
      }
      out.cancel_goal = true;
      return out;
    }
    case MissionState::kSensing:
      if (now_s - sensing_since_s_ > params_.sensing_timeout_s) {
        ++counters_.sensing_failures;
        return failAction("no measurement within the sensing timeout of " + format(params_.sensing_timeout_s) +
                              " s",
                          false, now_s);
      }
      return Commands{};
    case MissionState::kPaused:
      if (paused_from_ == MissionState::kSensing && now_s - sensing_since_s_ > params_.sensing_timeout_s) {
        return onMeasurement(false, "timed out", now_s);
      }
      return Commands{};
    default:
      return Commands{};
  }
}

bool MissionExecutive::pause(double now_s, Commands* out, std::string* why) {
  (void)now_s;
  *out = Commands{};
  if (!started_) {
    *why = "the mission has not started";
    return false;
  }
  if (terminal(state_)) {
    *why = std::string("the mission is ") + toString(state_);
    return false;
  }
  if (state_ == MissionState::kPaused) {
    *why = "already paused";
    return false;
  }
  if (declared_) {
    *why = "the search is declared complete (resume searches on)";
    return false;
  }
  paused_from_ = state_;
  if (goal_out_) {
    out->cancel_goal = true;
    goal_out_ = false;
  }
  settling_ = false;
  state_ = MissionState::kPaused;
  reason_ = "paused by the operator";
  out->state_changed = true;
  return true;
}

bool MissionExecutive::resume(double now_s, Commands* out, std::string* why) {
  *out = Commands{};
  if (declared_) {
    // The operator overrides the declaration: search on from here.
    if (goal_out_) {
      out->cancel_goal = true;
      goal_out_ = false;
    }
    declared_ = false;
    declaration_overridden_ = true;
    returning_home_ = false;
    state_ = MissionState::kIdle;
    idle_since_s_ = now_s;
    reason_ = "the operator resumed the search after its declaration";
    out->state_changed = true;
    return true;
  }
  if (state_ != MissionState::kPaused) {
    *why = std::string("the mission is ") + toString(state_) + ", not paused";
    return false;
  }
  reason_.clear();
  if (paused_from_ == MissionState::kSensing && current_) {
    state_ = MissionState::kSensing;  // the requested measurement is still awaited
    out->state_changed = true;
    return true;
  }
  if (returning_home_ || (paused_from_ != MissionState::kIdle && current_)) {
    // Drive (again) to the interrupted goal; a measurement cut short is retaken there.
    *out = sendGoal(now_s, false);
    return true;
  }
  state_ = MissionState::kIdle;
  idle_since_s_ = now_s;
  out->state_changed = true;
  if (pending_) {
    const SensingAction action = *pending_;
    pending_.reset();
    current_ = action;
    attempts_ = 0;
    *out = sendGoal(now_s, true);
  }
  return true;
}

Commands MissionExecutive::declareAfterSensing(double now_s, Commands so_far) {
  declare_after_sensing_ = false;
  Commands out;
  std::string why;
  declare(now_s, &out, &why);
  out.cancel_goal = out.cancel_goal || so_far.cancel_goal;
  out.state_changed = true;
  return out;
}

bool MissionExecutive::declare(double now_s, Commands* out, std::string* why) {
  *out = Commands{};
  if (!started_) {
    *why = "the mission has not started";
    return false;
  }
  if (terminal(state_) || declared_) {
    *why = std::string("the mission is ") + toString(state_);
    return false;
  }
  if (declaration_overridden_) {
    *why = "the operator resumed the search after an earlier declaration";
    return false;
  }
  if (state_ == MissionState::kSensing) {
    declare_after_sensing_ = true;  // the requested measurement is on its way: it counts
    *why = "declares once the requested measurement is in";
    return false;
  }
  if (goal_out_) {
    out->cancel_goal = true;
    goal_out_ = false;
  }
  settling_ = false;
  current_.reset();
  pending_.reset();
  declared_ = true;
  reason_ = "declared the search complete: holding";
  if (params_.return_home && start_pose_) {
    returning_home_ = true;
    reason_ = "declared the search complete: returning to the start pose";
    const bool cancel = out->cancel_goal;
    *out = sendGoal(now_s, false);
    out->cancel_goal = cancel;
    return true;
  }
  state_ = MissionState::kDeclared;
  out->state_changed = true;
  return true;
}

bool MissionExecutive::abort(double now_s, Commands* out, std::string* why) {
  (void)now_s;
  *out = Commands{};
  if (terminal(state_)) {
    *why = std::string("the mission is already ") + toString(state_);
    return false;
  }
  *out = toTerminal(MissionState::kFailed, "aborted by the operator");
  return true;
}

}  // namespace unik
