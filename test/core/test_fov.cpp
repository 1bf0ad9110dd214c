#include <gtest/gtest.h>

#include <algorithm>
#include <set>
#include <utility>

#include "unik_search/core/action.hpp"

namespace unik {
namespace {

using CellSet = std::set<std::pair<int, int>>;

CellSet fovSet(const GridGeometry& grid, int x, int y, Heading heading) {
  CellSet out;
  for (const FovCell& c : fieldOfView(grid, {grid.index(x, y), heading}, FovParams{})) {
    const CellCoord xy = grid.coord(c.cell);
    out.insert({xy.x, xy.y});
  }
  return out;
}

CellSet columns(std::initializer_list<std::tuple<int, int, int>> spans, bool x_major) {
  // Each tuple: (fixed coordinate, from, to) inclusive.
  CellSet out;
  for (const auto& [fixed, from, to] : spans) {
    for (int v = from; v <= to; ++v) out.insert(x_major ? std::make_pair(fixed, v) : std::make_pair(v, fixed));
  }
  return out;
}

const GridGeometry kGrid{16, 16, 15.0};

TEST(FieldOfView, MiddleLookingEast) {
  const CellSet expected =
      columns({{9, 7, 9}, {10, 6, 10}, {11, 5, 11}, {12, 5, 11}, {13, 8, 8}}, true);
  EXPECT_EQ(fovSet(kGrid, 8, 8, Heading::kEast), expected);
  EXPECT_EQ(expected.size(), 23u);
}

TEST(FieldOfView, MiddleLookingNorth) {
  const CellSet expected =
      columns({{9, 7, 9}, {10, 6, 10}, {11, 5, 11}, {12, 5, 11}, {13, 8, 8}}, false);
  EXPECT_EQ(fovSet(kGrid, 8, 8, Heading::kNorth), expected);
}

TEST(FieldOfView, MiddleLookingSouthAndWest) {
  EXPECT_EQ(fovSet(kGrid, 8, 8, Heading::kSouth),
            columns({{7, 7, 9}, {6, 6, 10}, {5, 5, 11}, {4, 5, 11}, {3, 8, 8}}, false));
  EXPECT_EQ(fovSet(kGrid, 8, 8, Heading::kWest),
            columns({{7, 7, 9}, {6, 6, 10}, {5, 5, 11}, {4, 5, 11}, {3, 8, 8}}, true));
}

TEST(FieldOfView, CornerLookingIntoTheGrid) {
  EXPECT_EQ(fovSet(kGrid, 0, 0, Heading::kNorth),
            columns({{1, 0, 1}, {2, 0, 2}, {3, 0, 3}, {4, 0, 3}, {5, 0, 0}}, false));
  EXPECT_EQ(fovSet(kGrid, 15, 15, Heading::kWest),
            columns({{14, 14, 15}, {13, 13, 15}, {12, 12, 15}, {11, 12, 15}, {10, 15, 15}}, true));
}

TEST(FieldOfView, CornerAndEdgeLookingOutAreEmpty) {
  EXPECT_TRUE(fovSet(kGrid, 0, 0, Heading::kSouth).empty());
  EXPECT_TRUE(fovSet(kGrid, 0, 0, Heading::kWest).empty());
  EXPECT_TRUE(fovSet(kGrid, 8, 15, Heading::kNorth).empty());
  EXPECT_TRUE(fovSet(kGrid, 15, 3, Heading::kEast).empty());
}

TEST(FieldOfView, EdgeLookingAlongIt) {
  EXPECT_EQ(fovSet(kGrid, 8, 0, Heading::kEast),
            columns({{9, 0, 1}, {10, 0, 2}, {11, 0, 3}, {12, 0, 3}, {13, 0, 0}}, true));
  EXPECT_EQ(fovSet(kGrid, 0, 8, Heading::kEast).size(), 23u);
}

TEST(FieldOfView, RangesAndBearings) {
  const auto fov = fieldOfView(kGrid, {kGrid.index(8, 8), Heading::kEast}, FovParams{});
  for (const FovCell& c : fov) {
    const CellCoord xy = kGrid.coord(c.cell);
    EXPECT_DOUBLE_EQ(c.range_cells, std::hypot(xy.x - 8.0, xy.y - 8.0));
    EXPECT_NEAR(c.bearing_rad, std::atan2(xy.y - 8.0, xy.x - 8.0), 1e-12);
  }
  // Ordered by range.
  EXPECT_TRUE(std::is_sorted(fov.begin(), fov.end(),
                             [](const FovCell& a, const FovCell& b) { return a.range_cells < b.range_cells; }));
}

TEST(ActionSet, CountsFeasibleActions) {
  const ActionSet actions(kGrid, FovParams{});
  // 1024 actions minus the 4 * 16 looking straight out of a border.
  EXPECT_EQ(actions.feasibleIds().size(), 1024u - 64u);
  EXPECT_EQ(actions.maxFovSize(), 23);
  EXPECT_FALSE(actions.feasible(SensingAction{kGrid.index(0, 0), Heading::kSouth}.id()));
  EXPECT_TRUE(actions.feasible(SensingAction{kGrid.index(0, 0), Heading::kNorth}.id()));
}

TEST(Grid, ParsesSizes) {
  int w = 0;
  int h = 0;
  EXPECT_TRUE(parseGridSize("16x8", &w, &h));
  EXPECT_EQ(w, 16);
  EXPECT_EQ(h, 8);
  for (const char* bad : {"", "16", "x16", "16x", "0x4", "4x0", "-1x4", "4x4x4", "ax4", "4 x4"}) {
    EXPECT_FALSE(parseGridSize(bad, &w, &h)) << bad;
  }
}

TEST(Grid, MetersRoundTrip) {
  const int cell = kGrid.index(3, 5);
  const Eigen::Vector2d c = kGrid.cellCenterMeters(cell);
  EXPECT_DOUBLE_EQ(c.x(), 52.5);
  EXPECT_DOUBLE_EQ(c.y(), 82.5);
  EXPECT_EQ(kGrid.cellAtMeters(c), cell);
  EXPECT_EQ(kGrid.cellAtMeters({-0.1, 3.0}), -1);
  EXPECT_EQ(kGrid.cellAtMeters({240.0, 3.0}), -1);
}

}  // namespace
}  // namespace unik
