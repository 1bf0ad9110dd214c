#pragma once
// The simulated robot base behind sim_base_node (ROS-free): drives to a goal
// along a straight line at a fixed speed, turning at a fixed rate (towards
// the travel direction while driving, to the goal's yaw at the end), and
// fails goals like a navigation stack: goals into blocked cells are aborted
// (no path), goals into rejected cells are refused, and any goal is aborted
// part of the way with a set probability. Time is simulated [s].
#include <cstdint>
#include <string>
#include <utility>
#include <vector>

#include "unik_search/core/grid.hpp"
#include "unik_search/core/mission_executive.hpp"
#include "unik_search/core/rng.hpp"

namespace unik {

struct SimBaseParams {
  double speed_mps = 1.0;               // [m/s]
  double turn_rate_rad_s = 1.0;         // [rad/s]
  double abort_probability = 0.0;       // per goal, in [0, 1]
  double plan_delay_s = 0.2;            // [s] before a goal into a blocked cell is aborted
  std::vector<int> blocked_cells;       // goals into these are ABORTED ("no path")
  std::vector<int> rejected_cells;      // goals into these are REJECTED at once
  uint64_t seed = 0;                    // stream of the random aborts
  std::string validate(const GridGeometry& grid) const;
};

enum class BaseEvent { kNone, kSucceeded, kAborted };

class SimBase {
 public:
  SimBase(const GridGeometry& grid, const SimBaseParams& params, const PlanarPose& start);

  // A new goal at now_s (preempts the active one). Empty: accepted; else
  // why it is rejected (the robot then stops).
  std::string setGoal(const PlanarPose& goal, double now_s);
  void cancel();  // stop where it is
  // Moves to now_s; returns how the active goal ended, if it did, with *why.
  BaseEvent advance(double now_s, std::string* why);

  bool active() const { return active_; }
  const PlanarPose& pose() const { return pose_; }
  double linearSpeed() const { return moving_ ? params_.speed_mps : 0.0; }  // [m/s] at the last step
  double angularSpeed() const { return angular_; }                          // [rad/s] at the last step
  // Blocked by blocked_cells or by the latest map (setMapBlocked).
  bool blocked(int cell) const;
  // The cells the navigation map blocks (replaces the previous map's); goals
  // sent from now on into them are ABORTED like blocked_cells.
  void setMapBlocked(std::vector<int> cells) { map_blocked_ = std::move(cells); }
  const std::vector<int>& mapBlocked() const { return map_blocked_; }
  uint64_t goals() const { return goals_; }

 private:
  GridGeometry grid_;
  SimBaseParams params_;
  std::vector<int> map_blocked_;
  Rng rng_;
  PlanarPose pose_;
  PlanarPose goal_;
  bool active_ = false;
  bool moving_ = false;
  double angular_ = 0.0;
  double now_s_ = 0.0;
  double fail_at_remaining_m_ = -1.0;  // random abort when this close to the goal; < 0: none
  double abort_at_s_ = -1.0;           // blocked goal: aborted at this time
  uint64_t goals_ = 0;
};

}  // namespace unik
