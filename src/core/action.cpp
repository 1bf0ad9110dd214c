#include "unik_search/core/action.hpp"

#include <algorithm>
#include <cmath>

namespace unik {

const char* toString(Heading heading) {
  switch (heading) {
    case Heading::kNorth: return "north";
    case Heading::kEast: return "east";
    case Heading::kSouth: return "south";
    case Heading::kWest: return "west";
  }
  return "invalid";
}

std::optional<Heading> headingFromInt(int value) {
  if (value < 0 || value >= kHeadingCount) return std::nullopt;
  return static_cast<Heading>(value);
}

Eigen::Vector2d headingDirection(Heading heading) {
  switch (heading) {
    case Heading::kNorth: return {0.0, 1.0};
    case Heading::kEast: return {1.0, 0.0};
    case Heading::kSouth: return {0.0, -1.0};
    case Heading::kWest: return {-1.0, 0.0};
  }
  return {0.0, 0.0};
}

double headingYaw(Heading heading) {
  const Eigen::Vector2d d = headingDirection(heading);
  return std::atan2(d.y(), d.x());
}

std::string FovParams::validate() const {
  if (!(half_angle_deg > 0.0 && half_angle_deg <= 180.0)) {
    return "fov half angle must be in (0, 180] deg, got " + std::to_string(half_angle_deg);
  }
  if (!(max_range_cells > 0.0 && max_range_cells <= 1000.0)) {
    return "fov max range must be in (0, 1000] cells, got " + std::to_string(max_range_cells);
  }
  return {};
}

std::vector<FovCell> fieldOfView(const GridGeometry& grid, const SensingAction& action,
                                 const FovParams& params) {
  std::vector<FovCell> cells;
  if (!grid.containsIndex(action.cell)) return cells;
  // A small tolerance keeps cells exactly on the +-45 deg edges or exactly at
  // the maximum range (e.g. (3,4) at 5 cells) inside despite rounding.
  constexpr double kEps = 1e-9;
  const CellCoord origin = grid.coord(action.cell);
  const Eigen::Vector2d dir = headingDirection(action.heading);
  const double half_angle = params.half_angle_deg * M_PI / 180.0;
  const int reach = static_cast<int>(std::ceil(params.max_range_cells));
  for (int dy = -reach; dy <= reach; ++dy) {
    for (int dx = -reach; dx <= reach; ++dx) {
      const int x = origin.x + dx;
      const int y = origin.y + dy;
      if (!grid.contains(x, y)) continue;
      const double range = std::hypot(static_cast<double>(dx), static_cast<double>(dy));
      if (range <= 0.0 || range > params.max_range_cells + kEps) continue;
      const double along = dir.x() * dx + dir.y() * dy;
      const double across = dir.x() * dy - dir.y() * dx;  // CCW positive
      const double bearing = std::atan2(across, along);
      if (std::abs(bearing) > half_angle + kEps) continue;
      cells.push_back({grid.index(x, y), range, bearing});
    }
  }
  std::sort(cells.begin(), cells.end(), [](const FovCell& a, const FovCell& b) {
    if (std::abs(a.range_cells - b.range_cells) > 1e-12) return a.range_cells < b.range_cells;
    if (std::abs(a.bearing_rad - b.bearing_rad) > 1e-12) return a.bearing_rad < b.bearing_rad;
    return a.cell < b.cell;
  });
  return cells;
}

ActionSet::ActionSet(const GridGeometry& grid, const FovParams& params)
    : grid_(grid), params_(params) {
  const int count = grid.cellCount() * kHeadingCount;
  fovs_.resize(count);
  for (int id = 0; id < count; ++id) {
    fovs_[id] = fieldOfView(grid, SensingAction::fromId(id), params);
    if (!fovs_[id].empty()) {
      feasible_.push_back(id);
      max_fov_ = std::max(max_fov_, static_cast<int>(fovs_[id].size()));
    }
  }
}

}  // namespace unik
