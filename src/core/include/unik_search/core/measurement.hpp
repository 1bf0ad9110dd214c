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
};

// Why a measurement was rejected. Stable names (toString) are used in logs,
// ROS diagnostics and LCM counters.
enum class MeasurementError {
  kNone = 0,
  kUnknownAgent,     // agent id outside the team
  kBadAction,        // action cell off the grid or heading invalid
  kEmpty,            // no rows
  kLengthMismatch,   // cells / y / ranges of different lengths
  kCellOffGrid,      // a row's cell is not a grid cell
  kDuplicateCell,    // the same cell twice in one measurement
  kNonFinite,        // NaN or infinity in y or ranges
  kValueOutOfRange,  // y outside [0, 1]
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
