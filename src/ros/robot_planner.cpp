#include "unik_search/ros/robot_planner.hpp"

#include <stdexcept>

#include "unik_search/core/nats.hpp"
#include "unik_search/core/occupancy_planner.hpp"
#include "unik_search/core/unik.hpp"

namespace unik_ros {

namespace {
// The planner's own stream of the team seed: independent of the world's
// streams and of the other robots'.
constexpr uint64_t kPlannerStream = 0x706c616e;  // "plan"
}  // namespace

RobotPlanner::RobotPlanner(int robot_id, uint64_t team_seed, const unik::GridGeometry& grid,
                           const unik::FovParams& fov, const InferenceParams& inference,
                           unik::Policy policy)
    : actions_(grid, fov),
      rng_(unik::deriveSeed(team_seed, kPlannerStream, static_cast<uint64_t>(robot_id))) {
  if (actions_.feasibleIds().empty()) {
    throw std::invalid_argument("the grid and field of view leave no feasible sensing action");
  }
  if (policy == unik::Policy::kThompson) {
    if (inference.method == unik::InferenceMethod::kNats) {
      nats_ts_.emplace(actions_, inference.params.nats_ts);
    } else if (inference.method == unik::InferenceMethod::kOccupancy) {
      occupancy_ts_.emplace(actions_, inference.params.occupancy, inference.params.occupancy_ts);
    } else {
      ts_unik_.emplace(actions_, inference.params.ts_unik);
    }
  }
}

const char* RobotPlanner::algorithm() const {
  return ts_unik_ ? "TS-UnIK" : nats_ts_ ? "NATS-TS" : occupancy_ts_ ? "TS-occupancy" : "random";
}

unik::SensingAction RobotPlanner::decide(const unik::Estimator& belief, int current_cell) {
  if (ts_unik_) {
    return ts_unik_->decide(dynamic_cast<const unik::UnikFilter&>(belief), current_cell, rng_).action;
  }
  if (nats_ts_) {
    return nats_ts_->decide(dynamic_cast<const unik::NatsEstimator&>(belief), current_cell, rng_).action;
  }
  if (occupancy_ts_) {
    return occupancy_ts_->decide(dynamic_cast<const unik::OccupancyFilter&>(belief), current_cell, rng_).action;
  }
  return unik::randomAction(actions_, random_planning_, rng_);
}

bool RobotPlanner::setExcludedCells(const std::vector<int>& cells) {
  if (cells == excluded_) return false;
  excluded_ = cells;
  std::vector<bool> mask(static_cast<size_t>(actions_.grid().cellCount()), false);
  for (int c : cells) {
    if (actions_.grid().containsIndex(c)) mask[static_cast<size_t>(c)] = true;
  }
  if (ts_unik_) ts_unik_->setExcludedCells(mask);
  if (nats_ts_) nats_ts_->setExcludedCells(mask);
  if (occupancy_ts_) occupancy_ts_->setExcludedCells(mask);
  random_planning_.excluded_cells = std::move(mask);
  return true;
}

}  // namespace unik_ros
