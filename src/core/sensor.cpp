#include "unik_search/core/sensor.hpp"

#include <algorithm>
#include <cmath>

namespace unik {

std::vector<double> perceivedLabels(const World& world, const std::vector<FovCell>& fov,
                                    const SensingAction& action, const LocationNoiseModel& location,
                                    Rng& rng) {
  const GridGeometry& grid = world.grid;
  std::vector<double> xi(fov.size(), 0.0);
  const CellCoord origin = grid.coord(action.cell);
  for (const FovCell& row : fov) {
    if (!world.isTarget(row.cell)) continue;
    const CellCoord target = grid.coord(row.cell);
    const double perceived_range = row.range_cells + location.radial_sigma_cells * rng.normal();
    if (perceived_range <= 0.0) continue;  // perceived behind the camera: missed
    const double scale = perceived_range / row.range_cells;
    // Cell units with the robot at its cell centre; floor() finds the cell.
    const double px = origin.x + 0.5 + scale * (target.x - origin.x);
    const double py = origin.y + 0.5 + scale * (target.y - origin.y);
    const int cx = static_cast<int>(std::floor(px));
    const int cy = static_cast<int>(std::floor(py));
    if (!grid.contains(cx, cy)) continue;
    const int landed = grid.index(cx, cy);
    for (size_t q = 0; q < fov.size(); ++q) {
      if (fov[q].cell == landed) {
        xi[q] = 1.0;
        break;
      }
    }
  }
  return xi;
}

double noisyDetection(double xi, double range_cells, const DetectionNoiseModel& detection, Rng& rng) {
  const double magnitude = std::abs(rng.normal()) * std::sqrt(detection.variance(range_cells));
  const double y = xi > 0.5 ? 1.0 - magnitude : magnitude;
  return std::clamp(y, 0.0, 1.0);
}

SimulatedSensor::SimulatedSensor(const World& world, const SensorModel& model)
    : world_(world), model_(model) {}

Measurement SimulatedSensor::sense(const SensingAction& action, int agent_id, uint64_t sequence,
                                   Rng& rng) const {
  const std::vector<FovCell> fov = fieldOfView(world_.grid, action, model_.fov);
  const std::vector<double> xi = perceivedLabels(world_, fov, action, model_.location, rng);
  Measurement m;
  m.agent_id = agent_id;
  m.sequence = sequence;
  m.action = action;
  m.cells.reserve(fov.size());
  m.y.reserve(fov.size());
  m.ranges.reserve(fov.size());
  for (size_t q = 0; q < fov.size(); ++q) {
    m.cells.push_back(fov[q].cell);
    m.ranges.push_back(fov[q].range_cells);
    m.y.push_back(noisyDetection(xi[q], fov[q].range_cells, model_.detection, rng));
  }
  return m;
}

}  // namespace unik
