#include "unik_search/core/measurement.hpp"

#include <cmath>
#include <unordered_set>

#include "unik_search/core/operator_observation.hpp"

namespace unik {

const char* toString(MeasurementError error) {
  switch (error) {
    case MeasurementError::kNone: return "ok";
    case MeasurementError::kUnknownAgent: return "unknown_robot";
    case MeasurementError::kBadAction: return "bad_action";
    case MeasurementError::kEmpty: return "empty";
    case MeasurementError::kLengthMismatch: return "length_mismatch";
    case MeasurementError::kCellOffGrid: return "cell_off_grid";
    case MeasurementError::kDuplicateCell: return "duplicate_cell";
    case MeasurementError::kNonFinite: return "non_finite";
    case MeasurementError::kValueOutOfRange: return "value_out_of_range";
    case MeasurementError::kBadRange: return "bad_range";
    case MeasurementError::kTooManyRows: return "too_many_rows";
  }
  return "unknown_error";
}

bool hasOcclusion(const Measurement& m) {
  for (double v : m.visibility) {
    if (!(v >= 1.0)) return true;
  }
  return false;
}

namespace {
ValidationResult fail(MeasurementError error, std::string detail) {
  return {error, std::move(detail)};
}
}  // namespace

ValidationResult validateMeasurement(const Measurement& m, const GridGeometry& grid, int team_size,
                                     int max_rows) {
  if (team_size > 0 && (m.agent_id < 0 || m.agent_id >= team_size)) {
    return fail(MeasurementError::kUnknownAgent,
                "robot id " + std::to_string(m.agent_id) + " is not in the team of " +
                    std::to_string(team_size));
  }
  if (!grid.containsIndex(m.action.cell)) {
    return fail(MeasurementError::kBadAction,
                "action cell " + std::to_string(m.action.cell) + " is off the grid");
  }
  if (!headingFromInt(static_cast<int>(m.action.heading))) {
    return fail(MeasurementError::kBadAction,
                "action heading " + std::to_string(static_cast<int>(m.action.heading)) +
                    " is not one of 0..3");
  }
  if (m.cells.empty()) return fail(MeasurementError::kEmpty, "measurement has no rows");
  if (m.y.size() != m.cells.size() || m.ranges.size() != m.cells.size()) {
    return fail(MeasurementError::kLengthMismatch,
                "cells/y/ranges have lengths " + std::to_string(m.cells.size()) + "/" +
                    std::to_string(m.y.size()) + "/" + std::to_string(m.ranges.size()));
  }
  if (!m.visibility.empty() && m.visibility.size() != m.cells.size()) {
    return fail(MeasurementError::kLengthMismatch,
                "visibility has " + std::to_string(m.visibility.size()) + " entries for " +
                    std::to_string(m.cells.size()) + " rows (none: every row fully seen)");
  }
  if (max_rows > 0 && static_cast<int>(m.cells.size()) > max_rows) {
    return fail(MeasurementError::kTooManyRows, std::to_string(m.cells.size()) +
                                                    " rows, a field of view holds at most " +
                                                    std::to_string(max_rows));
  }
  std::unordered_set<int> seen;
  for (size_t q = 0; q < m.cells.size(); ++q) {
    const std::string row = "row " + std::to_string(q);
    if (!grid.containsIndex(m.cells[q])) {
      return fail(MeasurementError::kCellOffGrid,
                  row + ": cell " + std::to_string(m.cells[q]) + " is off the grid");
    }
    if (!seen.insert(m.cells[q]).second) {
      return fail(MeasurementError::kDuplicateCell,
                  row + ": cell " + std::to_string(m.cells[q]) + " appears twice");
    }
    if (!std::isfinite(m.y[q]) || !std::isfinite(m.ranges[q])) {
      return fail(MeasurementError::kNonFinite, row + ": y or range is not finite");
    }
    const double visibility = rowVisibility(m, q);
    if (!std::isfinite(visibility)) {
      return fail(MeasurementError::kNonFinite, row + ": visibility is not finite");
    }
    if (visibility < 0.0 || visibility > 1.0) {
      return fail(MeasurementError::kValueOutOfRange,
                  row + ": visibility = " + std::to_string(visibility) + " is outside [0, 1]");
    }
    if (m.y[q] < 0.0 || m.y[q] > 1.0) {
      return fail(MeasurementError::kValueOutOfRange,
                  row + ": y = " + std::to_string(m.y[q]) + " is outside [0, 1]");
    }
    if (!(m.ranges[q] > 0.0) && !isOperatorObservation(m)) {
      return fail(MeasurementError::kBadRange,
                  row + ": range = " + std::to_string(m.ranges[q]) + " is not positive");
    }
  }
  if (isOperatorObservation(m) && !validOperatorConfidence(operatorConfidence(m))) {
    return fail(MeasurementError::kValueOutOfRange,
                "operator observation (range 0) with y = " + std::to_string(m.y[0]) +
                    ": its confidence max(y, 1 - y) must be in (0.5, " + std::to_string(kMaxOperatorConfidence) +
                    "]");
  }
  return {};
}

}  // namespace unik
