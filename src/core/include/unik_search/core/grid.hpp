#pragma once
// Grid geometry. Cells are indexed row-major: index = y * width + x, with x
// growing east and y growing north (REP-103 map frame: x east, y north).
#include <string>

#include <Eigen/Core>

namespace unik {

struct CellCoord {
  int x = 0;
  int y = 0;
  bool operator==(const CellCoord& o) const { return x == o.x && y == o.y; }
};

struct GridGeometry {
  int width = 16;             // [cells] along x (east)
  int height = 16;            // [cells] along y (north)
  double cell_size_m = 15.0;  // [m] side of one square cell

  int cellCount() const { return width * height; }
  bool contains(int x, int y) const { return x >= 0 && y >= 0 && x < width && y < height; }
  bool containsIndex(int index) const { return index >= 0 && index < cellCount(); }
  int index(int x, int y) const { return y * width + x; }
  CellCoord coord(int index) const { return {index % width, index / width}; }
  // Centre of a cell in map coordinates [m]; cell (0,0) spans [0, cell_size)^2.
  Eigen::Vector2d cellCenterMeters(int index) const;
  // The cell containing a map point [m], or -1 when outside the grid.
  int cellAtMeters(const Eigen::Vector2d& point_m) const;
  // Empty when valid, else a message naming the bad field.
  std::string validate() const;
  bool operator==(const GridGeometry& o) const {
    return width == o.width && height == o.height && cell_size_m == o.cell_size_m;
  }
};

// Parses "WxH" (e.g. "16x16"); returns false on malformed text or sizes < 1.
bool parseGridSize(const std::string& text, int* width, int* height);

}  // namespace unik
