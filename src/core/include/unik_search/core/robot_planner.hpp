#pragma once
// One robot's action selection: the method's planner (makePlanner) with the
// robot's own random stream of the team seed and its excluded cells.
// planner_node and the in-process lockstep team (core/lockstep_sim.hpp) both
// decide through it, so a ROS run and the in-process run of one seed take
// the same actions.
#include <cstdint>
#include <memory>
#include <vector>

#include "unik_search/core/action.hpp"
#include "unik_search/core/estimator.hpp"
#include "unik_search/core/rng.hpp"
#include "unik_search/core/search_method.hpp"

namespace unik {

class RobotPlanner {
 public:
  // Throws std::invalid_argument when the grid has no feasible action.
  RobotPlanner(int robot_id, uint64_t team_seed, const GridGeometry& grid, const FovParams& fov,
               const InferenceParams& inference, Policy policy);
  RobotPlanner(const RobotPlanner&) = delete;
  RobotPlanner& operator=(const RobotPlanner&) = delete;

  // Readies a belief of the configured method for decide() (Planner::attach:
  // the P^2 band on large grids); once per belief, before it integrates.
  void attach(Estimator& belief) const { planner_->attach(belief); }
  // The next action from `belief` (an estimator of the configured method)
  // for a robot standing in current_cell.
  // Throws std::runtime_error when every feasible action stands in an
  // excluded cell.
  SensingAction decide(const Estimator& belief, int current_cell);
  // Cells no action may stand in from now on (the robot's unreachable cells);
  // indices off the grid are ignored. Returns whether the set changed.
  bool setExcludedCells(const std::vector<int>& cells);

  const ActionSet& actions() const { return actions_; }
  const char* algorithm() const { return planner_->name(); }  // Planner::name()

 private:
  ActionSet actions_;  // the planner keeps a reference: declared first
  std::unique_ptr<Planner> planner_;
  Rng rng_;
  std::vector<int> excluded_;
};

}  // namespace unik
