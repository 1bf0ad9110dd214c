// Which search cells a navigation map (nav_msgs/OccupancyGrid as plain data)
// blocks: hand-made maps with their own resolution, an offset origin and a
// rotation, the occupied threshold, unknown cells, touching edges, bad maps.
#include <gtest/gtest.h>

#include <cmath>

#include "unik_search/core/map_blocking.hpp"

namespace unik {
namespace {

const GridGeometry kGrid{4, 3, 10.0};  // cells 0..11, x in [0, 40), y in [0, 30) [m]

OccupancyMap emptyMap(int width, int height, double resolution, double x, double y, double yaw = 0.0) {
  OccupancyMap m;
  m.width = width;
  m.height = height;
  m.resolution_m = resolution;
  m.origin_x_m = x;
  m.origin_y_m = y;
  m.origin_yaw_rad = yaw;
  m.data.assign(static_cast<size_t>(width * height), 0);
  return m;
}

void set(OccupancyMap* m, int i, int j, int value) { m->data[static_cast<size_t>(j * m->width + i)] = static_cast<int8_t>(value); }

TEST(MapBlocking, FinerMapWithAnOffsetOriginBlocksTheCellsItsOccupiedCellsOverlap) {
  // 2.5 m map cells from (-5, 2.5): map cell (i, j) spans x in [-5 + 2.5 i, ...), y in [2.5 + 2.5 j, ...).
  OccupancyMap m = emptyMap(12, 6, 2.5, -5.0, 2.5);
  set(&m, 0, 0, 100);   // x [-5, -2.5): off the grid
  set(&m, 2, 0, 100);   // x [0, 2.5), y [2.5, 5): cell 0
  set(&m, 6, 1, 100);   // x [10, 12.5), y [5, 7.5): cell 1 only (its left edge touches cell 0)
  set(&m, 7, 3, 65);    // x [12.5, 15), y [10, 12.5): cell 5 (= the threshold; bottom edge touches cell 1)
  set(&m, 10, 1, 64);   // x [20, 22.5), y [5, 7.5): below the threshold
  set(&m, 11, 5, -1);   // x [22.5, 25), y [15, 17.5): cell 6 when unknown blocks
  ASSERT_EQ(m.validate(), "");
  MapBlockingParams p;
  EXPECT_EQ(blockedSearchCells(kGrid, m, p), (std::vector<int>{0, 1, 5}));
  p.unknown_blocks = true;
  EXPECT_EQ(blockedSearchCells(kGrid, m, p), (std::vector<int>{0, 1, 5, 6}));
  p.unknown_blocks = false;
  p.occupied_threshold = 64;
  EXPECT_EQ(blockedSearchCells(kGrid, m, p), (std::vector<int>{0, 1, 2, 5}));
}

TEST(MapBlocking, CoarserMapCellsBlockEverySearchCellTheyCover) {
  // 15 m map cells from (5, -5): (0, 0) spans x [5, 20), y [-5, 10); (1, 1) x [20, 35), y [10, 25).
  OccupancyMap m = emptyMap(2, 2, 15.0, 5.0, -5.0);
  set(&m, 0, 0, 100);
  set(&m, 1, 1, 90);
  EXPECT_EQ(blockedSearchCells(kGrid, m, MapBlockingParams{}), (std::vector<int>{0, 1, 6, 7, 10, 11}));
}

TEST(MapBlocking, RotatedMapsUseTheCellsTrueShapeNotItsBoundingBox) {
  // Yaw 90 deg: the map's x axis points north; one 10 m cell from (20, 0) spans x [10, 20], y [0, 10].
  OccupancyMap square = emptyMap(1, 1, 10.0, 20.0, 0.0, M_PI / 2);
  set(&square, 0, 0, 100);
  EXPECT_EQ(blockedSearchCells(kGrid, square, MapBlockingParams{}), (std::vector<int>{1}));
  // Yaw 45 deg: a 2 m diamond centred at (20.9, 9.3), |dx| + |dy| <= sqrt(2). Its bounding box
  // reaches cell 5 (x < 20, y > 10) too, the diamond does not (|-0.9| + |0.7| = 1.6 there).
  OccupancyMap diamond = emptyMap(1, 1, 2.0, 20.9, 9.3 - std::sqrt(2.0), M_PI / 4);
  set(&diamond, 0, 0, 100);
  EXPECT_EQ(blockedSearchCells(kGrid, diamond, MapBlockingParams{}), (std::vector<int>{1, 2, 6}));
}

TEST(MapBlocking, AMapFarAwayOrFreeBlocksNothing) {
  OccupancyMap far = emptyMap(2, 2, 1.0, 1e12, -1e12);
  far.data.assign(4, 100);
  EXPECT_TRUE(blockedSearchCells(kGrid, far, MapBlockingParams{}).empty());
  EXPECT_TRUE(blockedSearchCells(kGrid, emptyMap(40, 30, 1.0, 0.0, 0.0), MapBlockingParams{}).empty());
}

TEST(MapBlocking, BadMapsAndParametersAreNamed) {
  OccupancyMap m = emptyMap(3, 2, 1.0, 0.0, 0.0);
  m.data.pop_back();
  EXPECT_NE(m.validate().find("5 values for 3x2 = 6 cells"), std::string::npos) << m.validate();
  m = emptyMap(3, 2, 0.0, 0.0, 0.0);
  EXPECT_NE(m.validate().find("resolution"), std::string::npos) << m.validate();
  m = emptyMap(3, 2, 1.0, std::nan(""), 0.0);
  EXPECT_NE(m.validate().find("origin"), std::string::npos) << m.validate();
  m = emptyMap(3, 2, 1.0, 0.0, 0.0);
  set(&m, 1, 1, 101);
  EXPECT_NE(m.validate().find("value 101 at index 4"), std::string::npos) << m.validate();
  EXPECT_NE(emptyMap(0, 2, 1.0, 0.0, 0.0).validate().find("empty"), std::string::npos);
  MapBlockingParams p;
  p.occupied_threshold = 0;
  EXPECT_NE(p.validate().find("occupied_threshold"), std::string::npos);
  p.occupied_threshold = 101;
  EXPECT_NE(p.validate().find("occupied_threshold"), std::string::npos);
}

}  // namespace
}  // namespace unik
