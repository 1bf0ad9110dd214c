#pragma once
// The self-calibrating robust occupancy filter (method `calibrated`, issue 18
// item 2; docs/occupancy.md, "Self-calibration"): the robust filter that
// estimates, per robot, its targets' detection-noise coefficient a of
// sigma^2(l) = a l^b and its empty rows' clutter share e_fa from the
// measurements it holds, by EM against its own belief, starting from the
// calibration file's values as a prior.
#include <memory>
#include <string>
#include <vector>

#include "unik_search/core/occupancy.hpp"

namespace unik {

struct SelfCalibrationParams {
  // Re-estimate at every this many integrated measurements (a count, not a
  // time: every holder of the same measurements re-estimates at the same ones).
  int interval = 50;
  // Strength of the prior, in rows: the calibration's coefficient counts as
  // this many target rows read at exactly its variance (an inverse-gamma
  // prior on a), the prior clutter share as this many empty rows of which
  // that share was clutter (a beta prior on e_fa).
  double coefficient_prior_rows = 4.0;
  double false_alarm_prior_rows = 100.0;
  // The clutter share is kept in [min, max] (robust's guarantee that no one
  // reading is decisive needs e_fa > 0).
  double min_false_alarm = 1e-3;
  double max_false_alarm = 0.5;
  // The coefficient is searched within prior / span .. prior * span.
  double coefficient_span = 20.0;
  std::string validate() const;
};

// One robot's current sensor estimate.
struct AgentSensorEstimate {
  int agent_id = 0;
  double coefficient = 0.0;    // a of the targets' sigma^2(l) = a l^exponent [1/cells^exponent]
  double exponent = 0.0;       // b: the calibration's (not estimated)
  double false_alarm = 0.0;    // e_fa: the share of empty rows read as clutter
  long long measurements = 0;  // of this robot's measurements, how many the estimate used
  double target_rows = 0.0;    // the E-step's expected number of target rows among them
};

// What the filter currently believes of its sensors.
struct SensorCalibrationState {
  long long measurements_used = 0;  // the canonical prefix the estimates came from
  int re_estimations = 0;           // checkpoints behind the estimates (measurements_used / interval)
  std::vector<AgentSensorEstimate> agents;  // by agent id, every robot heard up to measurements_used
};

class CalibratedOccupancyFilter : public OccupancyFilter {
 public:
  // `params`: the prior, location noise, support rule and the calibration
  // file's sensor (the prior of every robot's estimate); its robustness
  // gives e_miss (fixed) and the prior e_fa.
  CalibratedOccupancyFilter(const GridGeometry& grid, const OccupancyParams& params,
                            const SelfCalibrationParams& calibration = {});

  // Integrates as the robust filter does, then re-estimates when the count
  // of held measurements reaches a multiple of the interval, or when a late
  // arrival sorts into the canonical prefix an estimate came from. The
  // estimates are a function of the held multiset alone: checkpoint j uses
  // the first j * interval measurements in canonical order and the
  // estimate of checkpoint j - 1 (one EM step each, from the calibration at
  // j = 0); the belief is every held measurement integrated with the last
  // checkpoint's estimate. Any arrival order of the same measurements gives
  // the same estimates and log-odds, bit for bit.
  void integrate(const Measurement& measurement) override;
  std::unique_ptr<Estimator> clone() const override;

  const SensorCalibrationState& sensorCalibration() const { return state_; }
  const SelfCalibrationParams& calibrationParams() const { return calibration_; }

 private:
  struct AgentModel {
    int agent_id = 0;
    double coefficient = 0.0;
    double false_alarm = 0.0;
  };
  using Estimates = std::vector<AgentModel>;  // sorted by agent id
  // One EM step over the first `count` held measurements of `belief` (a
  // filter holding exactly them, integrated with the previous estimates).
  Estimates emStep(const OccupancyFilter& belief, size_t count, SensorCalibrationState* state) const;
  // The per-agent row models of `estimates`, for setAgentRowModels.
  std::vector<std::pair<int, OccupancyParams>> rowModels(const Estimates& estimates) const;
  AgentModel priorModel(int agent_id) const;

  SelfCalibrationParams calibration_;
  // checkpoint_estimates_[j]: the estimates after checkpoint j (j = 0: none yet).
  std::vector<Estimates> checkpoint_estimates_{Estimates{}};
  SensorCalibrationState state_;
};

// The self-calibration an estimator holds: its state when it is a
// CalibratedOccupancyFilter (the calibrated method), else null. For reports
// (estimator_node's /diagnostics), not for dispatch.
const SensorCalibrationState* sensorCalibrationOf(const Estimator& estimator);

}  // namespace unik
