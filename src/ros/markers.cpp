#include "unik_search/ros/markers.hpp"

#include <algorithm>
#include <cmath>

namespace unik::node {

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

visualization_msgs::Marker marker(const std_msgs::Header& header, const char* ns, int id, int type) {
  visualization_msgs::Marker m;
  m.header = header;
  m.ns = ns;
  m.id = id;
  m.type = type;
  m.action = visualization_msgs::Marker::ADD;
  m.pose.orientation.w = 1.0;
  return m;
}

visualization_msgs::Marker gridLinesMarker(const unik::GridGeometry& grid, const std_msgs::Header& header) {
  const double cell = grid.cell_size_m;
  visualization_msgs::Marker lines = marker(header, "grid", 0, visualization_msgs::Marker::LINE_LIST);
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

bool LabelBox::overlaps(const LabelBox& other) const {
  return std::abs(centre.x() - other.centre.x()) < 0.5 * (width_m + other.width_m) &&
         std::abs(centre.y() - other.centre.y()) < 0.5 * (height_m + other.height_m);
}

LabelBox textBox(const std::string& text, const Eigen::Vector2d& centre, double line_height_m) {
  size_t lines = 1, longest = 0, current = 0;
  for (char c : text) {
    if (c == '\n') {
      ++lines;
      current = 0;
    } else {
      longest = std::max(longest, ++current);
    }
  }
  constexpr double kGlyphWidth = 0.62;  // of a line height
  constexpr double kLineSpacing = 1.2;  // line pitch over text height
  return {centre, kGlyphWidth * line_height_m * static_cast<double>(longest),
          kLineSpacing * line_height_m * static_cast<double>(lines)};
}

std::vector<LabelBox> placeLabels(const std::vector<LabelBox>& wanted) {
  std::vector<LabelBox> placed;
  placed.reserve(wanted.size());
  for (LabelBox box : wanted) {
    // Each move goes strictly up past one placed label, so at most
    // placed.size() moves are needed.
    for (bool moved = true; moved;) {
      moved = false;
      for (const LabelBox& other : placed) {
        if (!box.overlaps(other)) continue;
        box.centre.y() = other.centre.y() + 0.5 * (other.height_m + box.height_m) + 1e-6;
        moved = true;
      }
    }
    placed.push_back(box);
  }
  return placed;
}

}  // namespace unik::node
