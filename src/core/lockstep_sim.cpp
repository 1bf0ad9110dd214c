#include "unik_search/core/lockstep_sim.hpp"

#include <memory>

#include "unik_search/core/estimator.hpp"
#include "unik_search/core/robot_planner.hpp"
#include "unik_search/core/belief_tracker.hpp"
#include "unik_search/core/sim_world.hpp"

namespace unik {

LockstepTeamResult runLockstepTeam(const LockstepTeamConfig& config) {
  SimWorldParams world_params;
  world_params.agents = config.agents;
  world_params.seed = config.seed;
  world_params.speed_mps = config.speed_mps;
  world_params.sensing_duration_s = config.sensing_duration_s;
  world_params.max_measurements = config.max_measurements;
  SimWorld world(SimWorld::worldFromSeed(config.grid, config.targets, config.seed), config.sensor,
                 world_params);

  // A planner's replica equals its estimator's belief, so one tracker per
  // robot stands for both; the observer is the team's belief.
  std::vector<std::unique_ptr<BeliefTracker>> beliefs;
  std::vector<std::unique_ptr<RobotPlanner>> planners;
  for (int j = 0; j < config.agents; ++j) {
    beliefs.push_back(std::make_unique<BeliefTracker>(j, config.agents, config.grid, config.sensor.fov,
                                                      config.inference));
    planners.push_back(std::make_unique<RobotPlanner>(j, config.seed, config.grid, config.sensor.fov,
                                                            config.inference, config.policy));
    beliefs.back()->attachPlanner(*planners.back());
  }
  BeliefTracker observer(-1, config.agents, config.grid, config.sensor.fov, config.inference);

  LockstepTeamResult result;
  auto act = [&](int j, double now_s) {
    const int from = world.robots()[j].cell;
    const SensingAction action = planners[j]->decide(beliefs[j]->estimator(), from);
    world.command(j, action, now_s);
    result.travel_m +=
        (config.grid.cellCenterMeters(action.cell) - config.grid.cellCenterMeters(from)).norm();
    ++result.decisions;
  };
  for (int j = 0; j < config.agents; ++j) act(j, 0.0);
  while (!world.budgetSpent()) {
    const int j = world.nextRobot();
    if (j < 0) break;
    result.sim_time_s = world.nextTime();
    const Measurement m = world.completeNext();
    for (auto& belief : beliefs) belief->offer(m, 0);
    observer.offer(m, 0);
    if (fullRecovery(observer.estimator(), world.world().targets)) {
      result.recovered = true;
      if (config.stop_at_recovery) break;
    }
    if (!world.budgetSpent()) act(j, result.sim_time_s);
  }
  result.measurements = observer.integrated();
  result.measurements_per_robot = observer.measurementsPerRobot();
  return result;
}

}  // namespace unik
