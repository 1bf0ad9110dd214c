#pragma once
// Test helper: a measurement of given rows and readings, ranges from the grid.
#include <cmath>
#include <vector>

#include "unik_search/core/grid.hpp"
#include "unik_search/core/measurement.hpp"

namespace unik::test {

// Rows `cells` read `y` from `action`; each range is the cell-centre distance [cells].
inline Measurement rowsMeasurement(const GridGeometry& grid, SensingAction action, const std::vector<int>& cells,
                                   const std::vector<double>& y) {
  Measurement m;
  m.action = action;
  m.cells = cells;
  m.y = y;
  const CellCoord o = grid.coord(action.cell);
  for (int cell : cells) {
    const CellCoord c = grid.coord(cell);
    m.ranges.push_back(std::hypot(double(c.x - o.x), double(c.y - o.y)));
  }
  return m;
}

}  // namespace unik::test
