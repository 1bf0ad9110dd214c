// The ground station's pieces without a master: team_view_node's markers and
// unik_status's board.
#include <cmath>
#include <limits>
#include <random>
#include <vector>

#include <gtest/gtest.h>

#include "unik_search/ros/markers.hpp"
#include "unik_search/ros/status_board.hpp"
#include "unik_search/ros/team_view.hpp"

namespace unik::node {
namespace {

unik::GridGeometry grid4x3() {
  unik::GridGeometry g;
  g.width = 4;
  g.height = 3;
  g.cell_size_m = 10.0;
  return g;
}

const visualization_msgs::Marker* find(const visualization_msgs::MarkerArray& a, const std::string& ns, int id) {
  for (const auto& m : a.markers) {
    if (m.ns == ns && m.id == id) return &m;
  }
  return nullptr;
}

RobotView liveRobot(int id) {
  RobotView r;
  r.robot_id = id;
  r.heard = true;
  r.stale = false;
  r.heard_ago_s = 0.4;
  r.state = "sensing";
  r.pose = unik::PlanarPose{25.0, 15.0, 0.0};
  r.track.path = {4, 5, 6};
  r.track.measurements = 3;
  r.fov = {7, 11};
  return r;
}

TEST(TeamMarkers, DrawsEachRobotInItsColourAndStaleOnesGreyWithTheTimeSince) {
  std_msgs::Header header;
  header.frame_id = "map";
  RobotView stale = liveRobot(1);
  stale.stale = true;
  stale.heard_ago_s = 12.3;
  const auto markers = teamMarkers(grid4x3(), header, {liveRobot(0), stale}, {}, "unik");
  ASSERT_FALSE(markers.markers.empty());
  EXPECT_EQ(markers.markers[0].action, visualization_msgs::Marker::DELETEALL) << "old targets disappear";
  ASSERT_TRUE(find(markers, "grid", 0));

  const auto* arrow = find(markers, "robots", 0);
  ASSERT_TRUE(arrow);
  EXPECT_EQ(arrow->header.frame_id, "map");
  EXPECT_DOUBLE_EQ(arrow->pose.position.x, 25.0);
  EXPECT_DOUBLE_EQ(arrow->pose.position.y, 15.0);
  EXPECT_FLOAT_EQ(arrow->color.r, robotColor(0, 1.0).r);
  EXPECT_FLOAT_EQ(arrow->color.b, robotColor(0, 1.0).b);
  const auto* path = find(markers, "paths", 0);
  ASSERT_TRUE(path);
  ASSERT_EQ(path->points.size(), 3u);
  EXPECT_DOUBLE_EQ(path->points[0].x, 5.0);  // cell 4 = (0, 1): centre (5, 15) m
  EXPECT_DOUBLE_EQ(path->points[0].y, 15.0);
  const auto* fov = find(markers, "fov", 0);
  ASSERT_TRUE(fov);
  EXPECT_EQ(fov->points.size(), 2u);
  const auto* label = find(markers, "labels", 0);
  ASSERT_TRUE(label);
  EXPECT_EQ(label->text, "robot 0: sensing, 3 meas");

  const auto* grey = find(markers, "robots", 1);
  ASSERT_TRUE(grey);
  EXPECT_FLOAT_EQ(grey->color.r, grey->color.g) << "grey";
  EXPECT_FLOAT_EQ(grey->color.g, grey->color.b);
  EXPECT_EQ(find(markers, "labels", 1)->text, "robot 1:\nnot heard for 12 s");
}

// The heat map ramps from dark blue through magenta to red with no green
// (RViz's costmap palette): every robot colour has green >= 0.5, and none
// is near the targets' yellow, the stale grey or another robot's colour.
TEST(TeamMarkers, RobotColoursStandOutOnTheHeatMapAndFromEachOther) {
  auto distance = [](const std_msgs::ColorRGBA& a, double r, double g, double b) {
    return std::sqrt((a.r - r) * (a.r - r) + (a.g - g) * (a.g - g) + (a.b - b) * (a.b - b));
  };
  for (int i = 0; i < kRobotColors; ++i) {
    const std_msgs::ColorRGBA c = robotColor(i, 1.0);
    EXPECT_GE(c.g, 0.5f) << "robot " << i;
    EXPECT_GE(distance(c, 1.0, 1.0, 0.2), 0.3) << "robot " << i << " vs the targets' yellow";
    EXPECT_GE(distance(c, 0.62, 0.62, 0.62), 0.3) << "robot " << i << " vs the stale grey";
    for (int j = 0; j < i; ++j) {
      const std_msgs::ColorRGBA d = robotColor(j, 1.0);
      EXPECT_GE(distance(c, d.r, d.g, d.b), 0.3) << "robots " << i << " and " << j;
    }
  }
  EXPECT_FLOAT_EQ(robotColor(kRobotColors + 2, 1.0).r, robotColor(2, 1.0).r) << "the palette repeats";
}

TEST(TeamMarkers, ARobotWithoutPoseOrPathDrawsNothingAndTargetsCarryTheirProbability) {
  std_msgs::Header header;
  RobotView unknown;
  unknown.robot_id = 2;
  const auto markers = teamMarkers(grid4x3(), header, {unknown}, {{11, 0.87}, {0, 0.5}}, "occupancy");
  EXPECT_FALSE(find(markers, "robots", 2));
  EXPECT_FALSE(find(markers, "paths", 2));
  EXPECT_FALSE(find(markers, "fov", 2));
  const auto* first = find(markers, "target_labels", 0);
  ASSERT_TRUE(first);
  EXPECT_EQ(first->text, "p 0.87");
  EXPECT_DOUBLE_EQ(first->pose.position.x, 35.0);  // cell 11 = (3, 2)
  EXPECT_DOUBLE_EQ(first->pose.position.y, 25.0);
  ASSERT_TRUE(find(markers, "targets", 1));
  EXPECT_EQ(teamMarkers(grid4x3(), header, {}, {{3, 0.25}}, "unik").markers.back().text, "mean 0.25");
}

unik_search::PeerStatus peer(int id, bool heard, double ago, bool stale, double loss) {
  unik_search::PeerStatus p;
  p.robot_id = id;
  p.heard = heard;
  p.heard_ago = ago;
  p.stale = stale;
  p.link_loss = loss;
  p.mission_state_name = heard ? "driving" : "unknown";
  p.measurements_own = heard ? 9 : -1;
  p.probability_done = heard ? 0.25 * id : -1.0;  // from its heartbeats (v5); -1 unknown
  p.gaps = 2;
  return p;
}

TEST(TeamMarkers, WithoutTeamStatusARobotIsHeardByItsMeasurements) {
  RobotView never;
  markHeardByMeasurements(std::numeric_limits<double>::quiet_NaN(), 100.0, 30.0, &never);
  EXPECT_FALSE(never.heard);
  EXPECT_TRUE(never.stale);
  RobotView recent;
  markHeardByMeasurements(95.0, 100.0, 30.0, &recent);
  EXPECT_TRUE(recent.heard);
  EXPECT_FALSE(recent.stale);
  EXPECT_DOUBLE_EQ(recent.heard_ago_s, 5.0);
  EXPECT_EQ(recent.state, "unknown");
  RobotView old;
  markHeardByMeasurements(60.0, 100.0, 30.0, &old);
  EXPECT_TRUE(old.heard);
  EXPECT_TRUE(old.stale);
  EXPECT_DOUBLE_EQ(old.heard_ago_s, 40.0);
  RobotView clock_step;  // the wall clock stepped back: heard just now, not -3 s ago
  markHeardByMeasurements(103.0, 100.0, 30.0, &clock_step);
  EXPECT_DOUBLE_EQ(clock_step.heard_ago_s, 0.0);
  EXPECT_FALSE(clock_step.stale);
}

TEST(LabelLayout, LabelsInOneSpotStackUpwardsAndTheFirstKeepsItsPlace) {
  const LabelBox a = textBox("robot 0: sensing, 3 meas", {25.0, 20.0}, 4.5);
  EXPECT_NEAR(a.width_m, 0.62 * 4.5 * 24, 1e-9);  // 24 characters
  EXPECT_NEAR(a.height_m, 1.2 * 4.5, 1e-9);
  const LabelBox stale = textBox("robot 1:\nnot heard for 12 s", {25.0, 20.0}, 4.5);
  EXPECT_NEAR(stale.height_m, 2 * 1.2 * 4.5, 1e-9);  // two lines
  EXPECT_NEAR(stale.width_m, 0.62 * 4.5 * 18, 1e-9);  // the longer line
  const std::vector<LabelBox> placed = placeLabels({a, stale, a});
  ASSERT_EQ(placed.size(), 3u);
  EXPECT_EQ(placed[0].centre, a.centre);
  // Each just above the one below it: 20 + (5.4 + 10.8) / 2, then + (10.8 + 5.4) / 2.
  EXPECT_NEAR(placed[1].centre.y(), 28.1, 1e-5);
  EXPECT_NEAR(placed[2].centre.y(), 36.2, 1e-5);
  EXPECT_DOUBLE_EQ(placed[2].centre.x(), 25.0);
}

TEST(LabelLayout, RobotLabelsNeverOverlapWhereverTheRobotsAre) {
  // 500 arrangements of 6 robots (some stale: two-line labels) on a 4x3 grid
  // of 10 m cells, robots often in one cell or side by side.
  std::mt19937 rng(11);
  std::uniform_int_distribution<int> cell(0, 11);
  int moved = 0;
  for (int trial = 0; trial < 500; ++trial) {
    std::vector<RobotView> robots;
    for (int id = 0; id < 6; ++id) {
      RobotView r = liveRobot(id);
      const int c = cell(rng);
      r.pose = unik::PlanarPose{(c % 4 + 0.5) * 10.0, (c / 4 + 0.5) * 10.0, 0.0};
      r.stale = (trial + id) % 3 == 0;
      r.heard_ago_s = 12.0;
      robots.push_back(r);
    }
    std_msgs::Header header;
    const auto markers = teamMarkers(grid4x3(), header, robots, {}, "occupancy");
    std::vector<LabelBox> boxes;
    for (const auto& m : markers.markers) {
      if (m.ns != "labels") continue;
      boxes.push_back(textBox(m.text, {m.pose.position.x, m.pose.position.y}, m.scale.z));
      // A label moved off its robot has a leader line from the robot to it.
      const auto* leader = find(markers, "label_leaders", m.id);
      if (leader) {
        ++moved;
        ASSERT_EQ(leader->points.size(), 2u);
        EXPECT_DOUBLE_EQ(leader->points[0].x, robots[m.id].pose->x_m);
        EXPECT_DOUBLE_EQ(leader->points[0].y, robots[m.id].pose->y_m);
      }
    }
    ASSERT_EQ(boxes.size(), 6u);
    for (size_t i = 0; i < boxes.size(); ++i) {
      for (size_t j = i + 1; j < boxes.size(); ++j) {
        ASSERT_FALSE(boxes[i].overlaps(boxes[j])) << "trial " << trial << ": labels " << i << " and " << j;
      }
    }
  }
  EXPECT_GT(moved, 500) << "the arrangements put robots close enough to move labels";
}

TEST(StatusBoard, ShowsEveryRobotItsStateAndTheTeamsRecoveryEstimate) {
  StatusBoardInput in;
  in.source = "/team";
  unik_search::TeamStatus s;
  s.robot_id = -1;
  s.team_size = 3;
  s.peer_stale_after = 5.0;
  s.peers = {peer(0, true, 0.5, false, 0.25), peer(1, true, 12.0, true, -1.0), peer(2, false, 0.0, true, -1.0)};
  s.peers[0].mission_state_name = "declared";
  in.status = s;
  BeliefState b;
  b.method = "unik";
  b.grid = grid4x3();
  b.mean = Eigen::VectorXd::Zero(12);
  b.mean[5] = 0.9;
  b.mean[7] = 0.6;
  b.support = {5, 7};
  b.measurements_per_robot = {8, 4, 0};
  b.probability_done = std::numeric_limits<double>::quiet_NaN();  // UnIK's cannot say
  in.belief = b;
  const std::string board = renderStatusBoard(in);
  EXPECT_NE(board.find("team of 3, heard by the observer"), std::string::npos) << board;
  EXPECT_NE(board.find("0      declared         8        9   0.000    0.5 s ago   25 %      2 ok"), std::string::npos)
      << board;
  EXPECT_NE(board.find("1      driving          4        9   0.250   12.0 s ago      ?      2 STALE"),
            std::string::npos)
      << board;
  EXPECT_NE(board.find("2      unknown          0        -       -        never      ?      2 NEVER HEARD"),
            std::string::npos)
      << board;
  EXPECT_NE(board.find("(unik, 0.0 s old): 12 measurements from 2 robots; P(done) -\n"), std::string::npos)
      << board;
  EXPECT_NE(board.find("likely targets: 2  cell 5 (1,1) 0.90, cell 7 (3,1) 0.60"), std::string::npos) << board;
  // The occupancy filter's mean is a probability per cell: the sum is the expected count.
  in.belief->method = "occupancy";
  in.belief->probability_done = 0.9613;
  in.belief->declared = true;
  in.belief->measurements_at_declaration = 11;
  EXPECT_NE(renderStatusBoard(in).find(
                "12 measurements from 2 robots; expected targets 1.5; P(done) 0.961, declared at 11\n"),
            std::string::npos)
      << renderStatusBoard(in);
}

TEST(StatusBoard, SaysWhatIsMissingBeforeAnythingArrived) {
  StatusBoardInput in;
  in.source = "/gs";
  const std::string board = renderStatusBoard(in);
  EXPECT_NE(board.find("unik_status  /gs"), std::string::npos) << board;
  EXPECT_NE(board.find("no team_status yet"), std::string::npos) << board;
  EXPECT_NE(board.find("team belief: none yet"), std::string::npos) << board;
}

}  // namespace
}  // namespace unik::node
