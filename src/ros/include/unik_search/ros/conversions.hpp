#pragma once
// Conversions between unik_core types and unik_search messages. Each returns
// false (leaving *out unspecified) when the input cannot be represented;
// the content of measurements is judged by unik::validateMeasurement(), not
// here, so that a malformed message arrives there unchanged and gets a reason.
#include <cstdint>
#include <string>
#include <vector>

#include <Eigen/Core>
#include <geometry_msgs/Pose.h>
#include <nav_msgs/OccupancyGrid.h>
#include <unik_search/Belief.h>
#include <unik_search/GridGeometry.h>
#include <unik_search/GroundTruth.h>
#include <unik_search/Measurement.h>
#include <unik_search/SensingAction.h>

#include "unik_search/core/action.hpp"
#include "unik_search/core/belief_tracker.hpp"
#include "unik_search/core/grid.hpp"
#include "unik_search/core/map_blocking.hpp"
#include "unik_search/core/measurement.hpp"
#include "unik_search/core/measurement_journal.hpp"
#include "unik_search/core/world.hpp"

namespace unik::node {

// Planar pose in the map frame: position [m] at z = 0, yaw [rad] about +z
// (REP-103: 0 = east, counter-clockwise positive).
geometry_msgs::Pose planarPose(double x_m, double y_m, double yaw_rad);
// Yaw [rad] in (-pi, pi] of a pose's orientation (assumed planar).
double yawOf(const geometry_msgs::Pose& pose);

// Grid: fails on an invalid grid (GridGeometry::validate()).
bool toMessage(const unik::GridGeometry& grid, unik_search::GridGeometry* msg);
bool fromMessage(const unik_search::GridGeometry& msg, unik::GridGeometry* grid);

// Action with the pose it implies on `grid`; fails when the cell is off the
// grid or the heading is not one of the four.
bool toMessage(const unik::SensingAction& action, const unik::GridGeometry& grid,
               unik_search::SensingAction* msg);
// Copies cell and heading as they are (an out-of-range heading keeps its value
// for validateMeasurement to name); the pose is ignored. Never fails.
bool fromMessage(const unik_search::SensingAction& msg, unik::SensingAction* action);

// Measurement without header (the caller stamps it) and with boot_epoch 0;
// fails only when its action cannot be converted.
bool toMessage(const unik::Measurement& measurement, const unik::GridGeometry& grid,
               unik_search::Measurement* msg);
// Lossless copy of every field but header and boot_epoch. Never fails.
bool fromMessage(const unik_search::Measurement& msg, unik::Measurement* measurement);
// The message with its team identity and signed packet; sender_utime from
// header.stamp [us]. Never fails (content is judged by validateMeasurement later).
unik::MeasurementRecord toRecord(const unik_search::Measurement& msg);
// Back to a message (header.stamp from sender_utime, no packet); fails only
// when the action cannot be converted (see toMessage(Measurement)).
bool toMessage(const unik::MeasurementRecord& record, const unik::GridGeometry& grid,
               unik_search::Measurement* msg);

// Belief: toMessage fails when mean/variance do not have one entry per cell
// or the grid is invalid; fromMessage also fails on an inconsistent message
// (support off the grid or unsorted, counts that do not add up) and then says
// why in *error when given.
bool toMessage(const BeliefState& belief, unik_search::Belief* msg);
bool fromMessage(const unik_search::Belief& msg, BeliefState* belief, std::string* error = nullptr);

// Ground truth: fails on an invalid grid or a target / start cell off it.
bool toMessage(const unik::World& world, const std::vector<int>& robot_start_cells,
               unik_search::GroundTruth* msg);
bool fromMessage(const unik_search::GroundTruth& msg, unik::World* world,
                 std::vector<int>* robot_start_cells);

// The posterior mean as an occupancy grid: `lo` (no target) .. `hi`
// (target), the mean clipped to [0, 1] and rounded; origin at the map
// origin, one grid cell per occupancy cell. Fails when the mean does not
// match the grid or not 0 <= lo < hi <= 100. The ground station uses 1..98,
// the full blue-to-red ramp of RViz's costmap scheme (0 is drawn transparent).
bool toOccupancyGrid(const BeliefState& belief, nav_msgs::OccupancyGrid* msg, int lo = 0, int hi = 100);

// A navigation map (nav_msgs/OccupancyGrid, e.g. map_server's) as plain
// data; fails with *error when its origin is not a planar rotation (a unit
// quaternion about z) or its size does not fit an int. Its content is judged
// by OccupancyMap::validate().
bool fromMessage(const nav_msgs::OccupancyGrid& msg, unik::OccupancyMap* map, std::string* error);

}  // namespace unik::node
