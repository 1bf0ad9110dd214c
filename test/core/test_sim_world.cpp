// The simulated world behind world_node and the in-process team reference.
// No ROS master.
#include <cmath>
#include <limits>

#include <gtest/gtest.h>

#include "unik_search/core/rng.hpp"
#include "unik_search/core/sensor.hpp"
#include "unik_search/core/lockstep_sim.hpp"
#include "unik_search/core/sim_world.hpp"

namespace {

using unik::RobotPhase;
using unik::SimWorld;
using unik::SimWorldParams;

unik::GridGeometry grid(int w, int h, double cell = 10.0) {
  unik::GridGeometry g;
  g.width = w;
  g.height = h;
  g.cell_size_m = cell;
  return g;
}

// Every cell on the border of the grid, each once.
std::vector<int> edgeCells(const unik::GridGeometry& g) {
  std::vector<int> cells;
  for (int i = 0; i < g.cellCount(); ++i) {
    const unik::CellCoord c = g.coord(i);
    if (c.x == 0 || c.y == 0 || c.x == g.width - 1 || c.y == g.height - 1) cells.push_back(i);
  }
  return cells;
}

// The world senses exactly as unik_core's SimulatedSensor with the world's
// stream (seed, 1): same rows as fieldOfView, same ranges, same draws.
TEST(SimWorld, SensingAgreesWithTheCoreModelForEveryHeadingAtTheEdges) {
  const unik::GridGeometry g = grid(7, 5);  // not square: catches x/y swaps
  const uint64_t seed = 17;
  // Targets on edge cells, where location noise pushes detections off the grid.
  const unik::World world = unik::World::fromTargets(g, {0, 3, 6, 13, 28, 34});
  const unik::SensorModel model;
  SimWorldParams params;
  params.agents = 1;
  params.seed = seed;
  SimWorld sim(world, model, params);
  const unik::SimulatedSensor reference(world, model);
  unik::Rng reference_rng(unik::deriveSeed(seed, 1));

  const std::vector<int> edges = edgeCells(g);
  ASSERT_EQ(edges.size(), 20u);
  int feasible = 0;
  int infeasible = 0;
  double now = 0.0;
  uint64_t sequence = 0;
  for (int cell : edges) {
    for (int h = 0; h < unik::kHeadingCount; ++h) {
      const unik::SensingAction action{cell, static_cast<unik::Heading>(h)};
      const std::vector<unik::FovCell> fov = unik::fieldOfView(g, action, model.fov);
      const std::string error = sim.command(0, action, now);
      if (fov.empty()) {
        EXPECT_NE(error.find("sees no grid cell"), std::string::npos) << error;
        EXPECT_EQ(sim.robots()[0].phase, RobotPhase::kIdle);
        ++infeasible;
        continue;
      }
      ASSERT_EQ(error, "") << "cell " << cell << " heading " << h;
      ++feasible;
      now = sim.nextTime();
      const unik::Measurement m = sim.completeNext();
      const unik::Measurement expected = reference.sense(action, 0, sequence++, reference_rng);
      EXPECT_EQ(m.sequence, expected.sequence);
      EXPECT_EQ(m.action, action);
      EXPECT_EQ(m.cells, expected.cells);
      EXPECT_EQ(m.ranges, expected.ranges);
      EXPECT_EQ(m.y, expected.y) << "cell " << cell << " heading " << unik::toString(action.heading);
      ASSERT_EQ(m.cells.size(), fov.size());
      for (size_t q = 0; q < fov.size(); ++q) {
        EXPECT_EQ(m.cells[q], fov[q].cell);
        EXPECT_DOUBLE_EQ(m.ranges[q], fov[q].range_cells);
      }
      EXPECT_TRUE(unik::validateMeasurement(m, g, 1, sim.actions().maxFovSize()).ok());
      EXPECT_EQ(sim.robots()[0].cell, cell);
    }
  }
  // Looking straight out of the border sees nothing: one heading per side cell, two at corners.
  EXPECT_EQ(infeasible, 24);
  EXPECT_EQ(feasible, 56);
  EXPECT_EQ(sim.measurementsTaken(), 56u);
}

TEST(SimWorld, ActionsTakeTravelPlusSensingTimeAndFinishInOrder) {
  const unik::GridGeometry g = grid(8, 8, 10.0);
  SimWorldParams params;
  params.agents = 3;
  params.seed = 4;
  params.speed_mps = 2.0;
  params.sensing_duration_s = 1.5;
  SimWorld sim(unik::World::fromTargets(g, {9}), unik::SensorModel{}, params);
  const auto starts = sim.startCellList();
  ASSERT_EQ(starts.size(), 3u);
  EXPECT_EQ(starts, SimWorld::startCells(g, 3, 4));
  // Robot 0 goes 3 cells east (30 m: 15 s), robot 1 stays (0 s), robot 2 one cell north.
  auto target = [&](int robot, int dx, int dy) {
    const unik::CellCoord c = g.coord(starts[robot]);
    const int x = std::clamp(c.x + dx, 0, 7);
    const int y = std::clamp(c.y + dy, 0, 7);
    return g.index(x, y);
  };
  const int cell0 = target(0, 3, 0);
  const double travel0 = (g.cellCenterMeters(cell0) - g.cellCenterMeters(starts[0])).norm() / 2.0;
  // A heading that sees the grid from any cell of an 8x8 grid: towards the centre.
  auto inward = [&](int cell) {
    return g.coord(cell).x < 4 ? unik::Heading::kEast : unik::Heading::kWest;
  };
  EXPECT_EQ(sim.command(0, {cell0, inward(cell0)}, 10.0), "");
  EXPECT_EQ(sim.command(1, {starts[1], inward(starts[1])}, 10.0), "");
  EXPECT_FALSE(sim.allCommanded());
  const int cell2 = target(2, 0, 1);
  const double travel2 = (g.cellCenterMeters(cell2) - g.cellCenterMeters(starts[2])).norm() / 2.0;
  EXPECT_EQ(sim.command(2, {cell2, inward(cell2)}, 10.0), "");
  EXPECT_TRUE(sim.allCommanded());
  EXPECT_NE(sim.command(1, {starts[1], inward(starts[1])}, 10.0).find("still executing"), std::string::npos);
  EXPECT_DOUBLE_EQ(sim.robots()[0].done_s, 10.0 + travel0 + 1.5);
  EXPECT_DOUBLE_EQ(sim.robots()[1].done_s, 11.5);
  EXPECT_DOUBLE_EQ(sim.robots()[2].done_s, 10.0 + travel2 + 1.5);

  // Half way, robot 0 is half way and faces its travel direction.
  if (travel0 > 0.0) {
    const unik::Pose2D mid = sim.poseAt(0, 10.0 + travel0 / 2);
    const Eigen::Vector2d a = g.cellCenterMeters(starts[0]);
    const Eigen::Vector2d b = g.cellCenterMeters(cell0);
    EXPECT_NEAR(mid.x_m, (a.x() + b.x()) / 2, 1e-9);
    EXPECT_NEAR(mid.y_m, (a.y() + b.y()) / 2, 1e-9);
    EXPECT_NEAR(mid.yaw_rad, std::atan2(b.y() - a.y(), b.x() - a.x()), 1e-12);
  }
  // Arrived but sensing: at the cell, facing the action's heading.
  const unik::Pose2D sensing = sim.poseAt(0, 10.0 + travel0 + 0.5);
  EXPECT_NEAR(sensing.x_m, g.cellCenterMeters(cell0).x(), 1e-9);
  EXPECT_NEAR(sensing.yaw_rad, unik::headingYaw(inward(cell0)), 1e-12);

  std::vector<int> order;
  while (sim.nextRobot() >= 0) {
    const double t = sim.nextTime();
    const int robot = sim.nextRobot();
    order.push_back(robot);
    const unik::Measurement m = sim.completeNext();
    EXPECT_EQ(m.agent_id, robot);
    EXPECT_EQ(sim.robots()[robot].phase, RobotPhase::kIdle);
    EXPECT_DOUBLE_EQ(t, sim.robots()[robot].done_s);
  }
  std::vector<int> expected{0, 1, 2};
  std::stable_sort(expected.begin(), expected.end(),
                   [&](int a, int b) { return sim.robots()[a].done_s < sim.robots()[b].done_s; });
  EXPECT_EQ(order, expected);
  EXPECT_EQ(sim.measurementsPerRobot(), (std::vector<uint32_t>{1, 1, 1}));
  EXPECT_EQ(sim.robots()[0].path, (std::vector<int>{starts[0], cell0}));
}

TEST(SimWorld, RefusesBadActionsWithAReason) {
  const unik::GridGeometry g = grid(4, 4);
  SimWorldParams params;
  params.agents = 1;
  SimWorld sim(unik::World::fromTargets(g, {}), unik::SensorModel{}, params);
  EXPECT_NE(sim.command(0, {16, unik::Heading::kNorth}, 0).find("off the 4x4 grid"), std::string::npos);
  EXPECT_NE(sim.command(0, {-3, unik::Heading::kNorth}, 0).find("off the"), std::string::npos);
  EXPECT_NE(sim.command(0, {5, static_cast<unik::Heading>(7)}, 0).find("heading 7"), std::string::npos);
  EXPECT_NE(sim.command(0, {0, unik::Heading::kSouth}, 0).find("sees no grid cell"), std::string::npos);
  EXPECT_NE(sim.command(1, {5, unik::Heading::kNorth}, 0).find("does not exist"), std::string::npos);
  EXPECT_EQ(sim.robots()[0].phase, RobotPhase::kIdle);
}

TEST(SimWorld, TheBudgetEndsTheRun) {
  const unik::GridGeometry g = grid(6, 6);
  SimWorldParams params;
  params.agents = 2;
  params.max_measurements = 3;
  SimWorld sim(unik::World::fromTargets(g, {7}), unik::SensorModel{}, params);
  const unik::SensingAction look{g.index(2, 2), unik::Heading::kEast};
  ASSERT_EQ(sim.command(0, look, 0.0), "");
  ASSERT_EQ(sim.command(1, look, 0.0), "");
  for (int i = 0; i < 3; ++i) {
    EXPECT_FALSE(sim.budgetSpent());
    const int robot = sim.nextRobot();
    const double now = sim.nextTime();
    sim.completeNext();
    if (!sim.budgetSpent()) {
      ASSERT_EQ(sim.command(robot, look, now), "");
    }
  }
  EXPECT_TRUE(sim.budgetSpent());
  EXPECT_EQ(sim.measurementsTaken(), 3u);
  for (const auto& r : sim.robots()) EXPECT_EQ(r.phase, RobotPhase::kDone);
  EXPECT_NE(sim.command(0, look, 100.0).find("budget"), std::string::npos);
  EXPECT_EQ(sim.nextRobot(), -1);
  EXPECT_TRUE(std::isinf(sim.nextTime()));
}

unik::LockstepTeamConfig smallTeam(uint64_t seed) {
  unik::LockstepTeamConfig c;
  c.grid = grid(8, 8, 15.0);
  c.agents = 2;
  c.targets = 2;
  c.seed = seed;
  c.max_measurements = 400;
  c.inference.params.planning.travel_penalty = 0.01;
  return c;
}

TEST(LockstepTeam, IsDeterministicAndItsCountsAddUp) {
  const auto a = unik::runLockstepTeam(smallTeam(5));
  const auto b = unik::runLockstepTeam(smallTeam(5));
  EXPECT_EQ(a.recovered, b.recovered);
  EXPECT_EQ(a.measurements, b.measurements);
  EXPECT_EQ(a.measurements_per_robot, b.measurements_per_robot);
  EXPECT_EQ(a.sim_time_s, b.sim_time_s);
  EXPECT_EQ(a.travel_m, b.travel_m);
  ASSERT_EQ(a.measurements_per_robot.size(), 2u);
  EXPECT_EQ(a.measurements_per_robot[0] + a.measurements_per_robot[1], a.measurements);
  // Initial decisions plus one after every measurement but the last.
  EXPECT_EQ(a.decisions, a.measurements + 2 - 1);
  EXPECT_GT(a.sim_time_s, 0.0);
}

// Two robots recover two targets on 8x8 well within the budget the team
// rostest allows (see test/ros/team_recovery.test).
TEST(LockstepTeam, TwoRobotsRecoverTwoTargetsOnEightByEight) {
  int recovered = 0;
  for (uint64_t seed = 0; seed < 5; ++seed) {
    const auto r = unik::runLockstepTeam(smallTeam(seed));
    recovered += r.recovered ? 1 : 0;
    if (r.recovered) {
      EXPECT_LE(r.measurements, 400u) << "seed " << seed;
    }
  }
  EXPECT_GE(recovered, 4);
}

}  // namespace

// A world that serves one robot of the team (world/robot_id, one master per
// robot): the same ground truth and start cell as the team's world, only that
// robot is commanded and senses (from a stream of its own), its own budget.
namespace {

TEST(SimWorld, ServingOneRobotKeepsTheTeamsWorldAndSensesOnlyForIt) {
  const unik::GridGeometry g = grid(8, 8);
  const uint64_t seed = 5;
  const unik::World world = SimWorld::worldFromSeed(g, 3, seed);
  const unik::SensorModel model;
  SimWorldParams team;
  team.agents = 3;
  team.seed = seed;
  SimWorldParams one = team;
  one.only_robot = 1;
  one.max_measurements = 2;
  SimWorld whole(world, model, team);
  SimWorld single(world, model, one);
  EXPECT_EQ(SimWorld::worldFromSeed(g, 3, seed).targets, world.targets);
  EXPECT_EQ(single.startCellList(), whole.startCellList());
  EXPECT_FALSE(single.serves(0));
  EXPECT_TRUE(single.serves(1));
  EXPECT_TRUE(whole.serves(0));
  EXPECT_FALSE(single.command(0, {9, unik::Heading::kNorth}, 0.0).empty()) << "robot 0 is not simulated here";
  EXPECT_FALSE(single.allCommanded());
  ASSERT_EQ(single.command(1, {9, unik::Heading::kNorth}, 0.0), "");
  EXPECT_TRUE(single.allCommanded()) << "the others never wait for an action here";
  EXPECT_EQ(single.nextRobot(), 1);
  const unik::Measurement first = single.completeNext();
  EXPECT_EQ(first.agent_id, 1);
  EXPECT_EQ(first.sequence, 0u);
  // Its own sensor stream, (seed, 1, 1 + robot): not the team world's (seed, 1).
  const unik::SimulatedSensor reference(world, model);
  unik::Rng own(unik::deriveSeed(seed, 1, 2));
  EXPECT_EQ(reference.sense({9, unik::Heading::kNorth}, 1, 0, own).y, first.y);
  ASSERT_EQ(single.command(1, {10, unik::Heading::kEast}, 1.0), "");
  single.completeNext();
  EXPECT_TRUE(single.budgetSpent()) << "its own budget of 2";
  EXPECT_EQ(single.measurementsPerRobot(), (std::vector<uint32_t>{0, 2, 0}));
}

}  // namespace
