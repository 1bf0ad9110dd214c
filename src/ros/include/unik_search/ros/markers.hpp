#pragma once
// Pieces of RViz markers shared by world_node (simulation) and
// team_view_node (ground station): colours, points, the grid outline.
#include <string>
#include <vector>

#include <Eigen/Core>
#include <geometry_msgs/Point.h>
#include <std_msgs/ColorRGBA.h>
#include <std_msgs/Header.h>
#include <visualization_msgs/Marker.h>

#include "unik_search/core/grid.hpp"

namespace unik::node {

std_msgs::ColorRGBA color(double r, double g, double b, double a);
// Robot i's colour (the palette repeats after kRobotColors robots).
constexpr int kRobotColors = 8;
std_msgs::ColorRGBA robotColor(int robot, double alpha);
// A map-frame point: xy [m] at height z [m].
geometry_msgs::Point point(const Eigen::Vector2d& xy, double z);
// A marker to add: header, namespace, id, type, identity orientation.
visualization_msgs::Marker marker(const std_msgs::Header& header, const char* ns, int id, int type);
// The grid's cell borders as one LINE_LIST (namespace "grid", id 0).
visualization_msgs::Marker gridLinesMarker(const unik::GridGeometry& grid, const std_msgs::Header& header);

// A text label's box in the map frame [m], centred at `centre`.
struct LabelBox {
  Eigen::Vector2d centre;
  double width_m = 0.0;
  double height_m = 0.0;
  bool overlaps(const LabelBox& other) const;
};
// The box RViz draws for TEXT_VIEW_FACING `text` of `line_height_m` per line,
// centred at `centre` (its glyphs are about 0.62 line heights wide; a little
// wider counts as overlapping sooner).
LabelBox textBox(const std::string& text, const Eigen::Vector2d& centre, double line_height_m);
// Places labels in order: each where it wants to be, or moved up just above
// the label it would overlap, until it overlaps none placed before it. Labels
// never overlap, wherever their robots are; the first keeps its place.
std::vector<LabelBox> placeLabels(const std::vector<LabelBox>& wanted);

}  // namespace unik::node
