// TeamTracks and likelyTargets: what the ground station draws of a team.
#include <cmath>

#include <gtest/gtest.h>

#include "unik_search/core/team_view.hpp"

namespace unik {
namespace {

GridGeometry grid4() {
  GridGeometry g;
  g.width = 4;
  g.height = 3;
  g.cell_size_m = 10.0;
  return g;
}

TEST(TeamTracks, PathFollowsSequenceOrderWhateverTheArrivalOrder) {
  TeamTracks tracks(grid4(), 2, 100);
  std::string error;
  // Arrival 2, 0, 1 (a re-offer fills the gap late); the path is by sequence.
  ASSERT_TRUE(tracks.add(1, 7, 2, {6, Heading::kWest}, &error)) << error;
  ASSERT_TRUE(tracks.add(1, 7, 0, {4, Heading::kEast}, &error)) << error;
  ASSERT_TRUE(tracks.add(1, 7, 1, {5, Heading::kEast}, &error)) << error;
  ASSERT_TRUE(tracks.add(1, 7, 1, {5, Heading::kEast}, &error)) << "a duplicate is accepted and changes nothing";
  const RobotTrack t = tracks.track(1);
  EXPECT_EQ(t.path, (std::vector<int>{4, 5, 6}));
  EXPECT_EQ(t.measurements, 3u);
  ASSERT_TRUE(t.last);
  EXPECT_EQ(t.last->cell, 6);
  // A later boot epoch comes after every sequence of the earlier one; the
  // same cell twice in a row is one path point.
  ASSERT_TRUE(tracks.add(1, 9, 0, {6, Heading::kNorth}, &error));
  EXPECT_EQ(tracks.track(1).path, (std::vector<int>{4, 5, 6}));
  EXPECT_EQ(tracks.track(1).last->heading, Heading::kNorth);
  EXPECT_TRUE(tracks.track(0).path.empty());
  EXPECT_FALSE(tracks.track(0).last);
}

TEST(TeamTracks, KeepsTheLatestMaxPathActions) {
  TeamTracks tracks(grid4(), 1, 2);
  std::string error;
  for (uint64_t s = 0; s < 5; ++s) ASSERT_TRUE(tracks.add(0, 1, s, {static_cast<int>(s), Heading::kEast}, &error));
  EXPECT_EQ(tracks.track(0).path, (std::vector<int>{3, 4}));
  EXPECT_EQ(tracks.track(0).measurements, 5u);
}

TEST(TeamTracks, RefusesRobotsOutsideTheTeamAndActionsOffTheGrid) {
  TeamTracks tracks(grid4(), 2, 10);
  std::string error;
  EXPECT_FALSE(tracks.add(2, 1, 0, {0, Heading::kEast}, &error));
  EXPECT_NE(error.find("robot 2"), std::string::npos) << error;
  EXPECT_FALSE(tracks.add(-1, 1, 0, {0, Heading::kEast}, &error));
  EXPECT_FALSE(tracks.add(0, 1, 0, {12, Heading::kEast}, &error));
  EXPECT_NE(error.find("off the 4x3 grid"), std::string::npos) << error;
  EXPECT_FALSE(tracks.add(0, 1, 0, {1, static_cast<Heading>(7)}, &error));
  EXPECT_NE(error.find("heading 7"), std::string::npos) << error;
  EXPECT_TRUE(tracks.track(0).path.empty()) << "nothing kept";
}

TEST(TeamTracks, PoseIsTheReportedOneElseTheLastActionsCellAndHeading) {
  TeamTracks tracks(grid4(), 2, 10);
  std::string error;
  EXPECT_FALSE(tracks.pose(0, std::nullopt)) << "nothing known";
  ASSERT_TRUE(tracks.add(0, 1, 0, {6, Heading::kNorth}, &error));  // cell (2, 1): centre (25, 15) m
  const auto from_action = tracks.pose(0, std::nullopt);
  ASSERT_TRUE(from_action);
  EXPECT_DOUBLE_EQ(from_action->x_m, 25.0);
  EXPECT_DOUBLE_EQ(from_action->y_m, 15.0);
  EXPECT_NEAR(from_action->yaw_rad, M_PI / 2, 1e-12);
  const auto reported = tracks.pose(0, PlanarPose{3.0, 4.0, -1.0});
  ASSERT_TRUE(reported);
  EXPECT_DOUBLE_EQ(reported->x_m, 3.0);
  EXPECT_DOUBLE_EQ(reported->yaw_rad, -1.0);
}

TEST(LikelyTargets, SupportByProbabilityClampedAndCapped) {
  Eigen::VectorXd mean(5);
  mean << 0.1, 1.4, 0.6, std::nan(""), 0.6;
  const auto targets = likelyTargets(mean, {0, 1, 2, 3, 4, 9}, 3);
  ASSERT_EQ(targets.size(), 3u);
  EXPECT_EQ(targets[0].cell, 1);
  EXPECT_DOUBLE_EQ(targets[0].probability, 1.0) << "clamped";
  EXPECT_EQ(targets[1].cell, 2) << "ties: lower index first";
  EXPECT_EQ(targets[2].cell, 4);
  EXPECT_TRUE(likelyTargets(mean, {3}, 5).empty()) << "non-finite: 0, not likely";
  EXPECT_TRUE(likelyTargets(Eigen::VectorXd::Zero(5), {0, 1, 2, 3, 4}, 5).empty())
      << "a prior belief's support is every cell; none is likely";
}

}  // namespace
}  // namespace unik
