#pragma once
// Simulated sensor: applies the ground-truth noise models to a world.
#include "unik_search/core/action.hpp"
#include "unik_search/core/measurement.hpp"
#include "unik_search/core/noise.hpp"
#include "unik_search/core/world.hpp"

namespace unik {

struct SensorModel {
  FovParams fov;
  DetectionNoiseModel detection;
  LocationNoiseModel location;
};

// Ground-truth observation xi for one action: each target in view is
// perceived at its true range plus N(0, r_u^2) along the line of sight and
// lands in the FOV cell containing that point (missed if that point is in no
// FOV cell); its true cell then reads as background. Returns xi per FOV row.
std::vector<double> perceivedLabels(const World& world, const std::vector<FovCell>& fov,
                                    const SensingAction& action, const LocationNoiseModel& location,
                                    Rng& rng);

// Detection noise (eq. 1): y = xi + n, n one-sided Gaussian with variance
// sigma^2(l) pointing into [0, 1], clipped to [0, 1].
double noisyDetection(double xi, double range_cells, const DetectionNoiseModel& detection,
                      Rng& rng);

class SimulatedSensor {
 public:
  SimulatedSensor(const World& world, const SensorModel& model);
  Measurement sense(const SensingAction& action, int agent_id, uint64_t sequence, Rng& rng) const;
  const World& world() const { return world_; }
  const SensorModel& model() const { return model_; }

 private:
  World world_;
  SensorModel model_;
};

}  // namespace unik
