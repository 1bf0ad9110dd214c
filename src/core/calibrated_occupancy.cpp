#include "unik_search/core/calibrated_occupancy.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <map>
#include <stdexcept>

#include "unik_search/core/operator_observation.hpp"

namespace unik {

namespace {

constexpr double kNegInf = -std::numeric_limits<double>::infinity();

OccupancyParams withFalseAlarmFloor(OccupancyParams params, double floor) {
  params.robustness.false_alarm = std::max(params.robustness.false_alarm, floor);
  return params;
}

// A row the E-step gave some probability of being a target's: its weight,
// reading and range (the coefficient's M-step reads only these).
struct TargetRow {
  double weight = 0.0;
  double y = 0.0;
  double range = 0.0;
};

// What the E-step gathers per agent.
struct AgentStatistics {
  std::vector<TargetRow> target_rows;
  double empty_weight = 0.0;    // expected rows read from the empty cells' half-normal
  double clutter_weight = 0.0;  // expected rows read as clutter
};

// EM iterations per checkpoint with the belief's row probabilities held
// fixed (a fixed count: the same work, and the same result, on every holder).
constexpr int kInnerIterations = 4;

// log p(y | target) of the calibrated half-normal at variance a l^b, or
// log P(y < c | target) when censored (the filter's own calibratedRow).
double targetLogLikelihood(const TargetRow& row, double coefficient, double exponent, double c) {
  const double variance = DetectionNoiseModel{coefficient, exponent}.variance(row.range);
  return calibratedRow(row.y, variance, variance, c).log_target;
}

// MAP coefficient: the weighted target rows' log-likelihood plus an
// inverse-gamma prior worth `prior_rows` rows at exactly the prior's
// variance (-1/2 log a - a0 / (2 a) each), maximised over log a by golden
// section in [a0 / span, a0 span] (unimodal in practice; deterministic).
double mapCoefficient(const std::vector<TargetRow>& rows, double prior_coefficient, double exponent, double c,
                      const SelfCalibrationParams& calibration) {
  auto objective = [&](double log_coefficient) {
    const double a = std::exp(log_coefficient);
    double total = calibration.coefficient_prior_rows * (-0.5 * log_coefficient - prior_coefficient / (2.0 * a));
    for (const TargetRow& row : rows) total += row.weight * targetLogLikelihood(row, a, exponent, c);
    return total;
  };
  const double golden = 0.5 * (std::sqrt(5.0) - 1.0);
  double lo = std::log(prior_coefficient / calibration.coefficient_span);
  double hi = std::log(prior_coefficient * calibration.coefficient_span);
  double x1 = hi - golden * (hi - lo);
  double x2 = lo + golden * (hi - lo);
  double f1 = objective(x1);
  double f2 = objective(x2);
  for (int iteration = 0; iteration < 48; ++iteration) {  // bracket shrinks to 6 / 1.6^48 ~ 1e-9 in log a
    if (f1 < f2) {
      lo = x1;
      x1 = x2;
      f1 = f2;
      x2 = lo + golden * (hi - lo);
      f2 = objective(x2);
    } else {
      hi = x2;
      x2 = x1;
      f2 = f1;
      x1 = hi - golden * (hi - lo);
      f1 = objective(x1);
    }
  }
  return std::exp(0.5 * (lo + hi));
}

}  // namespace

std::string SelfCalibrationParams::validate() const {
  if (interval < 1) return "self-calibration interval must be >= 1 measurement, got " + std::to_string(interval);
  if (!(coefficient_prior_rows > 0.0 && std::isfinite(coefficient_prior_rows))) {
    return "self-calibration coefficient prior rows must be positive, got " + std::to_string(coefficient_prior_rows);
  }
  if (!(false_alarm_prior_rows > 0.0 && std::isfinite(false_alarm_prior_rows))) {
    return "self-calibration false-alarm prior rows must be positive, got " + std::to_string(false_alarm_prior_rows);
  }
  if (!(min_false_alarm > 0.0 && min_false_alarm <= max_false_alarm && max_false_alarm <= 0.5)) {
    return "self-calibration false-alarm bounds must satisfy 0 < min <= max <= 0.5";
  }
  if (!(coefficient_span > 1.0 && std::isfinite(coefficient_span))) {
    return "self-calibration coefficient span must be > 1, got " + std::to_string(coefficient_span);
  }
  return {};
}

CalibratedOccupancyFilter::CalibratedOccupancyFilter(const GridGeometry& grid, const OccupancyParams& params,
                                                     const SelfCalibrationParams& calibration)
    : OccupancyFilter(grid, withFalseAlarmFloor(params, calibration.min_false_alarm), "calibrated"),
      calibration_(calibration) {
  const std::string error = calibration.validate();
  if (!error.empty()) throw std::invalid_argument(error);
}

std::unique_ptr<Estimator> CalibratedOccupancyFilter::clone() const {
  return std::make_unique<CalibratedOccupancyFilter>(*this);
}

CalibratedOccupancyFilter::AgentModel CalibratedOccupancyFilter::priorModel(int agent_id) const {
  return {agent_id, params().target_detection.coefficient, params().robustness.false_alarm};
}

std::vector<std::pair<int, OccupancyParams>> CalibratedOccupancyFilter::rowModels(const Estimates& estimates) const {
  std::vector<std::pair<int, OccupancyParams>> models;
  for (const AgentModel& agent : estimates) {
    OccupancyParams model = params();
    model.target_detection.coefficient = agent.coefficient;
    model.robustness.false_alarm = agent.false_alarm;
    models.emplace_back(agent.agent_id, model);
  }
  return models;
}

CalibratedOccupancyFilter::Estimates CalibratedOccupancyFilter::emStep(const OccupancyFilter& belief, size_t count,
                                                                       SensorCalibrationState* state) const {
  // Every sensor measurement of the prefix with its rows' coupling under
  // the belief (fixed through the inner iterations: re-forming it needs a
  // pass of the filter).
  struct Held {
    Measurement measurement;
    OccupancyFilter::RowCoupling coupling;
  };
  std::map<int, std::vector<Held>> held_of;
  for (size_t i = 0; i < count; ++i) {
    Measurement m = belief.heldMeasurementAt(i);
    if (isOperatorObservation(m)) continue;  // says nothing of the sensor
    OccupancyFilter::RowCoupling coupling = belief.rowCoupling(m);
    held_of[m.agent_id].push_back({std::move(m), std::move(coupling)});
  }
  const double c = params().report_threshold;
  const double miss = params().robustness.miss;
  const double exponent = params().target_detection.exponent;
  const double log_clutter_density = -std::log1p(-c);  // uniform on [c, 1]
  Estimates next;
  state->agents.clear();
  for (const auto& [agent_id, held] : held_of) {
    const OccupancyParams& model = belief.rowModel(agent_id);
    AgentModel estimate{agent_id, model.target_detection.coefficient, model.robustness.false_alarm};
    const AgentModel prior = priorModel(agent_id);
    double target_rows = 0.0;
    std::vector<double> log_target_share, log_ratio, responsibility;
    for (int iteration = 0; iteration < kInnerIterations; ++iteration) {
      OccupancyParams current = model;
      current.target_detection.coefficient = estimate.coefficient;
      current.robustness.false_alarm = estimate.false_alarm;
      const double log_fa = std::log(estimate.false_alarm);
      const double log_not_fa = std::log1p(-estimate.false_alarm);
      AgentStatistics agent;
      for (const Held& h : held) {
        const Measurement& m = h.measurement;
        const size_t q = m.cells.size();
        // Per row: log of (1 - e_miss) f_1 / p~(y | 0), the target component's
        // share, and the robust ratio lambda~ (the filter's).
        log_target_share.resize(q);
        log_ratio.resize(q);
        std::vector<CalibratedRow> rows(q);
        for (size_t r = 0; r < q; ++r) {
          rows[r] = calibratedRow(m.y[r], current.target_detection.variance(m.ranges[r]),
                                  current.empty_detection.variance(m.ranges[r]), c);
          const double log_empty = logAddExp(log_not_fa + rows[r].log_empty,
                                             rows[r].censored ? kNegInf : log_fa + log_clutter_density);
          log_target_share[r] = std::log1p(-miss) + rows[r].log_target - log_empty;
          log_ratio[r] = rowLogLikelihoodRatio(m.y[r], m.ranges[r], current);
        }
        // E-step, target: row j's reading is cell c's target's with
        // probability p_c L(c -> j) share_j / Z_c, Z_c = (1 - p_c) + p_c
        // (missed_c + sum_j L(c -> j) lambda~_j): the rows along c's ray
        // compete for its one perceived position (cells independent at
        // their marginals; two targets in one row, rare, counted twice and
        // capped at 1). L carries row c's visibility (rowCoupling): a
        // hidden target is missed, and its row counts as an empty one.
        responsibility.assign(q, 0.0);
        const OccupancyFilter::RowCoupling& k = h.coupling;
        for (size_t cell = 0; cell < q; ++cell) {
          const double p = k.cell_probability[cell];
          if (!(p > 0.0)) continue;
          double in_view = 0.0;
          double log_z_target = kNegInf;  // log sum_j L lambda~_j
          for (int e = k.entry_start[cell]; e < k.entry_start[cell + 1]; ++e) {
            in_view += k.entries[e].second;
            log_z_target = logAddExp(log_z_target, std::log(k.entries[e].second) + log_ratio[k.entries[e].first]);
          }
          const double missed = std::max(0.0, 1.0 - in_view);
          const double log_z = logAddExp(std::log1p(-p),
                                         std::log(p) + logAddExp(missed > 0.0 ? std::log(missed) : kNegInf,
                                                                 log_z_target));
          for (int e = k.entry_start[cell]; e < k.entry_start[cell + 1]; ++e) {
            const int j = k.entries[e].first;
            responsibility[j] +=
                std::exp(std::log(p) + std::log(k.entries[e].second) + log_target_share[j] - log_z);
          }
        }
        for (size_t r = 0; r < q; ++r) {
          // The rest of the row: an empty cell's half-normal or clutter.
          const double w_target = std::min(responsibility[r], 1.0);
          const double log_empty = log_not_fa + rows[r].log_empty;
          const double log_clutter = rows[r].censored ? kNegInf : log_fa + log_clutter_density;
          const double log_total = logAddExp(log_empty, log_clutter);
          if (std::isfinite(log_total)) {
            agent.empty_weight += (1.0 - w_target) * std::exp(log_empty - log_total);
            agent.clutter_weight += (1.0 - w_target) * std::exp(log_clutter - log_total);
          }
          if (w_target > 1e-6) agent.target_rows.push_back({w_target, m.y[r], m.ranges[r]});
        }
      }
      // M-step, each parameter with its prior as pseudo-rows.
      estimate.coefficient = mapCoefficient(agent.target_rows, prior.coefficient, exponent, c, calibration_);
      const double pseudo = calibration_.false_alarm_prior_rows;
      estimate.false_alarm = std::clamp((agent.clutter_weight + pseudo * prior.false_alarm) /
                                            (agent.clutter_weight + agent.empty_weight + pseudo),
                                        calibration_.min_false_alarm, calibration_.max_false_alarm);
      target_rows = 0.0;
      for (const TargetRow& row : agent.target_rows) target_rows += row.weight;
    }
    next.push_back(estimate);
    state->agents.push_back({agent_id, estimate.coefficient, exponent, estimate.false_alarm,
                             static_cast<long long>(held.size()), target_rows});
  }
  return next;
}

void CalibratedOccupancyFilter::integrate(const Measurement& measurement) {
  const int before = measurementsIntegrated();
  const size_t interval = static_cast<size_t>(calibration_.interval);
  const size_t done_checkpoints = checkpoint_estimates_.size() - 1;
  // Where the measurement will sort (after equal keys, as the filter inserts it).
  const CanonicalKey key = canonicalKey(measurement);
  size_t position = 0;
  for (size_t lo = 0, hi = heldCount(); lo < hi;) {
    const size_t mid = (lo + hi) / 2;
    if (key < heldKey(mid)) {
      hi = mid;
    } else {
      lo = mid + 1;
    }
    position = lo;
  }
  OccupancyFilter::integrate(measurement);
  if (measurementsIntegrated() == before) return;  // refused by the guard
  const size_t checkpoints = heldCount() / interval;
  // The first checkpoint whose canonical prefix changed: any whose prefix
  // reaches past the new measurement's position, or a new one.
  const size_t first_changed = std::min(position / interval + 1, done_checkpoints + 1);
  if (first_changed > checkpoints) return;
  checkpoint_estimates_.resize(first_changed);
  for (size_t j = first_changed; j <= checkpoints; ++j) {
    const size_t prefix = j * interval;
    const Estimates& previous = checkpoint_estimates_[j - 1];
    if (prefix == heldCount() && j - 1 == done_checkpoints) {
      // This filter already holds exactly the prefix with the previous estimates.
      checkpoint_estimates_.push_back(emStep(*this, prefix, &state_));
    } else {
      OccupancyFilter prefix_belief(grid(), params(), name());
      prefix_belief.setAgentRowModels(rowModels(previous));
      for (size_t i = 0; i < prefix; ++i) prefix_belief.integrate(heldMeasurementAt(i));
      checkpoint_estimates_.push_back(emStep(prefix_belief, prefix, &state_));
    }
  }
  state_.measurements_used = static_cast<long long>(checkpoints * interval);
  state_.re_estimations = static_cast<int>(checkpoints);
  setAgentRowModels(rowModels(checkpoint_estimates_.back()));
}

const SensorCalibrationState* sensorCalibrationOf(const Estimator& estimator) {
  const auto* calibrated = dynamic_cast<const CalibratedOccupancyFilter*>(&estimator);
  return calibrated ? &calibrated->sensorCalibration() : nullptr;
}

}  // namespace unik
