// The executive's state machine with an injected clock: arrival, settling,
// timeouts, retries, unreachable cells, give-up, budget, pause/resume/abort.
#include <gtest/gtest.h>

#include <cmath>

#include "unik_search/core/mission_executive.hpp"
#include "unik_search/core/planner.hpp"

namespace unik {
namespace {

const GridGeometry kGrid{4, 4, 10.0};  // cell centres at 5, 15, 25, 35 m

ExecutiveParams testParams() {
  ExecutiveParams p;
  p.settle_time_s = 0.5;
  p.expected_speed_mps = 1.0;
  p.timeout_factor = 2.0;
  p.timeout_margin_s = 5.0;
  p.progress_window_s = 4.0;
  p.progress_min_m = 0.5;
  p.goal_attempts = 2;
  p.max_consecutive_failures = 3;
  p.sensing_timeout_s = 2.0;
  p.decision_timeout_s = 30.0;
  return p;
}

PlanarPose at(const SensingAction& a) { return actionPose(kGrid, a); }

// Drives a started executive through one successful action at now.
void arriveAndSense(MissionExecutive& e, const SensingAction& a, double* now) {
  Commands c = e.onAction(a, *now);
  ASSERT_TRUE(c.send_goal);
  *now += 1.0;
  e.onPose(at(a), *now);
  c = e.onGoalResult(GoalOutcome::kSucceeded, "", *now);
  EXPECT_FALSE(c.measure) << "no measurement before settle_time";
  *now += 0.6;
  c = e.tick(*now);
  ASSERT_TRUE(c.measure);
  EXPECT_EQ(*c.measure, a);
  *now += 0.1;
  e.onMeasurement(true, "", *now);
}

TEST(MissionExecutive, ActionPoseIsCellCentreAndHeadingYaw) {
  const PlanarPose p = actionPose(kGrid, {kGrid.index(2, 1), Heading::kNorth});
  EXPECT_DOUBLE_EQ(p.x_m, 25.0);
  EXPECT_DOUBLE_EQ(p.y_m, 15.0);
  EXPECT_NEAR(p.yaw_rad, M_PI / 2, 1e-12);
  EXPECT_NEAR(yawDifference(3.1, -3.1), 2 * M_PI - 6.2, 1e-12);
}

TEST(MissionExecutive, PoseMatchesActionWithinBothTolerances) {
  const SensingAction a{kGrid.index(1, 2), Heading::kWest};  // centre (15, 25), yaw pi
  std::string why;
  EXPECT_TRUE(poseMatchesAction(kGrid, {15.5, 25.5, -M_PI + 0.1}, a, 1.0, 0.2, &why));
  EXPECT_FALSE(poseMatchesAction(kGrid, {16.0, 26.0, M_PI}, a, 1.0, 0.2, &why));
  EXPECT_NE(why.find("1.41 m and 0 deg from cell 9 looking west"), std::string::npos) << why;
  EXPECT_FALSE(poseMatchesAction(kGrid, {15.0, 25.0, M_PI / 2}, a, 1.0, 0.2, &why));
  EXPECT_NE(why.find("90 deg"), std::string::npos) << why;
}

TEST(MissionExecutive, ArrivalSettleThenOneMeasurement) {
  MissionExecutive e(kGrid, testParams());
  double now = 0.0;
  Commands c = e.start({5.0, 5.0, 0.0}, now);
  EXPECT_TRUE(c.state_changed);
  EXPECT_TRUE(e.awaitingDecision());
  const SensingAction a{kGrid.index(3, 0), Heading::kEast};
  c = e.onAction(a, now);
  ASSERT_TRUE(c.send_goal);
  EXPECT_DOUBLE_EQ(c.send_goal->x_m, 35.0);
  EXPECT_EQ(e.state(), MissionState::kDriving);
  // A second action while driving is refused with a reason.
  std::string why;
  EXPECT_FALSE(e.onAction({0, Heading::kNorth}, now, &why).send_goal);
  EXPECT_NE(why.find("driving"), std::string::npos) << why;

  now = 30.0;  // 30 m at 1 m/s: inside the 5 + 2 * 30 s timeout
  e.onPose({34.0, 5.2, 0.5}, now);  // tf lags the base's result: judged after settling
  c = e.onGoalResult(GoalOutcome::kSucceeded, "", now);
  e.onPose({35.0, 5.2, 0.05}, now + 0.2);
  EXPECT_FALSE(c.measure);
  EXPECT_EQ(e.state(), MissionState::kDriving);
  c = e.tick(now + 0.4);
  EXPECT_FALSE(c.measure) << "still settling";
  c = e.tick(now + 0.5);
  ASSERT_TRUE(c.measure);
  EXPECT_EQ(*c.measure, a);
  EXPECT_EQ(e.state(), MissionState::kSensing);
  EXPECT_FALSE(e.tick(now + 1.0).measure) << "exactly one request per arrival";
  c = e.onMeasurement(true, "", now + 1.2);
  EXPECT_TRUE(c.state_changed);
  EXPECT_EQ(e.state(), MissionState::kIdle);
  EXPECT_EQ(e.counters().arrivals, 1u);
  EXPECT_EQ(e.counters().measurements, 1u);
  EXPECT_EQ(e.counters().actions_finished, 1u);
  EXPECT_NEAR(e.counters().sensing_s, 0.7, 1e-9);
  EXPECT_NEAR(e.counters().travel_s, 30.0, 1e-9);
  ASSERT_EQ(e.sensed().size(), 1u);
  EXPECT_EQ(e.sensed()[0].action, a);
  // A duplicate reply changes nothing.
  e.onMeasurement(true, "", now + 1.3);
  EXPECT_EQ(e.counters().measurements, 1u);
}

TEST(MissionExecutive, SuccessOutsideToleranceIsRetriedThenUnreachable) {
  MissionExecutive e(kGrid, testParams());
  double now = 0.0;
  e.start({5.0, 5.0, 0.0}, now);
  const SensingAction a{kGrid.index(1, 0), Heading::kEast};
  e.onAction(a, now);
  e.onPose({13.0, 5.0, 0.0}, 5.0);  // 2 m short (tolerance 1 m)
  Commands c = e.onGoalResult(GoalOutcome::kSucceeded, "", 5.0);
  EXPECT_FALSE(c.send_goal) << "judged after settle_time";
  c = e.tick(5.6);
  ASSERT_TRUE(c.send_goal) << "second attempt";
  EXPECT_EQ(e.counters().arrival_misses, 1u);
  e.onPose({15.0, 5.0, M_PI / 2}, 8.0);  // in place but facing north (yaw tolerance 20 deg)
  c = e.onGoalResult(GoalOutcome::kSucceeded, "", 8.0);
  EXPECT_FALSE(c.send_goal);
  c = e.tick(8.6);
  EXPECT_FALSE(c.send_goal);
  EXPECT_FALSE(c.measure);
  EXPECT_EQ(e.state(), MissionState::kIdle);
  EXPECT_EQ(e.unreachableCells(), std::vector<int>{a.cell});
  EXPECT_EQ(e.counters().arrivals, 0u);
  EXPECT_EQ(e.counters().actions_finished, 1u);
  EXPECT_NE(e.reason().find("90 deg from cell 1 looking east"), std::string::npos) << e.reason();
}

TEST(MissionExecutive, AbortRetriesOnceThenMarksUnreachableAndAsksForADecision) {
  MissionExecutive e(kGrid, testParams());
  double now = 0.0;
  e.start({5.0, 5.0, 0.0}, now);
  const SensingAction a{kGrid.index(2, 2), Heading::kSouth};
  e.onAction(a, now);
  Commands c = e.onGoalResult(GoalOutcome::kAborted, "blocked", 1.0);
  ASSERT_TRUE(c.send_goal);
  EXPECT_EQ(e.counters().goals_sent, 2u);
  c = e.onGoalResult(GoalOutcome::kRejected, "lethal cell", 1.5);
  EXPECT_FALSE(c.send_goal);
  EXPECT_TRUE(c.state_changed);
  EXPECT_TRUE(e.awaitingDecision());
  EXPECT_EQ(e.unreachableCells(), std::vector<int>{a.cell});
  EXPECT_EQ(e.counters().goals_aborted, 1u);
  EXPECT_EQ(e.counters().goals_rejected, 1u);
  EXPECT_NE(e.reason().find("lethal cell"), std::string::npos) << e.reason();
  // A stale result of a goal no longer out changes nothing.
  e.onGoalResult(GoalOutcome::kAborted, "", 1.6);
  EXPECT_EQ(e.counters().goals_aborted, 1u);
}

TEST(MissionExecutive, GoalTimeoutFollowsDistanceAndSpeed) {
  ExecutiveParams p = testParams();
  p.progress_window_s = 1000.0;  // only the timeout here
  p.goal_attempts = 1;
  MissionExecutive e(kGrid, p);
  e.start({5.0, 5.0, 0.0}, 0.0);
  e.onAction({kGrid.index(3, 0), Heading::kEast}, 0.0);  // 30 m: timeout 5 + 2 * 30 = 65 s
  EXPECT_FALSE(e.tick(64.9).cancel_goal);
  const Commands c = e.tick(65.1);
  EXPECT_TRUE(c.cancel_goal);
  EXPECT_EQ(e.counters().goals_timed_out, 1u);
  EXPECT_EQ(e.state(), MissionState::kIdle);
  EXPECT_NE(e.reason().find("65 s"), std::string::npos) << e.reason();
}

TEST(MissionExecutive, NoProgressIsDetected) {
  MissionExecutive e(kGrid, testParams());
  e.start({5.0, 5.0, 0.0}, 0.0);
  e.onAction({kGrid.index(3, 0), Heading::kEast}, 0.0);
  // Moves 1 m per second for 3 s, then stands still.
  for (int t = 1; t <= 3; ++t) e.onPose({5.0 + t, 5.0, 0.0}, t);
  for (double t = 3.5; t < 7.0; t += 0.5) {
    e.onPose({8.0, 5.0, 0.0}, t);
    EXPECT_FALSE(e.tick(t).cancel_goal) << t;
  }
  e.onPose({8.0, 5.0, 0.0}, 7.1);
  const Commands c = e.tick(7.1);  // last progress at 3 s, window 4 s
  EXPECT_TRUE(c.cancel_goal);
  ASSERT_TRUE(c.send_goal) << "retried once";
  EXPECT_NE(e.reason().find("no progress"), std::string::npos) << e.reason();
}

TEST(MissionExecutive, SensingTimeoutFreesTheRobotWithoutMarkingTheCell) {
  MissionExecutive e(kGrid, testParams());
  e.start({5.0, 5.0, 0.0}, 0.0);
  const SensingAction a{0, Heading::kNorth};
  e.onAction(a, 0.0);
  e.onPose(at(a), 0.1);
  e.onGoalResult(GoalOutcome::kSucceeded, "", 0.1);
  ASSERT_TRUE(e.tick(0.6).measure);
  EXPECT_FALSE(e.tick(2.5).state_changed);
  const Commands c = e.tick(2.7);
  EXPECT_TRUE(c.state_changed);
  EXPECT_EQ(e.state(), MissionState::kIdle);
  EXPECT_TRUE(e.unreachableCells().empty());
  EXPECT_EQ(e.counters().sensing_failures, 1u);
  EXPECT_EQ(e.counters().measurements, 0u);
  EXPECT_EQ(e.counters().actions_finished, 1u);
  EXPECT_NE(e.reason().find("sensing timeout"), std::string::npos) << e.reason();
}

TEST(MissionExecutive, GivesUpAfterConsecutiveFailures) {
  ExecutiveParams p = testParams();
  p.goal_attempts = 1;
  MissionExecutive e(kGrid, p);
  e.start({5.0, 5.0, 0.0}, 0.0);
  for (int i = 0; i < 3; ++i) {
    e.onAction({i, Heading::kNorth}, i);
    e.onGoalResult(GoalOutcome::kAborted, "no plan", i + 0.5);
  }
  EXPECT_EQ(e.state(), MissionState::kFailed);
  EXPECT_NE(e.reason().find("3 failed actions in a row"), std::string::npos) << e.reason();
  EXPECT_EQ(e.unreachableCells(), (std::vector<int>{0, 1, 2}));
  EXPECT_FALSE(e.onAction({5, Heading::kNorth}, 4.0).send_goal);
}

TEST(MissionExecutive, SuccessResetsTheFailureCount) {
  ExecutiveParams p = testParams();
  p.goal_attempts = 1;
  MissionExecutive e(kGrid, p);
  double now = 0.0;
  e.start({5.0, 5.0, 0.0}, now);
  for (int round = 0; round < 3; ++round) {
    for (int i = 0; i < 2; ++i) {
      e.onAction({4 * round + i + 1, Heading::kNorth}, now);
      e.onGoalResult(GoalOutcome::kAborted, "", now);
    }
    arriveAndSense(e, {0, Heading::kNorth}, &now);
  }
  EXPECT_EQ(e.state(), MissionState::kIdle);
  EXPECT_EQ(e.unreachableCells().size(), 6u);
  EXPECT_EQ(e.counters().actions_finished, 9u);
}

TEST(MissionExecutive, MeasurementBudgetThenReturnHome) {
  ExecutiveParams p = testParams();
  p.max_measurements = 2;
  p.return_home = true;
  MissionExecutive e(kGrid, p);
  double now = 0.0;
  const PlanarPose home{-3.0, -4.0, 1.0};  // outside the grid
  e.start(home, now);
  EXPECT_EQ(e.currentCell(), -1);
  EXPECT_NE(e.reason().find("outside the grid"), std::string::npos);
  arriveAndSense(e, {kGrid.index(0, 0), Heading::kEast}, &now);
  EXPECT_EQ(e.state(), MissionState::kIdle);
  Commands c = e.onAction({kGrid.index(1, 1), Heading::kNorth}, now);
  now += 1;
  e.onPose(at({kGrid.index(1, 1), Heading::kNorth}), now);
  e.onGoalResult(GoalOutcome::kSucceeded, "", now);
  now += 1;
  ASSERT_TRUE(e.tick(now).measure);
  c = e.onMeasurement(true, "", now);
  ASSERT_TRUE(c.send_goal) << "back to the start pose";
  EXPECT_DOUBLE_EQ(c.send_goal->x_m, home.x_m);
  EXPECT_TRUE(e.returningHome());
  EXPECT_EQ(e.counters().measurements, 2u);
  c = e.onGoalResult(GoalOutcome::kSucceeded, "", now + 5);
  EXPECT_EQ(e.state(), MissionState::kDone);
  EXPECT_NE(e.reason().find("back at the start pose"), std::string::npos) << e.reason();
}

TEST(MissionExecutive, DurationBudgetStopsTheMission) {
  ExecutiveParams p = testParams();
  p.max_duration_s = 10.0;
  MissionExecutive e(kGrid, p);
  e.start({5.0, 5.0, 0.0}, 0.0);
  e.onAction({kGrid.index(3, 3), Heading::kNorth}, 1.0);
  EXPECT_EQ(e.state(), MissionState::kDriving);
  const Commands c = e.tick(10.0);
  EXPECT_TRUE(c.cancel_goal);
  EXPECT_EQ(e.state(), MissionState::kDone);
}

TEST(MissionExecutive, PauseCancelsResumeResendsAbortIsFinal) {
  MissionExecutive e(kGrid, testParams());
  e.start({5.0, 5.0, 0.0}, 0.0);
  const SensingAction a{kGrid.index(2, 0), Heading::kEast};
  e.onAction(a, 0.0);
  Commands c;
  std::string why;
  ASSERT_TRUE(e.pause(1.0, &c, &why));
  EXPECT_TRUE(c.cancel_goal);
  EXPECT_EQ(e.state(), MissionState::kPaused);
  EXPECT_FALSE(e.pause(1.1, &c, &why));
  EXPECT_EQ(why, "already paused");
  // The cancelled goal's result and long waits change nothing while paused.
  e.onGoalResult(GoalOutcome::kLost, "cancelled", 1.2);
  EXPECT_FALSE(e.tick(500.0).cancel_goal);
  EXPECT_EQ(e.state(), MissionState::kPaused);
  EXPECT_TRUE(e.unreachableCells().empty());
  ASSERT_TRUE(e.resume(500.0, &c, &why));
  ASSERT_TRUE(c.send_goal);
  EXPECT_DOUBLE_EQ(c.send_goal->x_m, 25.0);
  EXPECT_EQ(e.state(), MissionState::kDriving);
  EXPECT_FALSE(e.resume(500.1, &c, &why));
  ASSERT_TRUE(e.abort(501.0, &c, &why));
  EXPECT_TRUE(c.cancel_goal);
  EXPECT_EQ(e.state(), MissionState::kFailed);
  EXPECT_EQ(e.reason(), "aborted by the operator");
  EXPECT_FALSE(e.resume(502.0, &c, &why));
  EXPECT_FALSE(e.abort(502.0, &c, &why));
}

TEST(MissionExecutive, PauseWhileSensingCountsTheMeasurementOnce) {
  MissionExecutive e(kGrid, testParams());
  e.start({5.0, 5.0, 0.0}, 0.0);
  const SensingAction a{0, Heading::kNorth};
  e.onAction(a, 0.0);
  e.onPose(at(a), 0.1);
  e.onGoalResult(GoalOutcome::kSucceeded, "", 0.1);
  ASSERT_TRUE(e.tick(0.6).measure);
  Commands c;
  std::string why;
  ASSERT_TRUE(e.pause(0.7, &c, &why));
  EXPECT_FALSE(c.cancel_goal);
  e.onMeasurement(true, "", 0.8);
  EXPECT_EQ(e.counters().measurements, 1u);
  EXPECT_EQ(e.state(), MissionState::kPaused);
  ASSERT_TRUE(e.resume(1.0, &c, &why));
  EXPECT_FALSE(c.send_goal) << "the action was finished: wait for the next decision";
  EXPECT_TRUE(e.awaitingDecision());
  EXPECT_EQ(e.counters().actions_finished, 1u);
}

TEST(MissionExecutive, ActionDuringPauseRunsOnResume) {
  MissionExecutive e(kGrid, testParams());
  e.start({5.0, 5.0, 0.0}, 0.0);
  Commands c;
  std::string why;
  ASSERT_TRUE(e.pause(0.5, &c, &why));
  EXPECT_FALSE(e.onAction({3, Heading::kWest}, 1.0).send_goal);
  ASSERT_TRUE(e.resume(2.0, &c, &why));
  ASSERT_TRUE(c.send_goal);
  EXPECT_DOUBLE_EQ(c.send_goal->x_m, 35.0);
  EXPECT_NEAR(c.send_goal->yaw_rad, M_PI, 1e-12);
}

TEST(MissionExecutive, DecisionTimeoutFails) {
  MissionExecutive e(kGrid, testParams());
  e.start({5.0, 5.0, 0.0}, 0.0);
  EXPECT_FALSE(e.tick(29.0).state_changed);
  EXPECT_TRUE(e.tick(30.5).state_changed);
  EXPECT_EQ(e.state(), MissionState::kFailed);
  EXPECT_NE(e.reason().find("no action from the planner"), std::string::npos);
}

TEST(MissionExecutive, RejectsBadParametersAndActions) {
  ExecutiveParams p = testParams();
  p.goal_attempts = 0;
  EXPECT_THROW(MissionExecutive(kGrid, p), std::invalid_argument);
  p = testParams();
  p.yaw_tolerance_rad = -1.0;
  try {
    MissionExecutive e(kGrid, p);
    FAIL() << "accepted a negative yaw tolerance";
  } catch (const std::invalid_argument& error) {
    EXPECT_NE(std::string(error.what()).find("yaw_tolerance"), std::string::npos);
  }
  MissionExecutive e(kGrid, testParams());
  std::string why;
  EXPECT_FALSE(e.onAction({0, Heading::kNorth}, 0.0, &why).send_goal);
  EXPECT_NE(why.find("not started"), std::string::npos);
  e.start({5.0, 5.0, 0.0}, 0.0);
  EXPECT_FALSE(e.onAction({16, Heading::kNorth}, 0.0, &why).send_goal);
  EXPECT_NE(why.find("off the grid"), std::string::npos);
}

// The planners' shared feasibility rule: no action stands in an excluded cell.
// The belief's declaration (issue 18): while idle the robot holds in
// kDeclared, takes no more actions, the planner gets no decision to make; a
// pause is refused, the operator's resume searches on and a later
// declaration is then refused; abort still ends the mission.
TEST(MissionExecutive, DeclarationHoldsUntilTheOperatorResumes) {
  MissionExecutive e(kGrid, testParams());
  double now = 0.0;
  std::string why;
  Commands c;
  EXPECT_FALSE(e.declare(now, &c, &why));
  EXPECT_NE(why.find("not started"), std::string::npos) << why;
  e.start({5.0, 5.0, 0.0}, now);
  arriveAndSense(e, {kGrid.index(1, 0), Heading::kEast}, &now);
  ASSERT_EQ(e.state(), MissionState::kIdle);
  ASSERT_TRUE(e.declare(now, &c, &why)) << why;
  EXPECT_TRUE(c.state_changed);
  EXPECT_FALSE(c.send_goal);
  EXPECT_FALSE(c.cancel_goal);
  EXPECT_EQ(e.state(), MissionState::kDeclared);
  EXPECT_STREQ(toString(e.state()), "declared");
  EXPECT_TRUE(e.declared());
  EXPECT_FALSE(e.awaitingDecision());
  EXPECT_FALSE(e.onAction({kGrid.index(2, 2), Heading::kNorth}, now, &why).send_goal);
  EXPECT_NE(why.find("declared"), std::string::npos) << why;
  EXPECT_FALSE(e.declare(now, &c, &why));  // once
  EXPECT_FALSE(e.pause(now, &c, &why));
  EXPECT_NE(why.find("declared complete"), std::string::npos) << why;
  now += 100.0;
  EXPECT_FALSE(e.tick(now).send_goal);  // holds: no decision timeout while declared
  EXPECT_EQ(e.state(), MissionState::kDeclared);
  ASSERT_TRUE(e.resume(now, &c, &why)) << why;
  EXPECT_EQ(e.state(), MissionState::kIdle);
  EXPECT_TRUE(e.awaitingDecision());
  EXPECT_FALSE(e.declared());
  arriveAndSense(e, {kGrid.index(2, 0), Heading::kEast}, &now);
  EXPECT_EQ(e.counters().measurements, 2u);
  EXPECT_FALSE(e.declare(now, &c, &why));
  EXPECT_NE(why.find("operator resumed"), std::string::npos) << why;
  EXPECT_TRUE(e.abort(now, &c, &why));
  EXPECT_EQ(e.state(), MissionState::kFailed);
}

// Declared while driving: the goal is cancelled; with return_home the robot
// drives to its start pose and, arrived, still holds (declared, not done).
TEST(MissionExecutive, DeclarationWhileDrivingCancelsAndReturnsHome) {
  ExecutiveParams params = testParams();
  params.return_home = true;
  MissionExecutive e(kGrid, params);
  double now = 0.0;
  std::string why;
  Commands c;
  e.start({5.0, 5.0, 0.0}, now);
  ASSERT_TRUE(e.onAction({kGrid.index(3, 3), Heading::kNorth}, now).send_goal);
  now += 1.0;
  ASSERT_TRUE(e.declare(now, &c, &why)) << why;
  EXPECT_TRUE(c.cancel_goal);
  ASSERT_TRUE(c.send_goal);
  EXPECT_DOUBLE_EQ(c.send_goal->x_m, 5.0);
  EXPECT_DOUBLE_EQ(c.send_goal->y_m, 5.0);
  EXPECT_EQ(e.state(), MissionState::kDeclared);
  EXPECT_TRUE(e.returningHome());
  now += 5.0;
  c = e.onGoalResult(GoalOutcome::kSucceeded, "", now);
  EXPECT_TRUE(c.state_changed);
  EXPECT_EQ(e.state(), MissionState::kDeclared);
  EXPECT_FALSE(e.returningHome());
  EXPECT_NE(e.reason().find("back at the start pose"), std::string::npos) << e.reason();
  EXPECT_EQ(e.counters().measurements, 0u);
}

// Declared while sensing: the requested measurement still counts, then the
// robot holds.
TEST(MissionExecutive, DeclarationWhileSensingWaitsForTheMeasurement) {
  MissionExecutive e(kGrid, testParams());
  double now = 0.0;
  std::string why;
  Commands c;
  e.start({5.0, 5.0, 0.0}, now);
  const SensingAction a{kGrid.index(1, 1), Heading::kWest};
  ASSERT_TRUE(e.onAction(a, now).send_goal);
  now += 1.0;
  e.onPose(at(a), now);
  e.onGoalResult(GoalOutcome::kSucceeded, "", now);
  now += 0.6;
  ASSERT_TRUE(e.tick(now).measure);
  ASSERT_EQ(e.state(), MissionState::kSensing);
  EXPECT_FALSE(e.declare(now, &c, &why));
  EXPECT_NE(why.find("once the requested measurement is in"), std::string::npos) << why;
  EXPECT_EQ(e.state(), MissionState::kSensing);
  now += 0.1;
  c = e.onMeasurement(true, "", now);
  EXPECT_TRUE(c.state_changed);
  EXPECT_EQ(e.counters().measurements, 1u);
  EXPECT_EQ(e.state(), MissionState::kDeclared);
}

TEST(PlannerExclusion, SelectActionAndRandomActionSkipExcludedCells) {
  const GridGeometry grid{3, 3, 10.0};
  const ActionSet actions(grid, FovParams{});
  PlanningParams params;
  params.excluded_cells.assign(grid.cellCount(), false);
  // Reward highest for actions in cell 4; exclude it.
  std::vector<double> rewards;
  for (int id : actions.feasibleIds()) rewards.push_back(SensingAction::fromId(id).cell == 4 ? 10.0 : 1.0);
  Rng rng(1);
  EXPECT_EQ(selectAction(actions, rewards, 0, params, rng).action.cell, 4);
  params.excluded_cells[4] = true;
  for (int i = 0; i < 200; ++i) {
    const Decision d = selectAction(actions, rewards, 0, params, rng);
    EXPECT_NE(d.action.cell, 4);
    EXPECT_NE(randomAction(actions, params, rng).cell, 4);
  }
  params.excluded_cells.assign(grid.cellCount(), true);
  EXPECT_THROW(selectAction(actions, rewards, 0, params, rng), std::runtime_error);
  EXPECT_THROW(randomAction(actions, params, rng), std::runtime_error);
}

}  // namespace
}  // namespace unik
