#pragma once
// One robot's action selection (ROS-free): TS-UnIK over a UnIK/LU belief,
// NATS-TS over a NATS belief, or uniformly random, with the robot's own
// random stream of the team seed. planner_node and the in-process reference
// of the simulated team (lockstep_sim.hpp) both decide through it.
#include <cstdint>
#include <optional>
#include <vector>

#include "unik_search/core/action.hpp"
#include "unik_search/core/estimator.hpp"
#include "unik_search/core/planner.hpp"
#include "unik_search/core/rng.hpp"
#include "unik_search/ros/params.hpp"

namespace unik_ros {

class RobotPlanner {
 public:
  // Throws std::invalid_argument when the grid has no feasible action.
  RobotPlanner(int robot_id, uint64_t team_seed, const unik::GridGeometry& grid,
               const unik::FovParams& fov, const InferenceParams& inference, unik::Policy policy);
  RobotPlanner(const RobotPlanner&) = delete;
  RobotPlanner& operator=(const RobotPlanner&) = delete;

  // The next action from `belief` (an estimator of the configured method)
  // for a robot standing in current_cell.
  // Throws std::runtime_error when every feasible action stands in an
  // excluded cell.
  unik::SensingAction decide(const unik::Estimator& belief, int current_cell);
  // Cells no action may stand in from now on (the robot's unreachable cells);
  // indices off the grid are ignored. Returns whether the set changed.
  bool setExcludedCells(const std::vector<int>& cells);

  const unik::ActionSet& actions() const { return actions_; }
  const char* algorithm() const;  // "TS-UnIK", "NATS-TS" or "random"

 private:
  unik::ActionSet actions_;  // the planners keep a reference: declared first
  std::optional<unik::TsUnikPlanner> ts_unik_;
  std::optional<unik::NatsTsPlanner> nats_ts_;
  std::optional<unik::OccupancyThompsonPlanner> occupancy_ts_;
  unik::Rng rng_;
  unik::PlanningParams random_planning_;  // excluded cells for the random policy
  std::vector<int> excluded_;
};

}  // namespace unik_ros
