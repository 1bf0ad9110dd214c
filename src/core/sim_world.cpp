#include "unik_search/core/sim_world.hpp"

#include <cmath>
#include <limits>

#include "unik_search/core/experiment.hpp"

namespace unik {

World SimWorld::worldFromSeed(const GridGeometry& grid, int targets, uint64_t seed) {
  Rng rng(worldSeed(seed, targets, 0));
  return World::random(grid, targets, rng);
}

std::vector<int> SimWorld::startCells(const GridGeometry& grid, int agents, uint64_t seed) {
  std::vector<int> cells;
  for (int j = 0; j < agents; ++j) {
    Rng rng(deriveSeed(seed, 3, static_cast<uint64_t>(j)));
    cells.push_back(static_cast<int>(rng.uniformInt(static_cast<uint64_t>(grid.cellCount()))));
  }
  return cells;
}

SimWorld::SimWorld(const World& world, const SensorModel& sensor,
                   const SimWorldParams& params)
    : params_(params),
      sensor_(world, sensor),
      actions_(world.grid, sensor.fov),
      sensor_rng_(params.only_robot < 0
                      ? deriveSeed(params.seed, 1)
                      : deriveSeed(params.seed, 1, 1 + static_cast<uint64_t>(params.only_robot))),
      robots_(static_cast<size_t>(params.agents)),
      start_cells_(startCells(world.grid, params.agents, params.seed)),
      per_robot_(static_cast<size_t>(params.agents), 0) {
  for (int j = 0; j < params.agents; ++j) {
    robots_[j].cell = start_cells_[j];
    robots_[j].path.push_back(start_cells_[j]);
  }
  if (budgetSpent()) {
    for (SimRobot& r : robots_) r.phase = RobotPhase::kDone;
  }
}

std::string SimWorld::command(int robot, const SensingAction& action, double now_s) {
  if (robot < 0 || robot >= params_.agents) return "robot " + std::to_string(robot) + " does not exist";
  if (!serves(robot)) return "robot " + std::to_string(robot) + " is not simulated here";
  SimRobot& r = robots_[robot];
  if (r.phase == RobotPhase::kMoving) return "it is still executing its previous action";
  if (r.phase == RobotPhase::kDone) return "the team's measurement budget is spent";
  const GridGeometry& grid = world().grid;
  if (!grid.containsIndex(action.cell)) {
    return "action cell " + std::to_string(action.cell) + " is off the " +
           std::to_string(grid.width) + "x" + std::to_string(grid.height) + " grid";
  }
  if (!headingFromInt(static_cast<int>(action.heading))) {
    return "heading " + std::to_string(static_cast<int>(action.heading)) + " is not one of 0..3";
  }
  if (!actions_.feasible(action.id())) {
    return std::string("looking ") + toString(action.heading) + " from cell " +
           std::to_string(action.cell) + " sees no grid cell";
  }
  const Eigen::Vector2d from = grid.cellCenterMeters(r.cell);
  const Eigen::Vector2d to = grid.cellCenterMeters(action.cell);
  r.action = action;
  r.has_acted = true;
  r.phase = RobotPhase::kMoving;
  r.start_s = now_s;
  r.arrive_s = now_s + (to - from).norm() / params_.speed_mps;
  r.done_s = r.arrive_s + params_.sensing_duration_s;
  return {};
}

int SimWorld::nextRobot() const {
  int best = -1;
  for (int j = 0; j < params_.agents; ++j) {
    if (robots_[j].phase != RobotPhase::kMoving) continue;
    if (best < 0 || robots_[j].done_s < robots_[best].done_s) best = j;
  }
  return best;
}

double SimWorld::nextTime() const {
  const int j = nextRobot();
  return j < 0 ? std::numeric_limits<double>::infinity() : robots_[j].done_s;
}

Measurement SimWorld::completeNext() {
  const int j = nextRobot();
  SimRobot& r = robots_.at(static_cast<size_t>(j));
  r.cell = r.action.cell;
  r.path.push_back(r.cell);
  Measurement m = sensor_.sense(r.action, j, r.next_sequence++, sensor_rng_);
  ++r.actions_completed;
  r.phase = RobotPhase::kIdle;
  ++taken_;
  ++per_robot_[j];
  if (budgetSpent()) {
    for (SimRobot& other : robots_) other.phase = RobotPhase::kDone;
  }
  return m;
}

bool SimWorld::allCommanded() const {
  for (int j = 0; j < params_.agents; ++j) {
    if (serves(j) && robots_[j].phase == RobotPhase::kIdle) return false;
  }
  return true;
}

bool SimWorld::budgetSpent() const {
  return params_.max_measurements > 0 && taken_ >= static_cast<uint32_t>(params_.max_measurements);
}

Pose2D SimWorld::poseAt(int robot, double now_s) const {
  const SimRobot& r = robots_.at(static_cast<size_t>(robot));
  const GridGeometry& grid = world().grid;
  const Eigen::Vector2d here = grid.cellCenterMeters(r.cell);
  Pose2D pose{here.x(), here.y(), r.has_acted ? headingYaw(r.action.heading) : 0.0};
  if (r.phase != RobotPhase::kMoving) return pose;
  const Eigen::Vector2d there = grid.cellCenterMeters(r.action.cell);
  const double travel_s = r.arrive_s - r.start_s;
  if (now_s >= r.arrive_s || travel_s <= 0.0) {
    pose.x_m = there.x();
    pose.y_m = there.y();
    pose.yaw_rad = headingYaw(r.action.heading);
    return pose;
  }
  const double f = std::max(0.0, (now_s - r.start_s) / travel_s);
  const Eigen::Vector2d p = here + f * (there - here);
  pose.x_m = p.x();
  pose.y_m = p.y();
  pose.yaw_rad = std::atan2(there.y() - here.y(), there.x() - here.x());
  return pose;
}

}  // namespace unik
