// The per-distance report of unik_calibrate: exact counts of synthetic samples.
#include <gtest/gtest.h>

#include "unik_search/perception/calibration_report.hpp"

namespace unik::perception {
namespace {

TEST(CalibrationReport, CountsTargetsVisibleAndOccludedAndFalseAlarmsPerBand) {
  std::vector<CalibrationSample> samples = {
      {1.0, true, 0.9, "rendered"},          // 0-1.4: visible, detected
      {1.41, true, 0.0, "rendered"},         // 0-1.4: visible, missed
      {2.24, false, 0.3, "rendered"},        // 1.5-2.8: false alarm
      {2.83, false, 0.0, "rendered"},        // 1.5-2.8: empty, quiet
      {3.61, true, 0.5, "rendered", true},   // 3-3.6: occluded, detected
      {3.0, true, 0.0, "rendered", true},    // 3-3.6: occluded, missed
      {4.0, true, 0.4, "rendered"},          // 4-5: visible, detected
      {5.0, false, 0.0, "rendered"},         // 4-5: empty
      {4.47, true, 0.8, "ue4"},              // another source
  };
  const std::vector<BandCounts> c = countByDistance(samples, defaultDistanceBands(), "rendered");
  ASSERT_EQ(c.size(), 5u);  // four bands and "all"
  EXPECT_EQ(c[0].band.label, "0-1.4");
  EXPECT_EQ(c[0].visible_targets, 2);
  EXPECT_EQ(c[0].visible_detected, 1);
  EXPECT_DOUBLE_EQ(c[0].visibleShare(), 0.5);
  EXPECT_EQ(c[1].empty_rows, 2);
  EXPECT_EQ(c[1].false_alarms, 1);
  EXPECT_DOUBLE_EQ(c[1].falseAlarmsPerThousand(), 500.0);
  EXPECT_EQ(c[2].occluded_targets, 2);
  EXPECT_EQ(c[2].occluded_detected, 1);
  EXPECT_EQ(c[2].visible_targets, 0);
  EXPECT_EQ(c[3].visible_targets, 1);
  EXPECT_EQ(c[3].visible_detected, 1);
  EXPECT_EQ(c[3].empty_rows, 1);
  EXPECT_EQ(c[4].band.label, "all");
  EXPECT_EQ(c[4].visible_targets, 3);
  EXPECT_EQ(c[4].occluded_targets, 2);
  EXPECT_EQ(c[4].empty_rows, 3);
  EXPECT_EQ(c[4].false_alarms, 1);
  // All sources: the UE4 person joins 4-5.
  EXPECT_EQ(countByDistance(samples, defaultDistanceBands())[3].visible_targets, 2);
  const std::string table = formatBandCounts("title", c);
  EXPECT_NE(table.find("| 0-1.4 | 1/2 (0.50) | 0/0 | 0/0 | 0.0 |"), std::string::npos) << table;
  EXPECT_NE(table.find("| 1.5-2.8 | 0/0 | 0/0 | 1/2 | 500.0 |"), std::string::npos) << table;
}

}  // namespace
}  // namespace unik::perception
