#include "unik_search/ros/markers.hpp"

namespace unik_ros {

std_msgs::ColorRGBA color(double r, double g, double b, double a) {
  std_msgs::ColorRGBA c;
  c.r = static_cast<float>(r);
  c.g = static_cast<float>(g);
  c.b = static_cast<float>(b);
  c.a = static_cast<float>(a);
  return c;
}

std_msgs::ColorRGBA robotColor(int robot, double alpha) {
  // Every colour has green >= 0.5: the heat map (RViz's costmap ramp, dark
  // blue 0 through magenta to red 1) has none, so a robot stands out on any
  // cell; none is the targets' yellow or the stale robots' grey.
  static const double palette[kRobotColors][3] = {{0.0, 0.85, 0.95}, {1.0, 0.5, 0.05}, {0.17, 0.8, 0.17},
                                                  {0.95, 0.95, 0.95}, {0.6, 1.0, 0.3}, {1.0, 0.55, 0.75},
                                                  {0.55, 0.8, 1.0}, {0.9, 0.75, 0.45}};
  const double* c = palette[((robot % kRobotColors) + kRobotColors) % kRobotColors];
  return color(c[0], c[1], c[2], alpha);
}

geometry_msgs::Point point(const Eigen::Vector2d& xy, double z) {
  geometry_msgs::Point p;
  p.x = xy.x();
  p.y = xy.y();
  p.z = z;
  return p;
}

visualization_msgs::Marker gridLinesMarker(const unik::GridGeometry& grid, const std_msgs::Header& header) {
  const double cell = grid.cell_size_m;
  visualization_msgs::Marker lines;
  lines.header = header;
  lines.ns = "grid";
  lines.type = visualization_msgs::Marker::LINE_LIST;
  lines.action = visualization_msgs::Marker::ADD;
  lines.pose.orientation.w = 1.0;
  lines.scale.x = 0.02 * cell;
  lines.color = color(0.6, 0.6, 0.6, 0.6);
  for (int x = 0; x <= grid.width; ++x) {
    lines.points.push_back(point({x * cell, 0.0}, 0.0));
    lines.points.push_back(point({x * cell, grid.height * cell}, 0.0));
  }
  for (int y = 0; y <= grid.height; ++y) {
    lines.points.push_back(point({0.0, y * cell}, 0.0));
    lines.points.push_back(point({grid.width * cell, y * cell}, 0.0));
  }
  return lines;
}

}  // namespace unik_ros
