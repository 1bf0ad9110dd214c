#include "unik_search/core/sensor.hpp"

#include <algorithm>
#include <cmath>
#include <stdexcept>

namespace unik {

std::vector<double> perceivedLabels(const World& world, const std::vector<FovCell>& fov,
                                    const SensingAction& action, const LocationNoiseModel& location,
                                    Rng& rng, const std::vector<double>* visibility) {
  const GridGeometry& grid = world.grid;
  std::vector<double> xi(fov.size(), 0.0);
  const CellCoord origin = grid.coord(action.cell);
  for (size_t r = 0; r < fov.size(); ++r) {
    const FovCell& row = fov[r];
    if (!world.isTarget(row.cell)) continue;
    if (visibility != nullptr) {
      const double v = (*visibility)[r];
      if (v <= 0.0) continue;                     // hidden: the camera sees the occluder
      if (v < 1.0 && !(rng.uniform() < v)) continue;  // the part it sees holds no one
    }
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

const char* toString(DetectionNoiseShape shape) {
  return shape == DetectionNoiseShape::kClipped ? "clipped" : "truncated";
}

bool parseDetectionNoiseShape(const std::string& text, DetectionNoiseShape* out) {
  if (text == "clipped") {
    *out = DetectionNoiseShape::kClipped;
  } else if (text == "truncated") {
    *out = DetectionNoiseShape::kTruncated;
  } else {
    return false;
  }
  return true;
}

std::string SensorModel::validate() const {
  if (std::string e = fov.validate(); !e.empty()) return "field of view: " + e;
  if (std::string e = target_detection.validate(); !e.empty()) return "target detection: " + e;
  if (std::string e = empty_detection.validate(); !e.empty()) return "empty detection: " + e;
  if (std::string e = location.validate(); !e.empty()) return "location: " + e;
  if (!(report_threshold >= 0.0 && report_threshold < 1.0)) {
    return "report threshold must be in [0, 1), got " + std::to_string(report_threshold);
  }
  if (!(confidence_gamma > 0.0 && std::isfinite(confidence_gamma))) {
    return "confidence gamma must be positive and finite, got " + std::to_string(confidence_gamma);
  }
  if (!(false_alarm_rate >= 0.0 && false_alarm_rate <= 1.0)) {
    return "false-alarm rate must be in [0, 1], got " + std::to_string(false_alarm_rate);
  }
  return {};
}

double truncatedHalfNormal(double sigma, Rng& rng) {
  if (sigma < 1.0) {
    // Half-normal proposals; P(|n| <= 1) = erf(1 / (sigma sqrt 2)) >= erf(1/sqrt 2) = 0.68.
    while (true) {
      const double magnitude = std::abs(rng.normal()) * sigma;
      if (magnitude <= 1.0) return magnitude;
    }
  }
  // Uniform proposals on [0, 1] accepted with exp(-x^2 / (2 sigma^2)) >= exp(-1/2) = 0.61.
  while (true) {
    const double x = rng.uniform();
    if (rng.uniform() <= std::exp(-0.5 * x * x / (sigma * sigma))) return x;
  }
}

double truncatedHalfNormalMean(double sigma) {
  const double mass = std::erf(1.0 / (sigma * std::sqrt(2.0)));
  return sigma * std::sqrt(2.0 / M_PI) * (1.0 - std::exp(-0.5 / (sigma * sigma))) / mass;
}

double noisyDetection(double xi, double range_cells, const DetectionNoiseModel& detection, Rng& rng,
                      DetectionNoiseShape shape) {
  const double sigma = std::sqrt(detection.variance(range_cells));
  const double magnitude = shape == DetectionNoiseShape::kClipped ? std::abs(rng.normal()) * sigma
                                                                  : truncatedHalfNormal(sigma, rng);
  const double y = xi > 0.5 ? 1.0 - magnitude : magnitude;
  return std::clamp(y, 0.0, 1.0);
}

double reportedReading(double xi, double confidence, const SensorModel& model, Rng& rng) {
  const double c = model.report_threshold;
  double y = model.confidence_gamma == 1.0 ? confidence : std::pow(confidence, model.confidence_gamma);
  if (y < c) y = 0.0;  // below the threshold nothing is reported
  if (model.false_alarm_rate > 0.0 && xi <= 0.5 && rng.uniform() < model.false_alarm_rate) {
    y = c + (1.0 - c) * rng.uniform();
  }
  return y;
}

SimulatedSensor::SimulatedSensor(const World& world, const SensorModel& model,
                                 std::shared_ptr<const Occluders> occluders)
    : world_(world), model_(model), occluders_(std::move(occluders)) {
  if (const std::string e = model.validate(); !e.empty()) throw std::invalid_argument("sensor model: " + e);
}

Measurement SimulatedSensor::sense(const SensingAction& action, int agent_id, uint64_t sequence,
                                   Rng& rng) const {
  const std::vector<FovCell> fov = fieldOfView(world_.grid, action, model_.fov);
  Measurement m;
  if (occluders_) {
    const Eigen::Vector2d camera = world_.grid.cellCenterMeters(action.cell);
    m.visibility.reserve(fov.size());
    for (const FovCell& row : fov) {
      m.visibility.push_back(occluders_->columnVisibility(camera, world_.grid.cellCenterMeters(row.cell)));
    }
  }
  const std::vector<double> xi =
      perceivedLabels(world_, fov, action, model_.location, rng, occluders_ ? &m.visibility : nullptr);
  m.agent_id = agent_id;
  m.sequence = sequence;
  m.action = action;
  m.cells.reserve(fov.size());
  m.y.reserve(fov.size());
  m.ranges.reserve(fov.size());
  for (size_t q = 0; q < fov.size(); ++q) {
    m.cells.push_back(fov[q].cell);
    m.ranges.push_back(fov[q].range_cells);
    const double confidence =
        noisyDetection(xi[q], fov[q].range_cells, model_.detectionFor(xi[q]), rng, model_.noise_shape);
    m.y.push_back(reportedReading(xi[q], confidence, model_, rng));
  }
  return m;
}

}  // namespace unik
