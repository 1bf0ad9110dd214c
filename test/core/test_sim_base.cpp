// SimBase (sim_base_node's motion and failures, no master): straight-line
// travel at the set speed and turn rate, preemption, blocked and rejected
// cells, and the random abort rate over many goals.
#include <gtest/gtest.h>

#include <cmath>

#include "unik_search/core/sim_base.hpp"

namespace unik {
namespace {

const unik::GridGeometry kGrid{4, 4, 10.0};

// Advances in steps of dt until the goal ends; returns the event and its time.
BaseEvent runUntilDone(SimBase& base, double* now, double dt, std::string* why, double limit_s = 1000.0) {
  const double end = *now + limit_s;
  while (*now < end) {
    *now += dt;
    const BaseEvent e = base.advance(*now, why);
    if (e != BaseEvent::kNone) return e;
  }
  return BaseEvent::kNone;
}

TEST(SimBase, DrivesStraightAtItsSpeedThenTurnsToTheGoalYaw) {
  SimBaseParams p;
  p.speed_mps = 2.0;
  p.turn_rate_rad_s = M_PI / 2;  // 90 deg/s
  SimBase base(kGrid, p, {5.0, 5.0, 0.0});
  ASSERT_EQ(base.setGoal({25.0, 5.0, M_PI / 2}, 0.0), "");
  double now = 0.0;
  std::string why;
  // Halfway after 5 s, on the line, facing east.
  for (int i = 0; i < 50; ++i) base.advance(now += 0.1, &why);
  EXPECT_NEAR(base.pose().x_m, 15.0, 1e-9);
  EXPECT_NEAR(base.pose().y_m, 5.0, 1e-12);
  EXPECT_NEAR(base.pose().yaw_rad, 0.0, 1e-12);
  EXPECT_TRUE(base.active());
  // 20 m at 2 m/s = 10 s, then 90 deg at 90 deg/s = 1 s.
  EXPECT_EQ(runUntilDone(base, &now, 0.1, &why), BaseEvent::kSucceeded);
  EXPECT_NEAR(now, 11.0, 0.1 + 1e-9);
  EXPECT_NEAR(base.pose().x_m, 25.0, 1e-9);
  EXPECT_NEAR(base.pose().yaw_rad, M_PI / 2, 1e-12);
  EXPECT_FALSE(base.active());
}

TEST(SimBase, ANewGoalPreemptsAndCancelStops) {
  SimBase base(kGrid, SimBaseParams{}, {5.0, 5.0, 0.0});
  std::string why;
  base.setGoal({35.0, 5.0, 0.0}, 0.0);
  base.advance(3.0, &why);  // 3 m along x
  base.setGoal({8.0, 35.0, 0.0}, 3.0);
  base.advance(4.0, &why);
  EXPECT_GT(base.pose().y_m, 5.0) << "heads for the new goal";
  base.cancel();
  const unik::PlanarPose stopped = base.pose();
  EXPECT_EQ(base.advance(10.0, &why), BaseEvent::kNone);
  EXPECT_EQ(base.pose().x_m, stopped.x_m);
  EXPECT_EQ(base.pose().y_m, stopped.y_m);
}

TEST(SimBase, BlockedCellsAbortAfterThePlanDelayRejectedCellsAtOnce) {
  SimBaseParams p;
  p.blocked_cells = {5};
  p.rejected_cells = {6};
  p.plan_delay_s = 0.5;
  ASSERT_EQ(p.validate(kGrid), "");
  SimBase base(kGrid, p, {5.0, 5.0, 0.0});
  std::string why;
  ASSERT_EQ(base.setGoal({15.0, 15.0, 0.0}, 0.0), "");  // cell 5
  EXPECT_EQ(base.advance(0.4, &why), BaseEvent::kNone);
  EXPECT_EQ(base.advance(0.5, &why), BaseEvent::kAborted);
  EXPECT_NE(why.find("cell 5"), std::string::npos) << why;
  EXPECT_NEAR(base.pose().x_m, 5.0, 1e-12) << "never drove";
  const std::string rejected = base.setGoal({25.0, 15.0, 0.0}, 1.0);  // cell 6
  EXPECT_NE(rejected.find("cell 6"), std::string::npos) << rejected;
  EXPECT_FALSE(base.active());
  p.blocked_cells = {16};
  EXPECT_NE(p.validate(kGrid).find("off the 4x4 grid"), std::string::npos);
  p.blocked_cells = {};
  p.abort_probability = 1.5;
  EXPECT_NE(p.validate(kGrid).find("abort_probability"), std::string::npos);
}

TEST(SimBase, CellsTheMapBlocksAbortLikeBlockedCellsAndANewMapReplacesThem) {
  SimBaseParams p;
  p.blocked_cells = {5};
  p.plan_delay_s = 0.5;
  SimBase base(kGrid, p, {5.0, 5.0, 0.0});
  base.setMapBlocked({9});
  EXPECT_TRUE(base.blocked(5));
  EXPECT_TRUE(base.blocked(9));
  std::string why;
  ASSERT_EQ(base.setGoal({15.0, 25.0, 0.0}, 0.0), "");  // cell 9
  EXPECT_EQ(base.advance(0.6, &why), BaseEvent::kAborted);
  EXPECT_NE(why.find("no path to cell 9: it is blocked in the map"), std::string::npos) << why;
  EXPECT_NEAR(base.pose().x_m, 5.0, 1e-12) << "never drove";
  base.setMapBlocked({});  // the new map frees it; blocked_cells stay
  EXPECT_FALSE(base.blocked(9));
  EXPECT_TRUE(base.blocked(5));
  ASSERT_EQ(base.setGoal({15.0, 25.0, 0.0}, 1.0), "");
  double now = 1.0;
  EXPECT_EQ(runUntilDone(base, &now, 0.1, &why), BaseEvent::kSucceeded);
}

// Random aborts: over 4000 goals the aborted share is p within 4 standard
// errors; the same seed aborts the same goals.
TEST(SimBase, RandomAbortsHappenAtTheSetRate) {
  SimBaseParams p;
  p.abort_probability = 0.1;
  p.speed_mps = 100.0;
  p.seed = 11;
  auto run = [&](std::vector<bool>* aborted) {
    SimBase base(kGrid, p, {5.0, 5.0, 0.0});
    double now = 0.0;
    std::string why;
    for (int g = 0; g < 4000; ++g) {
      const double x = (g % 2) ? 5.0 : 35.0;
      base.setGoal({x, 5.0, 0.0}, now);
      const BaseEvent e = runUntilDone(base, &now, 0.05, &why);
      aborted->push_back(e == BaseEvent::kAborted);
      if (e == BaseEvent::kAborted) {
        EXPECT_NE(why.find("before the goal"), std::string::npos) << why;
        base.setGoal({x, 5.0, 0.0}, now);  // finish it to keep the pattern
        runUntilDone(base, &now, 0.05, &why);
      }
    }
  };
  std::vector<bool> first, second;
  run(&first);
  run(&second);
  EXPECT_EQ(first, second);
  double share = 0.0;
  for (bool a : first) share += a;
  share /= first.size();
  const double standard_error = std::sqrt(0.1 * 0.9 / first.size());
  EXPECT_NEAR(share, 0.1, 4 * standard_error);
}

}  // namespace
}  // namespace unik
