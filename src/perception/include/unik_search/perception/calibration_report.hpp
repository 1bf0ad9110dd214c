#pragma once
// The calibration's per-distance report: for each band of ranges, how many
// target rows the detector found (visible and occluded apart) and how many
// empty rows it read as a target, from the samples unik_calibrate collects.
#include <string>
#include <vector>

#include "unik_search/perception/calibration.hpp"

namespace unik::perception {

struct DistanceBand {
  double min_cells = 0.0;  // [cells] inclusive
  double max_cells = 0.0;  // [cells] exclusive
  std::string label;       // e.g. "4-5"
};

// [0, 1.5), [1.5, 2.9), [2.9, 3.8), [3.8, 5.05) cells: the grid ranges 1-1.41,
// 2-2.83, 3-3.61 and 4-5 of a 5-cell field of view, as the far-sight figures
// group them, and every range between (the UE4 people's are continuous).
std::vector<DistanceBand> defaultDistanceBands();

struct BandCounts {
  DistanceBand band;
  int visible_targets = 0, visible_detected = 0;    // target rows whose person was in view
  int occluded_targets = 0, occluded_detected = 0;  // target rows whose person was hidden
  int empty_rows = 0, false_alarms = 0;             // y > 0 with no target
  double visibleShare() const { return visible_targets ? double(visible_detected) / visible_targets : 0.0; }
  double falseAlarmsPerThousand() const { return empty_rows ? 1000.0 * false_alarms / empty_rows : 0.0; }
};

// Counts per band of the samples of `source` (all sources when empty); a
// row is detected when y > 0 (the detector reports nothing below its
// threshold). A last row "all" sums every band.
std::vector<BandCounts> countByDistance(const std::vector<CalibrationSample>& samples,
                                        const std::vector<DistanceBand>& bands, const std::string& source = {});

// A Markdown table of the counts under a heading line `title`.
std::string formatBandCounts(const std::string& title, const std::vector<BandCounts>& counts);

}  // namespace unik::perception
