#include "unik_search/core/robot_planner.hpp"

#include <stdexcept>

namespace unik {

namespace {
// The planner's own stream of the team seed: independent of the world's
// streams and of the other robots'.
constexpr uint64_t kPlannerStream = 0x706c616e;  // "plan"

const ActionSet& withFeasibleActions(const ActionSet& actions) {
  if (actions.feasibleIds().empty()) {
    throw std::invalid_argument("the grid and field of view leave no feasible sensing action");
  }
  return actions;
}
}  // namespace

RobotPlanner::RobotPlanner(int robot_id, uint64_t team_seed, const GridGeometry& grid, const FovParams& fov,
                           const InferenceParams& inference, Policy policy)
    : actions_(grid, fov),
      planner_(makePlanner(inference.method, policy, withFeasibleActions(actions_), inference.params)),
      rng_(deriveSeed(team_seed, kPlannerStream, static_cast<uint64_t>(robot_id))) {}

SensingAction RobotPlanner::decide(const Estimator& belief, int current_cell) {
  return planner_->decide(belief, current_cell, rng_).action;
}

bool RobotPlanner::setExcludedCells(const std::vector<int>& cells) {
  if (cells == excluded_) return false;
  excluded_ = cells;
  std::vector<bool> mask(static_cast<size_t>(actions_.grid().cellCount()), false);
  for (int c : cells) {
    if (actions_.grid().containsIndex(c)) mask[static_cast<size_t>(c)] = true;
  }
  planner_->setExcludedCells(std::move(mask));
  return true;
}

}  // namespace unik
