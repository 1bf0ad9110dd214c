// Conversions core <-> messages: round trips and edge cases. No ROS master.
#include <cmath>
#include <cstring>
#include <tuple>
#include <cstdint>
#include <limits>

#include <gtest/gtest.h>

#include "unik_search/core/estimator.hpp"
#include "unik_search/core/rng.hpp"
#include "unik_search/core/sensor.hpp"
#include "unik_search/ros/conversions.hpp"

namespace {

using unik::BeliefState;
using unik::node::fromMessage;
using unik::node::toMessage;

unik::GridGeometry grid(int w, int h, double cell = 15.0) {
  unik::GridGeometry g;
  g.width = w;
  g.height = h;
  g.cell_size_m = cell;
  return g;
}

// Bitwise equality, so that NaN payloads and -0.0 count as preserved.
bool sameBits(double a, double b) { return std::memcmp(&a, &b, sizeof(double)) == 0; }

void expectSameMeasurement(const unik::Measurement& a, const unik::Measurement& b) {
  EXPECT_EQ(a.agent_id, b.agent_id);
  EXPECT_EQ(a.sequence, b.sequence);
  EXPECT_EQ(a.action.cell, b.action.cell);
  EXPECT_EQ(static_cast<int>(a.action.heading), static_cast<int>(b.action.heading));
  EXPECT_EQ(a.cells, b.cells);
  ASSERT_EQ(a.y.size(), b.y.size());
  for (size_t i = 0; i < a.y.size(); ++i) EXPECT_TRUE(sameBits(a.y[i], b.y[i])) << "y[" << i << "]";
  ASSERT_EQ(a.ranges.size(), b.ranges.size());
  for (size_t i = 0; i < a.ranges.size(); ++i) {
    EXPECT_TRUE(sameBits(a.ranges[i], b.ranges[i])) << "ranges[" << i << "]";
  }
  ASSERT_EQ(a.visibility.size(), b.visibility.size());
  for (size_t i = 0; i < a.visibility.size(); ++i) {
    EXPECT_TRUE(sameBits(a.visibility[i], b.visibility[i])) << "visibility[" << i << "]";
  }
}

TEST(GridConversion, RoundTrip) {
  const unik::GridGeometry g = grid(7, 5, 2.5);
  unik_search::GridGeometry msg;
  ASSERT_TRUE(toMessage(g, &msg));
  EXPECT_EQ(msg.width, 7);
  EXPECT_EQ(msg.height, 5);
  EXPECT_EQ(msg.cell_size, 2.5);
  unik::GridGeometry back;
  ASSERT_TRUE(fromMessage(msg, &back));
  EXPECT_EQ(back, g);
}

TEST(GridConversion, RejectsInvalidGrids) {
  unik_search::GridGeometry msg;
  unik::GridGeometry out;
  for (auto [w, h, c] : {std::tuple{0, 5, 1.0}, {5, -1, 1.0}, {5, 5, 0.0}, {5, 5, -2.0},
                         {5, 5, std::numeric_limits<double>::quiet_NaN()},
                         {5, 5, std::numeric_limits<double>::infinity()},
                         {std::numeric_limits<int32_t>::max(), std::numeric_limits<int32_t>::max(), 1.0}}) {
    msg.width = w;
    msg.height = h;
    msg.cell_size = c;
    EXPECT_FALSE(fromMessage(msg, &out)) << w << "x" << h << " of " << c;
    EXPECT_FALSE(toMessage(grid(w, h, c), &msg));
  }
}

TEST(ActionConversion, PoseIsTheCellCentreFacingTheHeading) {
  const unik::GridGeometry g = grid(7, 5, 2.0);
  // cell (3, 2) = index 17, centre (7 m, 5 m); REP-103 yaw: E 0, N pi/2, W pi, S -pi/2.
  const std::pair<unik::Heading, double> cases[] = {{unik::Heading::kEast, 0.0},
                                                    {unik::Heading::kNorth, M_PI / 2},
                                                    {unik::Heading::kWest, M_PI},
                                                    {unik::Heading::kSouth, -M_PI / 2}};
  for (const auto& [heading, yaw] : cases) {
    unik_search::SensingAction msg;
    ASSERT_TRUE(toMessage(unik::SensingAction{17, heading}, g, &msg));
    EXPECT_EQ(msg.cell, 17);
    EXPECT_EQ(msg.heading, static_cast<uint8_t>(heading));
    EXPECT_DOUBLE_EQ(msg.pose.position.x, 7.0);
    EXPECT_DOUBLE_EQ(msg.pose.position.y, 5.0);
    EXPECT_DOUBLE_EQ(msg.pose.position.z, 0.0);
    const auto& q = msg.pose.orientation;
    EXPECT_NEAR(q.x * q.x + q.y * q.y + q.z * q.z + q.w * q.w, 1.0, 1e-12);
    EXPECT_NEAR(std::remainder(unik::node::yawOf(msg.pose) - yaw, 2 * M_PI), 0.0, 1e-12) << unik::toString(heading);
    unik::SensingAction back;
    ASSERT_TRUE(fromMessage(msg, &back));
    EXPECT_EQ(back, (unik::SensingAction{17, heading}));
  }
  // The message constants agree with the core's enum.
  EXPECT_EQ(unik_search::SensingAction::NORTH, static_cast<int>(unik::Heading::kNorth));
  EXPECT_EQ(unik_search::SensingAction::EAST, static_cast<int>(unik::Heading::kEast));
  EXPECT_EQ(unik_search::SensingAction::SOUTH, static_cast<int>(unik::Heading::kSouth));
  EXPECT_EQ(unik_search::SensingAction::WEST, static_cast<int>(unik::Heading::kWest));
}

TEST(ActionConversion, RefusesToPublishInvalidActionsButKeepsReceivedOnesAsTheyAre) {
  const unik::GridGeometry g = grid(4, 4);
  unik_search::SensingAction msg;
  EXPECT_FALSE(toMessage(unik::SensingAction{16, unik::Heading::kNorth}, g, &msg));
  EXPECT_FALSE(toMessage(unik::SensingAction{-1, unik::Heading::kNorth}, g, &msg));
  EXPECT_FALSE(toMessage(unik::SensingAction{0, static_cast<unik::Heading>(4)}, g, &msg));
  // Received: an out-of-range heading and cell survive for validation to name.
  msg.cell = std::numeric_limits<int32_t>::min();
  msg.heading = 255;
  unik::SensingAction back;
  ASSERT_TRUE(fromMessage(msg, &back));
  EXPECT_EQ(back.cell, std::numeric_limits<int32_t>::min());
  EXPECT_EQ(static_cast<int>(back.heading), 255);
}

TEST(MeasurementConversion, RoundTripsASimulatedMeasurementExactly) {
  const unik::GridGeometry g = grid(16, 16);
  unik::Rng rng(11);
  const unik::World world = unik::World::random(g, 5, rng);
  const unik::SimulatedSensor sensor(world, unik::SensorModel{});
  const unik::Measurement m = sensor.sense({5 * 16 + 7, unik::Heading::kWest}, 3, 41, rng);
  ASSERT_FALSE(m.cells.empty());
  unik_search::Measurement msg;
  ASSERT_TRUE(toMessage(m, g, &msg));
  EXPECT_EQ(msg.boot_epoch, 0u);
  EXPECT_EQ(msg.robot_id, 3);
  EXPECT_EQ(msg.sequence, 41u);
  unik::Measurement back;
  ASSERT_TRUE(fromMessage(msg, &back));
  expectSameMeasurement(m, back);
  EXPECT_TRUE(unik::validateMeasurement(back, g, 4).ok());
}

TEST(MeasurementConversion, KeepsMalformedContentForValidationToReject) {
  const unik::GridGeometry g = grid(8, 8);
  unik::Measurement m;
  m.agent_id = 1;
  m.sequence = std::numeric_limits<uint64_t>::max();
  m.action = {9, unik::Heading::kEast};
  m.cells = {10, 11, std::numeric_limits<int>::max(), std::numeric_limits<int>::min()};
  m.y = {std::numeric_limits<double>::quiet_NaN(), std::numeric_limits<double>::infinity(), -0.0,
         std::numeric_limits<double>::max(), 1e-320};
  m.ranges = {1.0, -std::numeric_limits<double>::infinity()};
  unik_search::Measurement msg;
  ASSERT_TRUE(toMessage(m, g, &msg));
  unik::Measurement back;
  ASSERT_TRUE(fromMessage(msg, &back));
  expectSameMeasurement(m, back);
  EXPECT_EQ(unik::validateMeasurement(back, g, 2).error, unik::MeasurementError::kLengthMismatch);

  // Equal lengths: the NaN is what validation finds.
  back.cells = {10, 11, 12};
  back.y = {0.5, std::numeric_limits<double>::quiet_NaN(), 0.1};
  back.ranges = {1.0, 1.0, 2.0};
  ASSERT_TRUE(toMessage(back, g, &msg));
  unik::Measurement again;
  ASSERT_TRUE(fromMessage(msg, &again));
  EXPECT_EQ(unik::validateMeasurement(again, g, 2).error, unik::MeasurementError::kNonFinite);
}

// Visibility (issue 21): kept bit for bit, none stays none (every row fully
// seen), and a NaN, a share outside [0, 1] or a wrong length survives the
// conversion for validateMeasurement to refuse by name.
TEST(MeasurementConversion, VisibilityRoundTripsAndBadVisibilityIsLeftForValidation) {
  const unik::GridGeometry g = grid(8, 8);
  unik::Measurement m;
  m.agent_id = 1;
  m.action = {9, unik::Heading::kEast};
  m.cells = {10, 11, 12};
  m.y = {0.5, 0.9, 0.1};
  m.ranges = {1.0, 2.0, 3.0};
  unik_search::Measurement msg;
  unik::Measurement back;
  for (const std::vector<double>& visibility : {std::vector<double>{}, {1.0, 0.0, 0.1 + 0.2}}) {
    m.visibility = visibility;
    ASSERT_TRUE(toMessage(m, g, &msg));
    ASSERT_TRUE(fromMessage(msg, &back));
    expectSameMeasurement(m, back);
    EXPECT_TRUE(unik::validateMeasurement(back, g, 2).ok());
  }
  const struct {
    std::vector<double> visibility;
    unik::MeasurementError error;
  } bad[] = {{{1.0, std::numeric_limits<double>::quiet_NaN(), 1.0}, unik::MeasurementError::kNonFinite},
             {{1.0, -0.1, 1.0}, unik::MeasurementError::kValueOutOfRange},
             {{1.0, 1.1, 1.0}, unik::MeasurementError::kValueOutOfRange},
             {{1.0, 1.0}, unik::MeasurementError::kLengthMismatch}};
  for (const auto& c : bad) {
    m.visibility = c.visibility;
    ASSERT_TRUE(toMessage(m, g, &msg));
    ASSERT_TRUE(fromMessage(msg, &back));
    expectSameMeasurement(m, back);
    EXPECT_EQ(unik::validateMeasurement(back, g, 2).error, c.error);
  }
}

TEST(MeasurementConversion, EmptyMeasurementRoundTrips) {
  const unik::GridGeometry g = grid(3, 3);
  unik::Measurement m;
  m.action = {4, unik::Heading::kSouth};
  unik_search::Measurement msg;
  ASSERT_TRUE(toMessage(m, g, &msg));
  unik::Measurement back;
  ASSERT_TRUE(fromMessage(msg, &back));
  expectSameMeasurement(m, back);
  EXPECT_EQ(unik::validateMeasurement(back, g, 1).error, unik::MeasurementError::kEmpty);
}

TEST(MeasurementConversion, CannotPublishAnActionOffTheGrid) {
  unik::Measurement m;
  m.action = {100, unik::Heading::kSouth};
  unik_search::Measurement msg;
  EXPECT_FALSE(toMessage(m, grid(3, 3), &msg));
}

BeliefState someBelief() {
  BeliefState b;
  b.robot_id = 2;
  b.method = "unik";
  b.grid = grid(4, 3, 7.5);
  b.mean = Eigen::VectorXd::LinSpaced(12, -0.25, 1.5);
  b.mean[3] = std::numeric_limits<double>::max();
  b.mean[4] = -std::numeric_limits<double>::denorm_min();
  b.variance = Eigen::VectorXd::Constant(12, 0.5);
  b.variance[7] = 1e300;
  b.support = unik::estimatedSupport(b.mean);
  b.measurements_per_robot = {4, 0, 7, std::numeric_limits<uint32_t>::max() - 11};
  b.probability_done = 0.953125;
  b.declared = true;
  b.measurements_at_declaration = 10;
  return b;
}

TEST(BeliefConversion, RoundTripsExactly) {
  const BeliefState b = someBelief();
  unik_search::Belief msg;
  ASSERT_TRUE(toMessage(b, &msg));
  EXPECT_EQ(msg.measurements_integrated, std::numeric_limits<uint32_t>::max());
  EXPECT_EQ(msg.robots_heard, 3u);
  BeliefState back;
  std::string error;
  ASSERT_TRUE(fromMessage(msg, &back, &error)) << error;
  EXPECT_EQ(back.robot_id, b.robot_id);
  EXPECT_EQ(back.method, b.method);
  EXPECT_EQ(back.grid, b.grid);
  for (int i = 0; i < 12; ++i) {
    EXPECT_TRUE(sameBits(back.mean[i], b.mean[i])) << i;
    EXPECT_TRUE(sameBits(back.variance[i], b.variance[i])) << i;
  }
  EXPECT_EQ(back.support, b.support);
  EXPECT_EQ(back.measurements_per_robot, b.measurements_per_robot);
  EXPECT_EQ(back.probability_done, b.probability_done);
  EXPECT_TRUE(back.declared);
  EXPECT_EQ(back.measurements_at_declaration, 10u);
  // A method that cannot say sends NaN: it passes as NaN.
  msg.probability_done = std::numeric_limits<double>::quiet_NaN();
  ASSERT_TRUE(fromMessage(msg, &back, &error)) << error;
  EXPECT_TRUE(std::isnan(back.probability_done));
}

TEST(BeliefConversion, RejectsInconsistentMessagesWithAReason) {
  unik_search::Belief good;
  ASSERT_TRUE(toMessage(someBelief(), &good));
  BeliefState out;
  std::string error;
  struct Case {
    const char* expect;
    void (*spoil)(unik_search::Belief&);
  };
  const Case cases[] = {
      {"mean/variance", [](unik_search::Belief& m) { m.mean.pop_back(); }},
      {"mean/variance", [](unik_search::Belief& m) { m.variance.push_back(0.0); }},
      {"invalid grid", [](unik_search::Belief& m) { m.grid.width = 0; }},
      {"off the grid", [](unik_search::Belief& m) { m.support.push_back(12); }},
      {"not sorted", [](unik_search::Belief& m) { m.support = {5, 2}; }},
      {"not sorted", [](unik_search::Belief& m) { m.support = {5, 5}; }},
      {"adds up", [](unik_search::Belief& m) { m.measurements_integrated -= 1; }},
      {"robots_heard", [](unik_search::Belief& m) { m.robots_heard = 4; }},
      {"probability_done", [](unik_search::Belief& m) { m.probability_done = 1.5; }},
      {"probability_done", [](unik_search::Belief& m) { m.probability_done = -0.1; }},
      {"declared", [](unik_search::Belief& m) { m.measurements_at_declaration = 0; }},
      {"declared", [](unik_search::Belief& m) { m.declared = false; }},
  };
  for (const Case& c : cases) {
    unik_search::Belief msg = good;
    c.spoil(msg);
    error.clear();
    EXPECT_FALSE(fromMessage(msg, &out, &error)) << c.expect;
    EXPECT_NE(error.find(c.expect), std::string::npos) << "error '" << error << "' should say " << c.expect;
  }
  BeliefState bad = someBelief();
  bad.mean.resize(11);
  EXPECT_FALSE(toMessage(bad, &good));
}

TEST(GroundTruthConversion, RoundTripsAndRejectsCellsOffTheGrid) {
  const unik::GridGeometry g = grid(6, 4);
  const unik::World world = unik::World::fromTargets(g, {23, 0, 7});
  unik_search::GroundTruth msg;
  ASSERT_TRUE(toMessage(world, {5, 0, 23}, &msg));
  unik::World back;
  std::vector<int> starts;
  ASSERT_TRUE(fromMessage(msg, &back, &starts));
  EXPECT_EQ(back.targets, (std::vector<int>{0, 7, 23}));
  EXPECT_EQ(back.grid, g);
  EXPECT_EQ(starts, (std::vector<int>{5, 0, 23}));
  msg.targets.push_back(24);
  EXPECT_FALSE(fromMessage(msg, &back, &starts));
  msg.targets.pop_back();
  msg.robot_start_cells.push_back(-1);
  EXPECT_FALSE(fromMessage(msg, &back, &starts));
  EXPECT_FALSE(toMessage(world, {24}, &msg));
}

TEST(HeatMap, ScalesTheClippedMeanToPercentRowMajorFromTheOrigin) {
  BeliefState b = someBelief();
  b.mean << 0.0, 0.5, 1.0, 2.0, -1.0, 0.004, 0.006, 0.999, std::numeric_limits<double>::quiet_NaN(), 0.25,
      0.75, 0.1;
  nav_msgs::OccupancyGrid msg;
  ASSERT_TRUE(unik::node::toOccupancyGrid(b, &msg));
  EXPECT_EQ(msg.info.width, 4u);
  EXPECT_EQ(msg.info.height, 3u);
  EXPECT_FLOAT_EQ(msg.info.resolution, 7.5f);
  EXPECT_EQ(msg.info.origin.position.x, 0.0);
  EXPECT_EQ(msg.info.origin.orientation.w, 1.0);
  const std::vector<int8_t> expected{0, 50, 100, 100, 0, 0, 1, 100, 0, 25, 75, 10};
  EXPECT_EQ(msg.data, expected);
}


TEST(HeatMap, AValueRangeMapsZeroToLoAndOneToHi) {
  BeliefState b = someBelief();
  b.mean << 0.0, 0.5, 1.0, 2.0, -1.0, 0.004, 0.006, 0.999, std::numeric_limits<double>::quiet_NaN(), 0.25,
      0.75, 0.1;
  nav_msgs::OccupancyGrid msg;
  ASSERT_TRUE(unik::node::toOccupancyGrid(b, &msg, 1, 98));
  // 1 + round(97 m), m clipped to [0, 1] (NaN: 0).
  const std::vector<int8_t> expected{1, 50, 98, 98, 1, 1, 2, 98, 1, 25, 74, 11};
  EXPECT_EQ(msg.data, expected);
  EXPECT_FALSE(unik::node::toOccupancyGrid(b, &msg, 5, 5));
  EXPECT_FALSE(unik::node::toOccupancyGrid(b, &msg, -1, 50));
  EXPECT_FALSE(unik::node::toOccupancyGrid(b, &msg, 0, 101));
}

// A nav_msgs/OccupancyGrid as the sim base reads it: sizes, resolution,
// origin and yaw copied; a tilted or non-unit origin quaternion refused.
TEST(NavigationMap, CopiesTheMapAndRefusesANonPlanarOrigin) {
  nav_msgs::OccupancyGrid msg;
  msg.info.width = 3;
  msg.info.height = 2;
  msg.info.resolution = 0.5f;
  msg.info.origin = unik::node::planarPose(-2.0, 7.5, M_PI / 2);
  msg.data = {0, 100, -1, 65, 0, 0};
  unik::OccupancyMap map;
  std::string error;
  ASSERT_TRUE(unik::node::fromMessage(msg, &map, &error)) << error;
  EXPECT_EQ(map.width, 3);
  EXPECT_EQ(map.height, 2);
  EXPECT_DOUBLE_EQ(map.resolution_m, 0.5);
  EXPECT_DOUBLE_EQ(map.origin_x_m, -2.0);
  EXPECT_DOUBLE_EQ(map.origin_y_m, 7.5);
  EXPECT_NEAR(map.origin_yaw_rad, M_PI / 2, 1e-12);
  EXPECT_EQ(map.data, (std::vector<int8_t>{0, 100, -1, 65, 0, 0}));
  EXPECT_EQ(map.validate(), "");
  msg.info.origin.orientation.x = 0.3;  // tilted
  EXPECT_FALSE(unik::node::fromMessage(msg, &map, &error));
  EXPECT_NE(error.find("quaternion about z"), std::string::npos) << error;
  msg.info.origin.orientation = geometry_msgs::Quaternion();  // all zero
  EXPECT_FALSE(unik::node::fromMessage(msg, &map, &error));
}

}  // namespace
