#pragma once
// The simulated world behind world_node (ROS-free): ground truth from a seed,
// J robots that travel between cell centres at a fixed speed, and unik_core's
// SimulatedSensor. Time is simulated [s]; the node decides how it advances.
#include <cstdint>
#include <string>
#include <vector>

#include "unik_search/core/action.hpp"
#include "unik_search/core/measurement.hpp"
#include "unik_search/core/rng.hpp"
#include "unik_search/core/sensor.hpp"
#include "unik_search/core/world.hpp"

namespace unik {

enum class RobotPhase { kIdle, kMoving, kDone };

struct SimRobot {
  RobotPhase phase = RobotPhase::kIdle;
  int cell = 0;       // where it is, or (moving) the cell it left
  SensingAction action;   // the pending action, or the last one
  bool has_acted = false;       // `action` is set
  double start_s = 0.0;   // [s] when the pending action started
  double arrive_s = 0.0;  // [s] when it reaches the action's cell
  double done_s = 0.0;    // [s] when it has sensed there
  uint32_t actions_completed = 0;
  uint64_t next_sequence = 0;
  std::vector<int> path;  // visited cells, from the start cell
};

struct Pose2D {
  double x_m = 0.0;
  double y_m = 0.0;
  double yaw_rad = 0.0;  // REP-103: 0 = east, counter-clockwise positive
};

struct SimWorldParams {
  int agents = 1;
  uint64_t seed = 0;
  double speed_mps = 2.0;           // [m/s]
  double sensing_duration_s = 1.0;  // [s]
  int max_measurements = 0;         // team budget; 0: unlimited
  // -1: simulate every robot. Else only this one (a robot on its own master,
  // as in a field test): the others are never commanded and never sense, it
  // senses from its own random stream, and the budget is its own.
  int only_robot = -1;
};

class SimWorld {
 public:
  // The world of `seed` as unik_sim builds trial 0 of it:
  // World::random(grid, targets, Rng(worldSeed(seed, targets, 0))).
  static World worldFromSeed(const GridGeometry& grid, int targets, uint64_t seed);
  // Start cell of each robot, uniform on the grid from stream (seed, 3, robot)
  // as in unik_core's team simulation.
  static std::vector<int> startCells(const GridGeometry& grid, int agents, uint64_t seed);

  SimWorld(const World& world, const SensorModel& sensor, const SimWorldParams& params);

  // Starts `robot` on `action` at time now_s. Empty on success, else why it
  // was refused (robot busy or done, action off the grid or infeasible).
  std::string command(int robot, const SensingAction& action, double now_s);

  // The moving robot that finishes first (ties: lowest id), or -1.
  int nextRobot() const;
  double nextTime() const;  // its done_s; +inf when none
  // Finishes nextRobot()'s action: it stands in the action's cell, senses,
  // and becomes idle (or every robot becomes done once the budget is spent).
  Measurement completeNext();

  // No simulated robot waits for an action (each is moving or done).
  bool allCommanded() const;
  // Whether robot j is simulated here (see SimWorldParams::only_robot).
  bool serves(int j) const { return params_.only_robot < 0 || j == params_.only_robot; }
  bool budgetSpent() const;
  uint32_t measurementsTaken() const { return taken_; }
  const std::vector<uint32_t>& measurementsPerRobot() const { return per_robot_; }
  Pose2D poseAt(int robot, double now_s) const;

  const World& world() const { return sensor_.world(); }
  const ActionSet& actions() const { return actions_; }
  const std::vector<SimRobot>& robots() const { return robots_; }
  const std::vector<int>& startCellList() const { return start_cells_; }
  const SimWorldParams& params() const { return params_; }

 private:
  SimWorldParams params_;
  SimulatedSensor sensor_;
  ActionSet actions_;
  Rng sensor_rng_;
  std::vector<SimRobot> robots_;
  std::vector<int> start_cells_;
  std::vector<uint32_t> per_robot_;
  uint32_t taken_ = 0;
};

}  // namespace unik
