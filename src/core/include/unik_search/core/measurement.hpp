#pragma once
// One sensing measurement (X_t, y_t): X_t is implied by `cells` (one one-hot
// row per FOV cell), y_t by `y`.
#include <cstdint>
#include <string>
#include <vector>

#include "unik_search/core/action.hpp"

namespace unik {

struct Measurement {
  int agent_id = 0;       // robot that took it, in [0, team size)
  uint64_t sequence = 0;  // per-agent counter, starts at 0
  SensingAction action;
  std::vector<int> cells;      // FOV cell indices, one per row of X_t
  std::vector<double> y;       // detector output per row, in [0, 1]
  std::vector<double> ranges;  // [cells] robot-to-cell distance per row
  // Per row, the share of the row's cell the sensor actually saw, in [0, 1]
  // (0: hidden behind an occluder, e.g. a trunk or a crest). A target in a
  // cell of visibility v is seen with probability v; one not seen adds
  // nothing to any row (the row then reads as its other targets, or as an
  // empty cell, make it). Empty: every row fully seen (v = 1), what every
  // producer wrote before the field existed. Else one entry per row.
  // Estimators read it through rowVisibility(); docs/sensor_model.md,
  // "Visibility", derives each method's likelihood. An operator observation
  // (operator_observation.hpp) reports on its cell directly and ignores it.
  std::vector<double> visibility;
};

// Row q's visibility: m.visibility[q], or 1 (fully seen) when m carries none.
inline double rowVisibility(const Measurement& m, size_t q) {
  return m.visibility.empty() ? 1.0 : m.visibility[q];
}
// Whether some row of m is not fully seen (visibility < 1).
bool hasOcclusion(const Measurement& m);

// Why a measurement was rejected. Stable names (toString) are used in logs,
// ROS diagnostics and LCM counters.
enum class MeasurementError {
  kNone = 0,
  kUnknownAgent,     // agent id outside the team
  kBadAction,        // action cell off the grid or heading invalid
  kEmpty,            // no rows
  kLengthMismatch,   // cells / y / ranges (/ visibility, when given) of different lengths
  kCellOffGrid,      // a row's cell is not a grid cell
  kDuplicateCell,    // the same cell twice in one measurement
  kNonFinite,        // NaN or infinity in y, ranges or visibility
  kValueOutOfRange,  // y or visibility outside [0, 1]
  kBadRange,         // range not positive
  kTooManyRows,      // more rows than any field of view holds
};
constexpr int kMeasurementErrorCount = 11;

const char* toString(MeasurementError error);

struct ValidationResult {
  MeasurementError error = MeasurementError::kNone;
  std::string detail;  // names the offending field and value
  bool ok() const { return error == MeasurementError::kNone; }
};

// Checks a measurement received from anywhere (a topic, a packet, a file)
// before it may reach a belief. team_size <= 0 skips the agent check.
// max_rows <= 0 skips the row-count check.
ValidationResult validateMeasurement(const Measurement& m, const GridGeometry& grid, int team_size,
                                     int max_rows = 0);

}  // namespace unik
