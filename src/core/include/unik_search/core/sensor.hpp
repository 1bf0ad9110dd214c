#pragma once
// Simulated sensor: applies the ground-truth noise models to a world.
#include <memory>
#include <string>

#include "unik_search/core/action.hpp"
#include "unik_search/core/measurement.hpp"
#include "unik_search/core/noise.hpp"
#include "unik_search/core/scenery.hpp"
#include "unik_search/core/world.hpp"

namespace unik {

// How the one-sided detection noise is kept inside [0, 1] (eq. 1).
enum class DetectionNoiseShape {
  kClipped,    // y = clamp(xi +- |n|, 0, 1): point masses at 0 and 1 (the paper's, NATS.py's)
  kTruncated,  // |n| drawn from the half-normal truncated to [0, 1]: a density, no point mass
};
const char* toString(DetectionNoiseShape shape);
bool parseDetectionNoiseShape(const std::string& text, DetectionNoiseShape* out);

// The ground-truth sensor. Cells holding a (perceived) target and empty cells
// have their own detection noise: a real detector's confidence in a person
// fades with distance while empty cells read ~0 at every distance (see
// docs/sensor_model.md). Both default to the paper's 0.005 l^2.
struct SensorModel {
  FovParams fov;
  DetectionNoiseModel target_detection;  // rows with xi = 1
  DetectionNoiseModel empty_detection;   // rows with xi = 0
  LocationNoiseModel location;
  DetectionNoiseShape noise_shape = DetectionNoiseShape::kClipped;
  // A real detector reports only confidences >= its threshold (YOLO's 0.20 on
  // the camera): a reading below it is reported as y = 0, whatever the noise
  // drew. 0: every reading is reported (the paper's sensor).
  double report_threshold = 0.0;
  // The simulated world's own departures from any calibration (unik_sim
  // --confidence-gamma, --false-alarm-rate; docs/sensor_model.md). Only
  // SimulatedSensor reads them: the filters' model of a sensor
  // (methodParamsForSensor) ignores them. Defaults: off, and then no random
  // number is drawn for them.
  // The detector's confidence is distorted, y -> y^confidence_gamma, before
  // the report threshold applies.
  double confidence_gamma = 1.0;
  // Clutter: after the threshold, each row whose perceived label is 0 reads,
  // with this probability, a value drawn uniformly from [c, 1) (c the report
  // threshold) instead.
  double false_alarm_rate = 0.0;
  const DetectionNoiseModel& detectionFor(double xi) const {
    return xi > 0.5 ? target_detection : empty_detection;
  }
  // Empty when valid; else names the part ("target detection: ...").
  std::string validate() const;
};

// Ground-truth observation xi for one action: each target in view is
// perceived at its true range plus N(0, r_u^2) along the line of sight and
// lands in the FOV cell containing that point (missed if that point is in no
// FOV cell); its true cell then reads as background. With `visibility` (one
// share per FOV row, Measurement::visibility) a target in a row of
// visibility v is seen with probability v (v = 0: hidden, never seen, and no
// random number drawn for it; 0 < v < 1: one uniform draw first) and one
// not seen is perceived nowhere. Returns xi per FOV row.
std::vector<double> perceivedLabels(const World& world, const std::vector<FovCell>& fov,
                                    const SensingAction& action, const LocationNoiseModel& location,
                                    Rng& rng, const std::vector<double>* visibility = nullptr);

// Detection noise (eq. 1): y = xi + n, n one-sided Gaussian with variance
// sigma^2(l) pointing into [0, 1], clipped to [0, 1] (kClipped) or with |n|
// drawn from the half-normal truncated to [0, 1] (kTruncated).
double noisyDetection(double xi, double range_cells, const DetectionNoiseModel& detection,
                      Rng& rng, DetectionNoiseShape shape = DetectionNoiseShape::kClipped);
// |n| ~ half-normal of scale sigma conditioned on |n| <= 1, by rejection
// (acceptance >= 0.6 for every sigma > 0, so a handful of draws at most on average).
double truncatedHalfNormal(double sigma, Rng& rng);
// E[|n|] of that distribution: sigma sqrt(2/pi) (1 - exp(-1/(2 sigma^2))) / erf(1/(sigma sqrt 2)).
double truncatedHalfNormalMean(double sigma);

// What the world's detector reports for a row of perceived label xi whose
// noisy confidence is `confidence` (noisyDetection): y = confidence^gamma,
// 0 below the report threshold, and for xi = 0, with probability
// false_alarm_rate, clutter from U[c, 1). Draws from `rng` only when
// false_alarm_rate > 0 and xi = 0.
double reportedReading(double xi, double confidence, const SensorModel& model, Rng& rng);

class SimulatedSensor {
 public:
  // `occluders` (gridOccluders): the scenery and terrain that hide parts of
  // the world; none, an open field where every row is fully seen.
  SimulatedSensor(const World& world, const SensorModel& model,
                  std::shared_ptr<const Occluders> occluders = nullptr);
  // With occluders, each row's visibility is the share of its cell's
  // person-height column (at the cell's centre) that the camera, at the
  // action cell's centre, sees (Occluders::columnVisibility), written to
  // Measurement::visibility; the ground truth hides what is hidden
  // (perceivedLabels). Without, the measurement of before: no visibility,
  // the same random numbers.
  Measurement sense(const SensingAction& action, int agent_id, uint64_t sequence, Rng& rng) const;
  const World& world() const { return world_; }
  const SensorModel& model() const { return model_; }
  const std::shared_ptr<const Occluders>& occluders() const { return occluders_; }

 private:
  World world_;
  SensorModel model_;
  std::shared_ptr<const Occluders> occluders_;
};

}  // namespace unik
