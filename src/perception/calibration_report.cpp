#include "unik_search/perception/calibration_report.hpp"

#include <iomanip>
#include <sstream>

namespace unik::perception {

std::vector<DistanceBand> defaultDistanceBands() {
  return {{0.0, 1.5, "0-1.4"}, {1.5, 2.9, "1.5-2.8"}, {2.9, 3.8, "3-3.6"}, {3.8, 5.05, "4-5"}};
}

std::vector<BandCounts> countByDistance(const std::vector<CalibrationSample>& samples,
                                        const std::vector<DistanceBand>& bands, const std::string& source) {
  std::vector<BandCounts> counts;
  for (const DistanceBand& b : bands) counts.push_back({b});
  BandCounts all{{0.0, 0.0, "all"}};
  for (const CalibrationSample& s : samples) {
    if (!source.empty() && s.source != source) continue;
    const bool detected = s.y > 0.0;
    auto add = [&](BandCounts& c) {
      if (!s.target) {
        ++c.empty_rows;
        c.false_alarms += detected;
      } else if (s.occluded) {
        ++c.occluded_targets;
        c.occluded_detected += detected;
      } else {
        ++c.visible_targets;
        c.visible_detected += detected;
      }
    };
    for (BandCounts& c : counts) {
      if (s.range_cells >= c.band.min_cells && s.range_cells < c.band.max_cells) add(c);
    }
    add(all);
  }
  counts.push_back(all);
  return counts;
}

std::string formatBandCounts(const std::string& title, const std::vector<BandCounts>& counts) {
  auto share = [](int k, int n) {
    std::ostringstream out;
    out << k << "/" << n;
    if (n > 0) out << " (" << std::fixed << std::setprecision(2) << double(k) / n << ")";
    return out.str();
  };
  std::ostringstream out;
  out << title << "\n\n| cells | visible targets detected | occluded targets detected | false alarms / empty rows | per 1,000 |\n"
      << "| --- | --- | --- | --- | --- |\n";
  for (const BandCounts& c : counts) {
    out << "| " << c.band.label << " | " << share(c.visible_detected, c.visible_targets) << " | "
        << share(c.occluded_detected, c.occluded_targets) << " | " << c.false_alarms << "/" << c.empty_rows << " | "
        << std::fixed << std::setprecision(1) << c.falseAlarmsPerThousand() << " |\n";
  }
  return out.str();
}

}  // namespace unik::perception
