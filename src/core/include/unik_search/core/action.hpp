#pragma once
// Sensing actions: stand at a cell centre and look along one of four headings.
#include <array>
#include <optional>
#include <string>
#include <vector>

#include "unik_search/core/grid.hpp"

namespace unik {

enum class Heading : int { kNorth = 0, kEast = 1, kSouth = 2, kWest = 3 };
constexpr int kHeadingCount = 4;

const char* toString(Heading heading);
std::optional<Heading> headingFromInt(int value);
// Unit vector of the heading in grid coordinates (x east, y north).
Eigen::Vector2d headingDirection(Heading heading);
// Yaw of the heading in the map frame [rad], REP-103 (0 = east, CCW positive).
double headingYaw(Heading heading);

struct SensingAction {
  int cell = 0;  // index of the cell the robot stands in
  Heading heading = Heading::kNorth;
  bool operator==(const SensingAction& o) const { return cell == o.cell && heading == o.heading; }
  // Dense id in [0, 4 * cellCount): cell * 4 + heading.
  int id() const { return cell * kHeadingCount + static_cast<int>(heading); }
  static SensingAction fromId(int id) {
    return {id / kHeadingCount, static_cast<Heading>(id % kHeadingCount)};
  }
};

struct FovParams {
  double half_angle_deg = 45.0;  // [deg] cells within +-this of the heading
  double max_range_cells = 5.0;  // [cells] cells with centre distance in (0, max]
  std::string validate() const;
};

struct FovCell {
  int cell = 0;               // grid index
  double range_cells = 0.0;   // [cells] distance from the robot's cell centre
  double bearing_rad = 0.0;   // [rad] angle from the heading, CCW positive
};

// Cells whose centres lie within +-half_angle of the heading and at distance
// in (0, max_range] from the robot's cell centre, clipped to the grid. Ordered
// by range, then by bearing (clockwise to counter-clockwise), then by index.
std::vector<FovCell> fieldOfView(const GridGeometry& grid, const SensingAction& action,
                                 const FovParams& params);

// Every action of a grid with its field of view, computed once. Actions whose
// field of view holds no grid cell (looking straight out of the border) are
// infeasible.
class ActionSet {
 public:
  ActionSet(const GridGeometry& grid, const FovParams& params);

  const GridGeometry& grid() const { return grid_; }
  const FovParams& fovParams() const { return params_; }
  // Feasible action ids in increasing order.
  const std::vector<int>& feasibleIds() const { return feasible_; }
  const std::vector<FovCell>& fov(int action_id) const { return fovs_.at(action_id); }
  bool feasible(int action_id) const {
    return action_id >= 0 && action_id < static_cast<int>(fovs_.size()) && !fovs_[action_id].empty();
  }
  int maxFovSize() const { return max_fov_; }

 private:
  GridGeometry grid_;
  FovParams params_;
  std::vector<std::vector<FovCell>> fovs_;
  std::vector<int> feasible_;
  int max_fov_ = 0;
};

}  // namespace unik
