#include "unik_search/core/map_blocking.hpp"

#include <algorithm>
#include <array>
#include <cmath>

#include <Eigen/Core>

namespace unik {

namespace {

using Quad = std::array<Eigen::Vector2d, 4>;

// Whether the projections of a and b on `axis` overlap by more than eps.
bool overlapOn(const Eigen::Vector2d& axis, const Quad& a, const Quad& b, double eps) {
  double a_lo = a[0].dot(axis), a_hi = a_lo, b_lo = b[0].dot(axis), b_hi = b_lo;
  for (int k = 1; k < 4; ++k) {
    a_lo = std::min(a_lo, a[k].dot(axis));
    a_hi = std::max(a_hi, a[k].dot(axis));
    b_lo = std::min(b_lo, b[k].dot(axis));
    b_hi = std::max(b_hi, b[k].dot(axis));
  }
  return std::min(a_hi, b_hi) - std::max(a_lo, b_lo) > eps;
}

// The search column or row of coordinate v [cells], clamped to [0, last]
// before the cast (a far-away map must not overflow int).
int clampedIndex(double v, int last) { return static_cast<int>(std::clamp(std::floor(v), 0.0, static_cast<double>(last))); }

}  // namespace

std::string OccupancyMap::validate() const {
  if (width < 1 || height < 1) {
    return "the occupancy grid is " + std::to_string(width) + "x" + std::to_string(height) + " cells (empty)";
  }
  const long long cells = static_cast<long long>(width) * height;
  if (static_cast<long long>(data.size()) != cells) {
    return "the occupancy grid has " + std::to_string(data.size()) + " values for " + std::to_string(width) + "x" +
           std::to_string(height) + " = " + std::to_string(cells) + " cells";
  }
  if (!(resolution_m > 0.0) || !std::isfinite(resolution_m)) {
    return "the occupancy grid's resolution must be > 0 [m/cell], got " + std::to_string(resolution_m);
  }
  if (!std::isfinite(origin_x_m) || !std::isfinite(origin_y_m) || !std::isfinite(origin_yaw_rad)) {
    return "the occupancy grid's origin is not finite";
  }
  for (size_t k = 0; k < data.size(); ++k) {
    if (data[k] < -1 || data[k] > 100) {
      return "the occupancy grid's value " + std::to_string(data[k]) + " at index " + std::to_string(k) +
             " is neither -1 (unknown) nor in [0, 100]";
    }
  }
  return {};
}

std::string MapBlockingParams::validate() const {
  if (occupied_threshold < 1 || occupied_threshold > 100) {
    return "occupied_threshold must be in [1, 100], got " + std::to_string(occupied_threshold);
  }
  return {};
}

std::vector<int> blockedSearchCells(const GridGeometry& grid, const OccupancyMap& map, const MapBlockingParams& params) {
  std::vector<char> blocked(static_cast<size_t>(grid.cellCount()), 0);
  const double s = grid.cell_size_m;
  const double r = map.resolution_m;
  // Positive area: more than a rounding error of the smaller cell's side.
  const double eps = 1e-9 * std::min(s, r);
  const Eigen::Vector2d u(std::cos(map.origin_yaw_rad), std::sin(map.origin_yaw_rad));  // the map's x axis
  const Eigen::Vector2d v(-u.y(), u.x());
  const Eigen::Vector2d origin(map.origin_x_m, map.origin_y_m);
  for (int j = 0; j < map.height; ++j) {
    for (int i = 0; i < map.width; ++i) {
      const int8_t value = map.data[static_cast<size_t>(j) * static_cast<size_t>(map.width) + static_cast<size_t>(i)];
      const bool occupied = value < 0 ? params.unknown_blocks : value >= params.occupied_threshold;
      if (!occupied) continue;
      const Quad m = {origin + r * (i * u + j * v), origin + r * ((i + 1) * u + j * v),
                      origin + r * ((i + 1) * u + (j + 1) * v), origin + r * (i * u + (j + 1) * v)};
      double lo_x = m[0].x(), hi_x = lo_x, lo_y = m[0].y(), hi_y = lo_y;
      for (const Eigen::Vector2d& c : m) {
        lo_x = std::min(lo_x, c.x());
        hi_x = std::max(hi_x, c.x());
        lo_y = std::min(lo_y, c.y());
        hi_y = std::max(hi_y, c.y());
      }
      if (hi_x <= 0.0 || hi_y <= 0.0 || lo_x >= grid.width * s || lo_y >= grid.height * s) continue;  // off the grid
      const int x0 = clampedIndex(lo_x / s, grid.width - 1);
      const int x1 = clampedIndex(hi_x / s, grid.width - 1);
      const int y0 = clampedIndex(lo_y / s, grid.height - 1);
      const int y1 = clampedIndex(hi_y / s, grid.height - 1);
      for (int y = y0; y <= y1; ++y) {
        for (int x = x0; x <= x1; ++x) {
          const Quad c = {Eigen::Vector2d(x * s, y * s), Eigen::Vector2d((x + 1) * s, y * s),
                          Eigen::Vector2d((x + 1) * s, (y + 1) * s), Eigen::Vector2d(x * s, (y + 1) * s)};
          // Separating axes of two rectangles: the sides of each.
          if (overlapOn(Eigen::Vector2d::UnitX(), m, c, eps) && overlapOn(Eigen::Vector2d::UnitY(), m, c, eps) &&
              overlapOn(u, m, c, eps) && overlapOn(v, m, c, eps)) {
            blocked[static_cast<size_t>(grid.index(x, y))] = 1;
          }
        }
      }
    }
  }
  std::vector<int> cells;
  for (int k = 0; k < grid.cellCount(); ++k) {
    if (blocked[static_cast<size_t>(k)]) cells.push_back(k);
  }
  return cells;
}

}  // namespace unik
