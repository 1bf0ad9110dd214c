#pragma once
// Which search-grid cells a navigation map blocks (ROS-free): a
// nav_msgs/OccupancyGrid as plain data, and the rule that a search cell is
// blocked when any occupied map cell overlaps it with a positive area. The
// map's resolution, origin and rotation are its own; the search grid's cell
// (0,0) spans [0, cell_size)^2 in the same frame.
#include <cstdint>
#include <string>
#include <vector>

#include "unik_search/core/grid.hpp"

namespace unik {

// A nav_msgs/OccupancyGrid: data[j * width + i] is map cell (i, j), i along
// the origin's x axis; values 0..100 (occupancy %) or -1 (unknown).
struct OccupancyMap {
  int width = 0;              // [map cells]
  int height = 0;             // [map cells]
  double resolution_m = 0.0;  // [m] side of one map cell
  double origin_x_m = 0.0;    // [m] corner of map cell (0, 0) in the grid's frame
  double origin_y_m = 0.0;    // [m]
  double origin_yaw_rad = 0.0;
  std::vector<int8_t> data;
  // Empty when consistent, else what is wrong (sizes, resolution, values).
  std::string validate() const;
};

struct MapBlockingParams {
  int occupied_threshold = 65;  // a map cell with a value >= this is occupied, in [1, 100]
  bool unknown_blocks = false;  // whether an unknown (-1) map cell counts as occupied
  std::string validate() const;
};

// The search cells (sorted, each once) that an occupied map cell overlaps
// by more than a touching edge. Map cells off the search grid are ignored;
// search cells the map does not cover are not blocked. The map must be
// valid (OccupancyMap::validate).
std::vector<int> blockedSearchCells(const GridGeometry& grid, const OccupancyMap& map, const MapBlockingParams& params);

}  // namespace unik
