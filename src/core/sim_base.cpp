#include "unik_search/core/sim_base.hpp"

#include <algorithm>
#include <cmath>

namespace unik {

namespace {
bool contains(const std::vector<int>& cells, int cell) {
  return std::find(cells.begin(), cells.end(), cell) != cells.end();
}
}  // namespace

std::string SimBaseParams::validate(const GridGeometry& grid) const {
  if (!(speed_mps > 0.0) || !std::isfinite(speed_mps)) return "speed must be > 0 [m/s]";
  if (!(turn_rate_rad_s > 0.0) || !std::isfinite(turn_rate_rad_s)) return "turn_rate must be > 0 [rad/s]";
  if (!(abort_probability >= 0.0 && abort_probability <= 1.0)) return "abort_probability must be in [0, 1]";
  if (!(plan_delay_s >= 0.0) || !std::isfinite(plan_delay_s)) return "plan_delay must be >= 0 [s]";
  for (const std::vector<int>* cells : {&blocked_cells, &rejected_cells}) {
    for (int c : *cells) {
      if (!grid.containsIndex(c)) {
        return std::string(cells == &blocked_cells ? "blocked_cells" : "rejected_cells") + ": cell " +
               std::to_string(c) + " is off the " + std::to_string(grid.width) + "x" +
               std::to_string(grid.height) + " grid";
      }
    }
  }
  return {};
}

SimBase::SimBase(const GridGeometry& grid, const SimBaseParams& params, const PlanarPose& start)
    : grid_(grid), params_(params), rng_(params.seed), pose_(start) {}

bool SimBase::blocked(int cell) const {
  return contains(params_.blocked_cells, cell) || contains(map_blocked_, cell);
}

std::string SimBase::setGoal(const PlanarPose& goal, double now_s) {
  now_s_ = std::max(now_s_, now_s);
  ++goals_;
  const int cell = grid_.cellAtMeters({goal.x_m, goal.y_m});
  // One draw per goal whatever happens to it: the stream stays aligned.
  const double draw = rng_.uniform();
  const double fraction = rng_.uniform();
  if (cell >= 0 && contains(params_.rejected_cells, cell)) {
    cancel();
    return "goal cell " + std::to_string(cell) + " is lethal in the base's map";
  }
  goal_ = goal;
  active_ = true;
  abort_at_s_ = -1.0;
  fail_at_remaining_m_ = -1.0;
  const double distance = std::hypot(goal.x_m - pose_.x_m, goal.y_m - pose_.y_m);
  if (cell >= 0 && blocked(cell)) {
    abort_at_s_ = now_s_ + params_.plan_delay_s;
  } else if (draw < params_.abort_probability) {
    fail_at_remaining_m_ = distance * fraction;  // gives up somewhere on the way
  }
  return {};
}

void SimBase::cancel() {
  active_ = false;
  moving_ = false;
  angular_ = 0.0;
}

BaseEvent SimBase::advance(double now_s, std::string* why) {
  const double dt = std::max(0.0, now_s - now_s_);
  now_s_ = std::max(now_s_, now_s);
  moving_ = false;
  angular_ = 0.0;
  if (!active_) return BaseEvent::kNone;
  if (abort_at_s_ >= 0.0) {
    if (now_s_ < abort_at_s_) return BaseEvent::kNone;
    cancel();
    const int cell = grid_.cellAtMeters({goal_.x_m, goal_.y_m});
    *why = "no path to cell " + std::to_string(cell) + ": it is blocked" +
           (contains(params_.blocked_cells, cell) ? "" : " in the map");
    return BaseEvent::kAborted;
  }
  const double dx = goal_.x_m - pose_.x_m;
  const double dy = goal_.y_m - pose_.y_m;
  const double remaining = std::hypot(dx, dy);
  const double step = params_.speed_mps * dt;
  // Turn towards the travel direction while far, to the goal yaw at the end.
  const double want_yaw = remaining > 1e-6 ? std::atan2(dy, dx) : goal_.yaw_rad;
  const double yaw_error = std::remainder(want_yaw - pose_.yaw_rad, 2.0 * M_PI);
  const double turn = std::clamp(yaw_error, -params_.turn_rate_rad_s * dt, params_.turn_rate_rad_s * dt);
  pose_.yaw_rad = std::remainder(pose_.yaw_rad + turn, 2.0 * M_PI);
  if (dt > 0.0) angular_ = turn / dt;
  if (remaining > 1e-6) {
    moving_ = true;
    double advance_m = std::min(step, remaining);
    if (fail_at_remaining_m_ >= 0.0 && remaining - advance_m <= fail_at_remaining_m_) {
      advance_m = std::max(0.0, remaining - fail_at_remaining_m_);
      pose_.x_m += dx / remaining * advance_m;
      pose_.y_m += dy / remaining * advance_m;
      cancel();
      *why = "simulated navigation failure " + std::to_string(fail_at_remaining_m_) + " m before the goal";
      return BaseEvent::kAborted;
    }
    pose_.x_m += dx / remaining * advance_m;
    pose_.y_m += dy / remaining * advance_m;
    return BaseEvent::kNone;
  }
  if (std::abs(std::remainder(goal_.yaw_rad - pose_.yaw_rad, 2.0 * M_PI)) > 1e-3) return BaseEvent::kNone;
  pose_.yaw_rad = goal_.yaw_rad;
  cancel();
  return BaseEvent::kSucceeded;
}

}  // namespace unik
