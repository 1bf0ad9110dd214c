#pragma once
// Fitting the estimator's detection noise model (paper eq. 1) to what a real
// detector does: y = xi + n, n one-sided Gaussian with variance
// sigma^2(l) = coefficient * l^exponent pointing into [0, 1].
#include <optional>
#include <string>
#include <vector>

#include "unik_search/core/noise.hpp"
#include "unik_search/core/sensor.hpp"

namespace unik::perception {

struct CalibrationSample {
  double range_cells = 0.0;  // [cells] distance of the cell from the robot
  bool target = false;       // xi: a target is in the cell
  double y = 0.0;            // detector output for the cell, 0 when nothing was reported
  std::string source;        // "rendered", "ue4", ...
  bool occluded = false;     // the target was hidden from the camera (behind a tree)
};

// The detector reports nothing below its confidence threshold t, so a y of 0
// is censored: for a target the deviation 1 - y was above 1 - t, for an empty
// cell the deviation y was below t. An empty cell at y = 1 is clipped (the
// deviation was 1 or more). Other reported values are exact deviations.
// Returns log p(sample | sigma), sigma > 0.
double sampleLogLikelihood(const CalibrationSample& sample, double sigma, double confidence_threshold);

struct NoiseFit {
  DetectionNoiseModel model;
  double log_likelihood = 0.0;
  int samples = 0;
  int targets = 0;
  // No sample but empty cells read as 0 (no false alarm): the likelihood
  // grows as sigma -> 0, so there is no maximum; `model` is then the largest
  // constant sigma the data allow at 95% (see kNoFalseAlarmConfidence).
  bool upper_bound = false;
};

// The one-sided confidence of that bound: sigma with P(all N empty cells
// read below the threshold t) = erf(t / (sigma sqrt 2))^N = 1 - 0.95.
constexpr double kNoFalseAlarmConfidence = 0.95;

// Maximum-likelihood (coefficient, exponent) over all samples (exponent in
// [0, 8], coefficient in [1e-8, 1e3]), or the bound above. Throws
// PerceptionError without samples at two or more distinct ranges.
NoiseFit fitDetectionNoise(const std::vector<CalibrationSample>& samples, double confidence_threshold);

// The YAML the ROS estimator and unik_sim --sensor load (the keys of
// config/sensor/*.yaml: sensor/detection_coefficient and
// sensor/detection_exponent for targets, and for empty cells too unless
// `empty` gives sensor/empty_detection_coefficient and
// sensor/empty_detection_exponent) and sensor/report_threshold (the
// detector's confidence threshold: readings below it are censored), with
// `comment` lines first. Numbers are
// written with a dot and a signed exponent, which YAML 1.1 (rosparam) reads
// as floats.
std::string detectionNoiseYaml(const DetectionNoiseModel& target, double report_threshold,
                               const std::vector<std::string>& comment,
                               const std::optional<DetectionNoiseModel>& empty = std::nullopt);
// Reads a calibration back (with unik::applySensorFile; keys it lacks keep
// the paper's values) and requires sensor/detection_coefficient and
// sensor/detection_exponent. Throws PerceptionError naming the file and key.
SensorModel readDetectionNoiseYaml(const std::string& path);

}  // namespace unik::perception
