#pragma once
// The simulated team of sim_team.launch in one process, without ROS: the
// same world, random streams and lockstep order as world_node, J x
// (estimator_node + planner_node) and the observer. A ROS run of the same
// seed and parameters takes the same actions and stops at the same count;
// the tests compare the two and the benchmark measures what ROS adds.
#include <cstdint>
#include <vector>

#include "unik_search/core/sensor.hpp"
#include "unik_search/core/team_sim.hpp"
#include "unik_search/core/search_method.hpp"

namespace unik {

struct LockstepTeamConfig {
  GridGeometry grid;
  SensorModel sensor;
  int agents = 4;
  int targets = 5;
  uint64_t seed = 0;
  double speed_mps = 2.0;           // [m/s]
  double sensing_duration_s = 1.0;  // [s]
  int max_measurements = 800;
  InferenceParams inference;  // with the planners' parameters
  Policy policy = Policy::kThompson;
  bool stop_at_recovery = true;
};

struct LockstepTeamResult {
  bool recovered = false;
  uint32_t measurements = 0;  // at the first full recovery, else all taken
  std::vector<uint32_t> measurements_per_robot;
  uint64_t decisions = 0;     // actions chosen, the initial ones included
  double sim_time_s = 0.0;    // [s] simulated time of the last measurement
  double travel_m = 0.0;      // [m] distance the team travelled
};

LockstepTeamResult runLockstepTeam(const LockstepTeamConfig& config);

}  // namespace unik
