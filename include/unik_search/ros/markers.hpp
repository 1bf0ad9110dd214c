#pragma once
// Pieces of RViz markers shared by world_node (simulation) and
// team_view_node (ground station): colours, points, the grid outline.
#include <Eigen/Core>
#include <geometry_msgs/Point.h>
#include <std_msgs/ColorRGBA.h>
#include <std_msgs/Header.h>
#include <visualization_msgs/Marker.h>

#include "unik_search/core/grid.hpp"

namespace unik_ros {

std_msgs::ColorRGBA color(double r, double g, double b, double a);
// Robot j's colour (a palette of 8, repeating), with alpha.
// Robot i's colour (the palette repeats after kRobotColors robots).
constexpr int kRobotColors = 8;
std_msgs::ColorRGBA robotColor(int robot, double alpha);
// A map-frame point: xy [m] at height z [m].
geometry_msgs::Point point(const Eigen::Vector2d& xy, double z);
// The grid's cell borders as one LINE_LIST (namespace "grid", id 0).
visualization_msgs::Marker gridLinesMarker(const unik::GridGeometry& grid, const std_msgs::Header& header);

}  // namespace unik_ros
